// Tests of meshing/stats.hpp on hand-made lattices and meshes with known answers.
#include "meshing/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace msh = tearlab::meshing;

TEST(Stats, TriangleQuality) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0.5, std::sqrt(3.0) / 2, 0);
  EXPECT_NEAR(msh::triangle_quality(a, b, c), 1.0, 1e-14);
  // Right isosceles, legs 1: r_in = (2 - sqrt 2)/2, r_out = sqrt(2)/2.
  const double q = 2.0 * (2.0 - std::sqrt(2.0)) / 2.0 / (std::sqrt(2.0) / 2.0);
  EXPECT_NEAR(msh::triangle_quality(a, b, Eigen::Vector3d(0, 1, 0)), q, 1e-14);
  EXPECT_EQ(msh::triangle_quality(a, b, Eigen::Vector3d(2, 0, 0)), 0.0);
  // Invariant under rotation out of the plane.
  EXPECT_NEAR(msh::triangle_quality(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 1, 0)), q, 1e-14);
}

TEST(Stats, MeshStatsOfUnitSquare) {
  msh::TriMesh m;
  m.V.resize(3, 4);
  m.V << 0, 1, 1, 0,  //
      0, 0, 1, 1,     //
      0, 0, 0, 0;
  m.F = {{0, 1, 2}, {0, 2, 3}};
  const msh::MeshStats s = msh::mesh_stats(m);
  EXPECT_EQ(s.nodes, 4u);
  EXPECT_EQ(s.elements, 2u);
  EXPECT_NEAR(s.total_area, 1.0, 1e-15);
  EXPECT_NEAR(s.angle_min_deg, 45.0, 1e-12);
  EXPECT_NEAR(s.angle_max_deg, 90.0, 1e-12);
  EXPECT_NEAR(s.quality_min, 2.0 * (2.0 - std::sqrt(2.0)) / std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(s.edge_max, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(s.edge_mean, (4.0 + 2.0 * std::sqrt(2.0)) / 6.0, 1e-15);
  const std::string txt = msh::format_stats(s);
  EXPECT_NE(txt.find("elements: 2"), std::string::npos) << txt;
  EXPECT_NE(txt.find("quality"), std::string::npos) << txt;
}

TEST(Stats, LatticeStatsOfHandMadeLattice) {
  // Unit square split along a diagonal, h = 1: 4 sites, 5 bonds, 2 right triangles. The
  // circumcentre of each triangle is the midpoint of the diagonal, so the diagonal's facet is 0,
  // each side's facet is 1/2, and every site owns 1/4.
  msh::Lattice lat;
  lat.X.resize(3, 4);
  lat.X << 0, 1, 1, 0,  //
      0, 0, 1, 1,       //
      0, 0, 0, 0;
  lat.bonds = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {2, 3}};
  lat.triangles = {{0, 1, 2}, {0, 2, 3}};
  lat.site_area = {0.25, 0.25, 0.25, 0.25};
  lat.bond_dual_length = {0.5, 0.0, 0.5, 0.5, 0.5};
  lat.edge_flags = {1 | 4, 2 | 4, 2 | 8, 1 | 8};
  const msh::LatticeStats s = msh::lattice_stats(lat, 1.0);
  EXPECT_EQ(s.sites, 4u);
  EXPECT_EQ(s.bonds, 5u);
  EXPECT_EQ(s.boundary_sites, 4u);
  EXPECT_EQ(s.interior_sites, 0u);
  EXPECT_NEAR(s.bond_min, 1.0, 1e-15);
  EXPECT_NEAR(s.bond_max, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(s.bond_mean, (4.0 + std::sqrt(2.0)) / 5.0, 1e-15);
  EXPECT_NEAR(s.coordination_mean, 2.5, 1e-15);
  ASSERT_EQ(s.coordination_histogram.size(), 4u);
  EXPECT_EQ(s.coordination_histogram[2], 2u);
  EXPECT_EQ(s.coordination_histogram[3], 2u);
  EXPECT_NEAR(s.total_area, 1.0, 1e-15);
  EXPECT_NEAR(s.dual_area, 1.0, 1e-15);  // 4 * (1 * 0.5 / 2)
  EXPECT_EQ(s.nonpositive_duals, 1u);
  // Lengths scale with h: h = 0.5 doubles lengths in units of h and quadruples areas.
  const msh::LatticeStats s2 = msh::lattice_stats(lat, 0.5);
  EXPECT_NEAR(s2.bond_min, 2.0, 1e-15);
  EXPECT_NEAR(s2.site_area_mean, 1.0, 1e-15);
  const std::string txt = msh::format_stats(s);
  EXPECT_NE(txt.find("sites: 4"), std::string::npos) << txt;
  EXPECT_NE(txt.find("2:2 3:2"), std::string::npos) << txt;
}
