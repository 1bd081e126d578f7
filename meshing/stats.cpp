#include "meshing/stats.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace tearlab::meshing {

LatticeStats lattice_stats(const Lattice& lat, double h) {
  LatticeStats s;
  const int n = lat.num_sites();
  s.sites = static_cast<std::size_t>(n);
  s.bonds = lat.bonds.size();
  s.triangles = lat.triangles.size();
  if (n == 0 || !(h > 0.0)) return s;

  std::vector<int> z(static_cast<std::size_t>(n), 0);
  double lsum = 0.0;
  s.bond_min = std::numeric_limits<double>::infinity();
  s.dual_min_interior = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < lat.bonds.size(); ++b) {
    const auto [i, j] = lat.bonds[b];
    ++z[static_cast<std::size_t>(i)];
    ++z[static_cast<std::size_t>(j)];
    const double l = (lat.X.col(i) - lat.X.col(j)).norm();
    lsum += l;
    s.bond_min = std::min(s.bond_min, l);
    s.bond_max = std::max(s.bond_max, l);
    if (b < lat.bond_dual_length.size()) {
      const double d = lat.bond_dual_length[b];
      s.dual_area += 0.5 * l * d;
      if (d <= 0.0) ++s.nonpositive_duals;
      if (lat.edge_flags[static_cast<std::size_t>(i)] == 0 && lat.edge_flags[static_cast<std::size_t>(j)] == 0)
        s.dual_min_interior = std::min(s.dual_min_interior, d / h);
    }
  }
  if (!lat.bonds.empty()) s.bond_mean = lsum / static_cast<double>(lat.bonds.size()) / h;
  s.bond_min /= h;
  s.bond_max /= h;

  const int zmax = *std::max_element(z.begin(), z.end());
  s.coordination_histogram.assign(static_cast<std::size_t>(zmax) + 1, 0);
  double zint = 0.0, aint = 0.0, abnd = 0.0;
  s.site_area_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    ++s.coordination_histogram[static_cast<std::size_t>(z[ui])];
    const double a = ui < lat.site_area.size() ? lat.site_area[ui] : 0.0;
    s.total_area += a;
    s.site_area_min = std::min(s.site_area_min, a / (h * h));
    if (lat.edge_flags[ui] == 0) {
      ++s.interior_sites;
      zint += z[ui];
      aint += a;
    } else {
      ++s.boundary_sites;
      abnd += a;
    }
  }
  s.coordination_mean = 2.0 * static_cast<double>(s.bonds) / n;
  if (s.interior_sites) {
    s.coordination_mean_interior = zint / static_cast<double>(s.interior_sites);
    s.site_area_mean_interior = aint / static_cast<double>(s.interior_sites) / (h * h);
  }
  if (s.boundary_sites) s.site_area_mean_boundary = abnd / static_cast<double>(s.boundary_sites) / (h * h);
  s.site_area_mean = s.total_area / n / (h * h);
  return s;
}

double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const double area = 0.5 * (b - a).cross(c - a).norm();
  if (!(area > 0.0)) return 0.0;
  const double r_in = 2.0 * area / (la + lb + lc);
  const double r_out = la * lb * lc / (4.0 * area);
  return 2.0 * r_in / r_out;
}

MeshStats mesh_stats(const TriMesh& mesh) {
  MeshStats s;
  s.nodes = static_cast<std::size_t>(mesh.num_nodes());
  s.elements = mesh.F.size();
  if (mesh.F.empty()) return s;
  constexpr double kPi = 3.14159265358979323846;
  s.quality_min = s.angle_min_deg = s.edge_min = s.element_area_min = std::numeric_limits<double>::infinity();
  double qsum = 0.0, esum = 0.0;
  for (const auto& f : mesh.F) {
    const Eigen::Vector3d p[3] = {mesh.V.col(f[0]), mesh.V.col(f[1]), mesh.V.col(f[2])};
    const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    s.total_area += area;
    s.element_area_min = std::min(s.element_area_min, area);
    s.element_area_max = std::max(s.element_area_max, area);
    const double q = triangle_quality(p[0], p[1], p[2]);
    s.quality_min = std::min(s.quality_min, q);
    qsum += q;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      const double ang = std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / kPi;
      s.angle_min_deg = std::min(s.angle_min_deg, ang);
      s.angle_max_deg = std::max(s.angle_max_deg, ang);
      const double l = u.norm();
      s.edge_min = std::min(s.edge_min, l);
      s.edge_max = std::max(s.edge_max, l);
      esum += l;
    }
  }
  s.quality_mean = qsum / static_cast<double>(mesh.F.size());
  s.edge_mean = esum / (3.0 * static_cast<double>(mesh.F.size()));
  return s;
}

std::string format_stats(const LatticeStats& s) {
  std::ostringstream os;
  os << std::setprecision(5);
  os << "random lattice\n"
     << "  sites: " << s.sites << " (interior " << s.interior_sites << ", boundary " << s.boundary_sites << ")\n"
     << "  bonds: " << s.bonds << "\n"
     << "  triangles: " << s.triangles << "\n"
     << "  bond length / h: mean " << s.bond_mean << ", min " << s.bond_min << ", max " << s.bond_max << "\n"
     << "  coordination: mean " << s.coordination_mean << ", interior " << s.coordination_mean_interior << "\n"
     << "  coordination histogram:";
  for (std::size_t z = 0; z < s.coordination_histogram.size(); ++z)
    if (s.coordination_histogram[z]) os << " " << z << ":" << s.coordination_histogram[z];
  os << "\n"
     << "  site area / h^2: mean " << s.site_area_mean << ", interior " << s.site_area_mean_interior
     << ", boundary " << s.site_area_mean_boundary << ", min " << s.site_area_min << "\n"
     << "  total area: " << std::setprecision(10) << s.total_area << "\n"
     << "  sum L*dual/2: " << s.dual_area << std::setprecision(5) << "\n"
     << "  Voronoi facet / h: interior min " << s.dual_min_interior << ", bonds with facet <= 0: "
     << s.nonpositive_duals << "\n";
  return os.str();
}

std::string format_stats(const MeshStats& s) {
  std::ostringstream os;
  os << std::setprecision(5);
  os << "triangle mesh\n"
     << "  nodes: " << s.nodes << "\n"
     << "  elements: " << s.elements << "\n"
     << "  total area: " << std::setprecision(10) << s.total_area << std::setprecision(5) << "\n"
     << "  quality 2 r_in/r_out: min " << s.quality_min << ", mean " << s.quality_mean << "\n"
     << "  angles (deg): min " << s.angle_min_deg << ", max " << s.angle_max_deg << "\n"
     << "  edge length: min " << s.edge_min << ", mean " << s.edge_mean << ", max " << s.edge_max << "\n"
     << "  element area: min " << s.element_area_min << ", max " << s.element_area_max << "\n";
  return os.str();
}

}  // namespace tearlab::meshing
