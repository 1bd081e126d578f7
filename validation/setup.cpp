#include "validation/setup.hpp"

#include <algorithm>
#include <stdexcept>

namespace tearlab::validation {

Options resolve(const Options& options, const Setup& setup, double travel) {
  const double h = setup.thickness;
  if (!(h > 0.0) || !std::isfinite(h))
    throw std::invalid_argument("tearlab::validation::resolve: Setup::thickness must be positive");
  const double D = setup.tool_diameter > 0.0 ? setup.tool_diameter : 0.0;
  Options r = options;
  auto or_default = [](double v, double fallback) { return std::isnan(v) ? fallback : v; };

  r.link_distance = options.link_distance * h;
  if (!(r.link_distance > 0.0))
    throw std::invalid_argument("tearlab::validation::resolve: link_distance must be positive");
  r.min_cluster_extent = options.min_cluster_extent * h;
  r.bin_width = or_default(options.bin_width * h, std::max(2.0 * h, 0.1 * D));
  if (!(r.bin_width > 0.0)) throw std::invalid_argument("tearlab::validation::resolve: bin_width must be positive");
  r.band_gap = or_default(options.band_gap * h, r.link_distance);
  r.join_overlap = or_default(options.join_overlap * h, 2.0 * r.bin_width);
  r.transient_length = or_default(options.transient_length * h, D);
  r.side_hysteresis = or_default(options.side_hysteresis * h, std::max(h, D / 20.0));
  r.tongue_origin = options.tongue_origin * h;  // stays NaN: chosen from the cracks
  r.tongue_min_width = or_default(options.tongue_min_width * h, 2.0 * r.band_gap);
  r.petal_r_min = options.petal_r_min * h;  // stays NaN: chosen from the points
  if (std::isnan(options.force_transient)) {
    r.force_transient = std::isfinite(travel) && travel > 0.0 ? std::min(D, 0.5 * travel) : D;
  } else {
    r.force_transient = options.force_transient * h;
  }
  return r;
}

Eigen::Vector3d unit_tool_direction(const Setup& setup) {
  const double len = setup.tool_direction.norm();
  if (!(len > 1e-12)) return Eigen::Vector3d::UnitX();
  return setup.tool_direction / len;
}

PathFrame path_frame(const Setup& setup) {
  PathFrame f;
  f.origin = Eigen::Vector2d(setup.tool_start.x(), setup.tool_start.y());
  Eigen::Vector2d d(setup.tool_direction.x(), setup.tool_direction.y());
  const double len = d.norm();
  f.direction = len > 1e-12 ? Eigen::Vector2d(d / len) : Eigen::Vector2d::UnitX();
  f.normal = Eigen::Vector2d(-f.direction.y(), f.direction.x());  // e_z × d
  return f;
}

}  // namespace tearlab::validation
