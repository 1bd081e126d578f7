// Tests of the gmsh-based meshes (meshing/fem_mesh.hpp) and of the lattice in a user's mesh.
#include "meshing/fem_mesh.hpp"
#include "meshing/random_lattice.hpp"
#include "meshing/stats.hpp"

#include <Eigen/Geometry>
#include <gmsh.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <unistd.h>

namespace msh = tearlab::meshing;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A fresh scratch directory per test process, removed when the tests end.
fs::path scratch_path() {
  return fs::temp_directory_path() / ("tearlab_meshing_test_" + std::to_string(::getpid()));
}
const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = scratch_path();
    fs::create_directories(d);
    return d;
  }();
  return dir;
}
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_path(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

double element_size(const msh::TriMesh& m, const std::array<int, 3>& f) {
  return ((m.V.col(f[0]) - m.V.col(f[1])).norm() + (m.V.col(f[1]) - m.V.col(f[2])).norm() +
          (m.V.col(f[2]) - m.V.col(f[0])).norm()) / 3.0;
}

Eigen::Vector3d centroid(const msh::TriMesh& m, const std::array<int, 3>& f) {
  return (m.V.col(f[0]) + m.V.col(f[1]) + m.V.col(f[2])) / 3.0;
}

// Edges used by exactly one triangle.
std::vector<std::array<int, 2>> boundary_edges(const msh::TriMesh& m) {
  std::map<std::array<int, 2>, int> count;
  for (const auto& f : m.F)
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<std::array<int, 2>> out;
  for (const auto& [e, c] : count)
    if (c == 1) out.push_back(e);
  return out;
}

void expect_ccw(const msh::TriMesh& m) {
  for (const auto& f : m.F) {
    const Eigen::Vector3d n = (m.V.col(f[1]) - m.V.col(f[0])).cross(m.V.col(f[2]) - m.V.col(f[0]));
    ASSERT_GT(n.z(), 0.0);
  }
}

const msh::SheetGeometry kNotched{60.0, 30.0, 15.0, 3.0, 2.0};

msh::FemMeshOptions band_options() {
  msh::FemMeshOptions o;
  o.size = 2.0;
  o.band_size = 0.5;
  o.band_halfwidth = 3.0;
  o.band_transition = 4.0;
  return o;
}

}  // namespace

TEST(FemMesh, NotchedSheetAreaQualityAndBand) {
  const msh::SheetGeometry& g = kNotched;
  const msh::FemMeshOptions o = band_options();
  const msh::TriMesh m = msh::make_fem_mesh(g, o);
  const msh::MeshStats s = msh::mesh_stats(m);
  ASSERT_GT(s.elements, 100u);
  EXPECT_NEAR(s.total_area, g.length * g.width - g.notch_length * g.notch_width, 1e-9 * 1800.0);
  EXPECT_GT(s.quality_min, 0.5);
  EXPECT_GT(s.quality_mean, 0.9);
  EXPECT_GT(s.angle_min_deg, 25.0);
  expect_ccw(m);
  EXPECT_EQ(m.V.row(2).cwiseAbs().maxCoeff(), 0.0);
  // Band: elements ahead of the tip with |y - notch_y| < halfwidth vs. elements clearly outside.
  double in_sum = 0.0, out_sum = 0.0;
  int in_n = 0, out_n = 0;
  for (const auto& f : m.F) {
    const Eigen::Vector3d c = centroid(m, f);
    const double dy = std::abs(c.y() - g.notch_y);
    if (c.x() > g.notch_length && dy < o.band_halfwidth - 0.5) {
      in_sum += element_size(m, f);
      ++in_n;
    } else if (dy > o.band_halfwidth + o.band_transition + o.size) {
      out_sum += element_size(m, f);
      ++out_n;
    }
  }
  ASSERT_GT(in_n, 50);
  ASSERT_GT(out_n, 50);
  const double ratio = (in_sum / in_n) / (out_sum / out_n);
  EXPECT_LT(ratio, 0.4);   // target 0.5 / 2 = 0.25
  EXPECT_GT(ratio, 0.15);
  // No element inside the notch.
  for (const auto& f : m.F) {
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_FALSE(c.x() < g.notch_length && std::abs(c.y() - g.notch_y) < 0.5 * g.notch_width);
  }
}

TEST(FemMesh, EdgeFlagsAndGroups) {
  const msh::SheetGeometry& g = kNotched;
  const msh::TriMesh m = msh::make_fem_mesh(g, band_options());
  ASSERT_EQ(m.edge_flags.size(), static_cast<std::size_t>(m.num_nodes()));
  const double tol = 1e-9;
  for (int i = 0; i < m.num_nodes(); ++i) {
    const double x = m.V(0, i), y = m.V(1, i);
    const auto f = m.edge_flags[static_cast<std::size_t>(i)];
    EXPECT_EQ((f & msh::edge::X0) != 0, std::abs(x) < tol);
    EXPECT_EQ((f & msh::edge::X1) != 0, std::abs(x - g.length) < tol);
    EXPECT_EQ((f & msh::edge::Y0) != 0, std::abs(y + g.width / 2) < tol);
    EXPECT_EQ((f & msh::edge::Y1) != 0, std::abs(y - g.width / 2) < tol);
  }
  // Every boundary edge has both nodes in a common group.
  for (const auto& [a, b] : boundary_edges(m))
    EXPECT_NE(m.edge_flags[static_cast<std::size_t>(a)] & m.edge_flags[static_cast<std::size_t>(b)], 0);
  for (const char* name : {"x0", "x1", "y0", "y1", "notch"}) {
    ASSERT_TRUE(m.node_groups.count(name)) << name;
    const auto& nodes = m.node_groups.at(name);
    EXPECT_GT(nodes.size(), 2u) << name;
    EXPECT_TRUE(std::is_sorted(nodes.begin(), nodes.end()));
    for (int v : nodes) EXPECT_TRUE(m.edge_flags[static_cast<std::size_t>(v)] & msh::edge_bit_from_name(name));
  }
}

TEST(FemMesh, SlitHasDuplicatedFaceNodes) {
  const msh::SheetGeometry g{60.0, 30.0, 20.0, 0.0, 0.0};
  const msh::FemMeshOptions o = band_options();
  const msh::TriMesh m = msh::make_fem_mesh(g, o);
  const msh::MeshStats s = msh::mesh_stats(m);
  EXPECT_NEAR(s.total_area, 1800.0, 1e-9 * 1800.0);
  expect_ccw(m);
  // Nodes on the slit line (x < tip): each position appears twice; the tip once.
  std::map<double, int> at_x;
  for (int i = 0; i < m.num_nodes(); ++i)
    if (std::abs(m.V(1, i)) < 1e-12 && m.V(0, i) <= g.notch_length + 1e-12) ++at_x[m.V(0, i)];
  ASSERT_GE(at_x.size(), 5u);
  for (const auto& [x, c] : at_x) EXPECT_EQ(c, x < g.notch_length - 1e-9 ? 2 : 1) << "x = " << x;
  // Triangles above and below the slit share no node with x < tip.
  std::set<int> above, below;
  for (const auto& f : m.F) {
    const double yc = centroid(m, f).y();
    for (int v : f)
      if (std::abs(m.V(1, v)) < 1e-12 && m.V(0, v) < g.notch_length - 1e-9) (yc > 0 ? above : below).insert(v);
  }
  for (int v : above) EXPECT_EQ(below.count(v), 0u);
  // The boundary (edges used once) includes both slit faces: length 2(L + W) + 2 * slit length.
  double blen = 0.0;
  for (const auto& [a, b] : boundary_edges(m)) blen += (m.V.col(a) - m.V.col(b)).norm();
  EXPECT_NEAR(blen, 2 * (60.0 + 30.0) + 2 * 20.0, 1e-9 * 200);
  EXPECT_FALSE(m.node_groups.at("notch").empty());
  // Refined ahead of the tip: elements touching the tip node are band-sized.
  int tip = -1;
  for (int i = 0; i < m.num_nodes(); ++i)
    if (std::abs(m.V(0, i) - g.notch_length) < 1e-12 && std::abs(m.V(1, i)) < 1e-12) tip = i;
  ASSERT_GE(tip, 0);
  for (const auto& f : m.F)
    if (f[0] == tip || f[1] == tip || f[2] == tip) {
      EXPECT_LT(element_size(m, f), 2.0 * o.band_size);
    }
  // The lattice-in-mesh generator refuses coincident boundary parts (use make_random_lattice).
  EXPECT_THROW(msh::make_random_lattice_in_mesh(m, 1.0, 1), std::runtime_error);
}

TEST(FemMesh, RepeatedCallsAreIdentical) {
  msh::FemMeshOptions o;
  o.size = 3.0;
  const msh::TriMesh a = msh::make_fem_mesh({30.0, 20.0}, o);
  const msh::TriMesh b = msh::make_fem_mesh({30.0, 20.0}, o);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  EXPECT_THROW(msh::make_fem_mesh({30.0, 20.0, 40.0, 1.0, 0.0}, o), std::invalid_argument);
  o.size = 0.0;
  EXPECT_THROW(msh::make_fem_mesh({30.0, 20.0}, o), std::invalid_argument);
}

TEST(LoadMesh, GeoFileWithPhysicalCurves) {
  const fs::path geo = scratch() / "square.geo";
  write_file(geo,
             "lc = 1.0;\n"
             "Point(1) = {0, -5, 0, lc}; Point(2) = {10, -5, 0, lc};\n"
             "Point(3) = {10, 5, 0, lc}; Point(4) = {0, 5, 0, lc};\n"
             "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
             "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
             "Physical Curve(\"x0\") = {4};\n"
             "Physical Curve(\"clamp\") = {2};\n"
             "Physical Curve(7) = {1};\n"
             "Physical Surface(\"sheet\") = {1};\n");
  const msh::TriMesh m = msh::load_mesh_file(geo.string());
  const msh::MeshStats s = msh::mesh_stats(m);
  EXPECT_NEAR(s.total_area, 100.0, 1e-9 * 100);
  EXPECT_GT(s.elements, 100u);
  EXPECT_GT(s.quality_min, 0.5);
  expect_ccw(m);
  ASSERT_TRUE(m.node_groups.count("x0"));
  ASSERT_TRUE(m.node_groups.count("clamp"));
  ASSERT_TRUE(m.node_groups.count("curve_7"));
  for (int v : m.node_groups.at("x0")) {
    EXPECT_NEAR(m.V(0, v), 0.0, 1e-12);
    EXPECT_TRUE(m.edge_flags[static_cast<std::size_t>(v)] & msh::edge::X0);
  }
  for (int v : m.node_groups.at("clamp")) EXPECT_NEAR(m.V(0, v), 10.0, 1e-12);
  for (int v : m.node_groups.at("curve_7")) EXPECT_NEAR(m.V(1, v), -5.0, 1e-12);
  EXPECT_EQ(m.node_groups.at("x0").size(), 11u);  // 10 segments of size 1
  // Only "x0" is an edge name; the other 29 boundary nodes (perimeter 40, size 1) get OTHER.
  int x0 = 0, other = 0, interior = 0;
  for (auto f : m.edge_flags) {
    x0 += f == msh::edge::X0;
    other += f == msh::edge::OTHER;
    interior += f == 0;
  }
  EXPECT_EQ(x0, 11);
  EXPECT_EQ(other, 29);
  EXPECT_EQ(x0 + other + interior, m.num_nodes());
}

TEST(LoadMesh, MshFilesWrittenByGmsh) {
  const fs::path geo = scratch() / "disc.geo";
  write_file(geo,
             "SetFactory(\"OpenCASCADE\");\n"
             "Rectangle(1) = {0, 0, 0, 8, 4};\n"
             "Disk(2) = {4, 2, 0, 1};\n"
             "BooleanDifference{ Surface{1}; Delete; }{ Surface{2}; Delete; }\n"
             "Mesh.MeshSizeMax = 0.4;\n"
             "Physical Curve(\"hole\") = {5};\n"
             "Physical Surface(\"plate\") = {1};\n");
  for (const double version : {4.1, 2.2}) {
    const fs::path out = scratch() / ("disc_v" + std::to_string(static_cast<int>(version * 10)) + ".msh");
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(geo.string());
    gmsh::model::mesh::generate(2);
    gmsh::option::setNumber("Mesh.MshFileVersion", version);
    gmsh::write(out.string());
    gmsh::finalize();

    const msh::TriMesh m = msh::load_mesh_file(out.string());
    const msh::MeshStats s = msh::mesh_stats(m);
    EXPECT_NEAR(s.total_area, 32.0 - kPi, 0.15) << version;  // polygonal hole (~16 chords)
    EXPECT_GT(s.quality_min, 0.4) << version;
    expect_ccw(m);
    // No node inside the hole; nodes of "hole" on the circle.
    for (int i = 0; i < m.num_nodes(); ++i)
      EXPECT_GE((m.V.col(i).head<2>() - Eigen::Vector2d(4, 2)).norm(), 1.0 - 1e-9);
    ASSERT_TRUE(m.node_groups.count("hole")) << version;
    EXPECT_GT(m.node_groups.at("hole").size(), 10u);
    for (int v : m.node_groups.at("hole"))
      EXPECT_NEAR((m.V.col(v).head<2>() - Eigen::Vector2d(4, 2)).norm(), 1.0, 1e-6);
  }
}

TEST(LoadMesh, ErrorsNameThePath) {
  const std::string missing = (scratch() / "does_not_exist.msh").string();
  try {
    msh::load_mesh_file(missing);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const fs::path garbage = scratch() / "garbage.msh";
  write_file(garbage, "this is not a mesh\n");
  EXPECT_THROW(msh::load_mesh_file(garbage.string()), std::runtime_error);
  const fs::path lines = scratch() / "lines.geo";
  write_file(lines, "Point(1) = {0, 0, 0, 0.5}; Point(2) = {3, 0, 0, 0.5}; Line(1) = {1, 2};\n");
  try {
    msh::load_mesh_file(lines.string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no 3-node triangles"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(lines.string()), std::string::npos) << e.what();
  }
  // A .geo with a syntax error: error with the path, and gmsh's parser still works afterwards.
  const fs::path bad = scratch() / "bad.geo";
  write_file(bad, "Point(1) = {0, 0, 0 0.5};\nPoint(2) = {1, 0, 0, 0.5};\n");
  try {
    msh::load_mesh_file(bad.string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  const fs::path good = scratch() / "good.geo";
  write_file(good, "Point(1) = {0, 0, 0, 0.5}; Point(2) = {2, 0, 0, 0.5}; Point(3) = {0, 2, 0, 0.5};\n"
                   "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};\n"
                   "Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};\n");
  EXPECT_NEAR(msh::mesh_stats(msh::load_mesh_file(good.string())).total_area, 2.0, 1e-12);
  // A .msh saved with physical curves only has no triangles: the message says why.
  const fs::path curves_only = scratch() / "curves_only.msh";
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(good.string());
  gmsh::model::addPhysicalGroup(1, {1}, 1);
  gmsh::model::mesh::generate(2);
  gmsh::write(curves_only.string());
  gmsh::finalize();
  try {
    msh::load_mesh_file(curves_only.string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Physical Surface"), std::string::npos) << e.what();
  }
  // The module still works after errors.
  msh::FemMeshOptions o;
  o.size = 5.0;
  EXPECT_GT(msh::make_fem_mesh({20.0, 10.0}, o).num_elements(), 10);
}

TEST(LatticeInMesh, FemMeshOfNotchedSheet) {
  // A straight-edged domain: the lattice in the mesh must match the sheet area exactly.
  const msh::SheetGeometry& g = kNotched;
  msh::FemMeshOptions o;
  o.size = 3.0;
  const msh::TriMesh m = msh::make_fem_mesh(g, o);
  const msh::Lattice lat = msh::make_random_lattice_in_mesh(m, 1.0, 9);
  const msh::LatticeStats s = msh::lattice_stats(lat, 1.0);
  EXPECT_NEAR(s.total_area, g.area(), 1e-9 * g.area());
  EXPECT_NEAR(s.dual_area, g.area(), 1e-9 * g.area());
  EXPECT_NEAR(s.site_area_mean_interior, 1.0, 0.03);
  EXPECT_GE(s.bond_min, 0.7 - 1e-12);
  EXPECT_GT(s.coordination_mean_interior, 5.8);
  EXPECT_LT(s.coordination_mean_interior, 6.2);
  EXPECT_EQ(s.nonpositive_duals, 0u);
  // Edge bits come from the mesh's node flags.
  int x0 = 0, notch = 0;
  for (int i = 0; i < lat.num_sites(); ++i) {
    const auto f = lat.edge_flags[static_cast<std::size_t>(i)];
    if (f & msh::edge::X0) {
      ++x0;
      EXPECT_NEAR(lat.X(0, i), 0.0, 1e-9);
    }
    if (f & msh::edge::NOTCH) ++notch;
    if (f & msh::edge::Y1) {
      EXPECT_NEAR(lat.X(1, i), g.width / 2, 1e-9);
    }
  }
  EXPECT_EQ(x0, 13 + 17);  // x = 0 pieces of length 11.5 and 15.5: 12 and 16 segments
  EXPECT_GT(notch, 2 * 15);
  for (const auto& [i, j] : lat.bonds) {
    const Eigen::Vector3d c = 0.5 * (lat.X.col(i) + lat.X.col(j));
    EXPECT_FALSE(c.x() < g.notch_length - 1e-9 && std::abs(c.y() - g.notch_y) < 0.5 * g.notch_width - 1e-9);
  }
}

TEST(LatticeInMesh, PlateWithHole) {
  const fs::path geo = scratch() / "hole.geo";
  write_file(geo,
             "SetFactory(\"OpenCASCADE\");\n"
             "Rectangle(1) = {0, -10, 0, 40, 20};\n"
             "Disk(2) = {20, 0, 0, 5};\n"
             "BooleanDifference{ Surface{1}; Delete; }{ Surface{2}; Delete; }\n"
             "Mesh.MeshSizeMax = 1.5;\n");
  const msh::TriMesh m = msh::load_mesh_file(geo.string());
  const msh::Lattice lat = msh::make_random_lattice_in_mesh(m, 1.0, 4);
  const msh::LatticeStats s = msh::lattice_stats(lat, 1.0);
  const double area = msh::mesh_stats(m).total_area;
  EXPECT_NEAR(s.total_area, area, 0.005 * area);  // chords of the circle
  EXPECT_NEAR(s.site_area_mean_interior, 1.0, 0.03);
  EXPECT_GT(s.coordination_mean_interior, 5.8);
  EXPECT_LT(s.coordination_mean_interior, 6.2);
  // Sites stay outside the polygonal hole of the mesh (chords of length <= 1.5: sagitta 0.06).
  int on_hole = 0;
  for (int i = 0; i < lat.num_sites(); ++i) {
    const double r = (lat.X.col(i).head<2>() - Eigen::Vector2d(20, 0)).norm();
    EXPECT_GT(r, 5.0 - 0.06);
    if (r < 5.1) {
      ++on_hole;
      EXPECT_EQ(lat.edge_flags[static_cast<std::size_t>(i)], msh::edge::OTHER);
    }
  }
  EXPECT_NEAR(on_hole, 2 * kPi * 5.0, 3.0);  // spacing ~ h along the hole
  for (const auto& [i, j] : lat.bonds) {
    const Eigen::Vector2d c = 0.5 * (lat.X.col(i) + lat.X.col(j)).head<2>();
    EXPECT_GT((c - Eigen::Vector2d(20, 0)).norm(), 4.9);  // no bond across the hole
  }
}
