#include "meshing/random_band.hpp"

#include "meshing/detail/geometry2d.hpp"
#include "meshing/detail/rng.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tearlab::meshing {
namespace {

// SplitMix64's finaliser (Steele, Lea & Flood, OOPSLA 2014), applied to the seed xor a tag, so
// that the band's stream is not the lattice's for the same sheet.seed (the lattice seeds its
// std::mt19937_64 with the seed itself, meshing/random_lattice.hpp)
std::uint64_t band_stream_seed(std::uint64_t seed) {
  std::uint64_t z = seed ^ 0x62616e645f6d7368ULL;  // "band_msh"
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::vector<std::array<double, 2>> random_band_nodes(const RandomBandOptions& opt,
                                                     const std::vector<Segment2>& boundary,
                                                     const std::function<bool(double, double)>& inside) {
  const double wx = opt.x_max - opt.x_min, wy = opt.y_max - opt.y_min, s = opt.spacing;
  if (!(wx > 0.0 && wy > 0.0 && std::isfinite(wx) && std::isfinite(wy)))
    throw std::invalid_argument("random_band_nodes: the band's box is empty");
  if (!(s > 0.0 && std::isfinite(s))) throw std::invalid_argument("random_band_nodes: spacing must be > 0");
  if (!(opt.min_spacing >= 0.1 && opt.min_spacing <= 2.0))
    throw std::invalid_argument("random_band_nodes: min_spacing must lie in [0.1, 2]");
  if (!(opt.density > 0.0 && opt.density <= 10.0))
    throw std::invalid_argument("random_band_nodes: density must lie in (0, 10]");
  if (!(opt.clearance >= 0.0 && std::isfinite(opt.clearance)))
    throw std::invalid_argument("random_band_nodes: clearance must be >= 0");
  if (opt.max_attempts_per_node < 1) throw std::invalid_argument("random_band_nodes: max_attempts_per_node must be >= 1");
  const double d_min = opt.min_spacing * s, clear = opt.clearance * s;
  auto usable = [&](double x, double y) {
    if (!inside(x, y)) return false;
    for (const auto& seg : boundary)
      if (detail::point_segment_distance({x, y}, {seg.a[0], seg.a[1]}, {seg.b[0], seg.b[1]}) < clear) return false;
    return true;
  };

  // usable area on a 256 x 256 grid of cell centres
  constexpr int G = 256;
  int hits = 0;
  for (int i = 0; i < G; ++i)
    for (int j = 0; j < G; ++j)
      hits += usable(opt.x_min + (i + 0.5) * wx / G, opt.y_min + (j + 0.5) * wy / G) ? 1 : 0;
  const double area = wx * wy * hits / double(G * G);
  const double rho = opt.density * 2.0 / (std::sqrt(3.0) * s * s);
  const auto target = static_cast<std::size_t>(std::llround(rho * area));

  // background grid of cell d_min / sqrt(2): at most one node per cell
  const double cell = d_min / std::sqrt(2.0);
  const int nx = std::max(1, static_cast<int>(std::ceil(wx / cell))), ny = std::max(1, static_cast<int>(std::ceil(wy / cell)));
  std::vector<int> grid(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), -1);
  std::vector<std::array<double, 2>> nodes;
  nodes.reserve(target);
  detail::Rng rng(band_stream_seed(opt.seed));
  const std::size_t max_attempts = static_cast<std::size_t>(opt.max_attempts_per_node) * std::max<std::size_t>(target, 1);
  const double d2 = d_min * d_min;
  for (std::size_t attempt = 0; nodes.size() < target; ++attempt) {
    if (attempt >= max_attempts)
      throw std::runtime_error("random_band_nodes: placed " + std::to_string(nodes.size()) + " of " +
                               std::to_string(target) + " nodes in " + std::to_string(max_attempts) +
                               " candidates (min_spacing too large)");
    const double x = opt.x_min + rng.uniform() * wx, y = opt.y_min + rng.uniform() * wy;
    if (!usable(x, y)) continue;
    const int ci = std::min(nx - 1, static_cast<int>((x - opt.x_min) / cell));
    const int cj = std::min(ny - 1, static_cast<int>((y - opt.y_min) / cell));
    bool ok = true;
    for (int i = std::max(0, ci - 2); ok && i <= std::min(nx - 1, ci + 2); ++i)
      for (int j = std::max(0, cj - 2); ok && j <= std::min(ny - 1, cj + 2); ++j) {
        const int k = grid[static_cast<std::size_t>(i) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(j)];
        if (k < 0) continue;
        const double ex = nodes[static_cast<std::size_t>(k)][0] - x, ey = nodes[static_cast<std::size_t>(k)][1] - y;
        if (ex * ex + ey * ey < d2) ok = false;
      }
    if (!ok) continue;
    grid[static_cast<std::size_t>(ci) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(cj)] =
        static_cast<int>(nodes.size());
    nodes.push_back({x, y});
  }
  return nodes;
}

}  // namespace tearlab::meshing
