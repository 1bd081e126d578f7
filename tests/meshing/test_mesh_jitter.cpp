// meshing::jitter_interior_nodes on gmsh's mesh of a slit sheet (the tearing runs' FEM mesh):
//  - the boundary, the slit's two faces and its tip keep their places; the interior nodes move in
//    x and y only, each by at most a l_min (the shortest edge at the node), and most of them move;
//  - every triangle keeps its orientation and at least half its area;
//  - the same seed gives the same mesh, another seed another one; amplitude 0 changes nothing;
//  - an amplitude outside [0, 0.3] and a mesh that is not planar are errors.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "meshing/fem_mesh.hpp"
#include "meshing/mesh_jitter.hpp"
#include "slit_sheet.hpp"

namespace msh = tearlab::meshing;

namespace {

msh::TriMesh slit_sheet() { return msh::testing::slit_sheet({40, 20, 10, 3, 1.5, 4}); }
using msh::testing::signed_area;

}  // namespace

TEST(MeshJitter, InteriorNodesMoveWithinTheirShortestEdgeAndEveryTriangleKeepsHalfItsArea) {
  const msh::TriMesh m0 = slit_sheet();
  msh::TriMesh m = m0;
  const double a = 0.2;
  const int moved = msh::jitter_interior_nodes(m, a, 7);
  int interior = 0;
  for (auto f : m0.edge_flags) interior += f == 0;
  ASSERT_GT(interior, 100);
  EXPECT_GT(moved, 0.9 * interior) << moved << " of " << interior;
  EXPECT_LE(moved, interior);

  std::vector<double> l_min(static_cast<std::size_t>(m0.num_nodes()), 1e300);
  for (const auto& t : m0.F)
    for (int k = 0; k < 3; ++k) {
      const int p = t[static_cast<std::size_t>(k)], q = t[static_cast<std::size_t>((k + 1) % 3)];
      const double l = (m0.V.col(q) - m0.V.col(p)).norm();
      l_min[static_cast<std::size_t>(p)] = std::min(l_min[static_cast<std::size_t>(p)], l);
      l_min[static_cast<std::size_t>(q)] = std::min(l_min[static_cast<std::size_t>(q)], l);
    }
  double largest = 0;
  for (int v = 0; v < m.num_nodes(); ++v) {
    const double d = (m.V.col(v) - m0.V.col(v)).norm();
    EXPECT_EQ(m.V(2, v), m0.V(2, v)) << v;
    if (m0.edge_flags[static_cast<std::size_t>(v)] != 0) {
      EXPECT_EQ(d, 0.0) << "boundary node " << v << " moved";
    } else {
      EXPECT_LE(d, a * l_min[static_cast<std::size_t>(v)] * (1 + 1e-12)) << v;
      largest = std::max(largest, d / l_min[static_cast<std::size_t>(v)]);
    }
  }
  EXPECT_GT(largest, 0.5 * a) << "the moves are not of the amplitude asked for";
  for (std::size_t f = 0; f < m.F.size(); ++f) {
    const double a0 = signed_area(m0, m0.F[f]), a1 = signed_area(m, m.F[f]);
    ASSERT_GT(a0, 0) << "gmsh's triangles are counter-clockwise";
    EXPECT_GE(a1, 0.5 * a0) << "triangle " << f;
  }
}

TEST(MeshJitter, TheSeedChoosesTheMeshAndZeroAmplitudeChangesNothing) {
  const msh::TriMesh m0 = slit_sheet();
  msh::TriMesh a = m0, b = m0, c = m0, z = m0;
  msh::jitter_interior_nodes(a, 0.2, 1);
  msh::jitter_interior_nodes(b, 0.2, 1);
  msh::jitter_interior_nodes(c, 0.2, 2);
  EXPECT_EQ(msh::jitter_interior_nodes(z, 0.0, 1), 0);
  EXPECT_TRUE(a.V == b.V);
  EXPECT_FALSE(a.V == c.V);
  EXPECT_TRUE(z.V == m0.V);
}

TEST(MeshJitter, AnAmplitudeOutOfRangeOrACurvedMeshIsAnError) {
  msh::TriMesh m = slit_sheet();
  EXPECT_THROW(msh::jitter_interior_nodes(m, 0.31, 1), std::invalid_argument);
  EXPECT_THROW(msh::jitter_interior_nodes(m, -0.1, 1), std::invalid_argument);
  EXPECT_THROW(msh::jitter_interior_nodes(m, std::nan(""), 1), std::invalid_argument);
  m.V(2, 0) = 0.5;
  EXPECT_THROW(msh::jitter_interior_nodes(m, 0.1, 1), std::invalid_argument);
}
