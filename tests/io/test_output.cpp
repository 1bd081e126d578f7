// Tests of the run-output half of tearlab::io: VTK frames and .pvd series, CSV histories,
// run log, JSON summary and atomic file writes. Files are read back with VTK's own readers
// (vtkXMLUnstructuredGridReader, vtkXMLDataParser) and compared value by value.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "io/csv_writer.hpp"
#include "io/json_summary.hpp"
#include "io/run_log.hpp"
#include "io/vtk_writer.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace tearlab::io;

namespace {

/// A fresh, unique temporary directory per test, removed afterwards.
class OutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("tearlab_io_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// Names of all files (recursively) under `dir` that look like our atomic-write leftovers.
std::vector<std::string> temp_files_under(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  return out;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& p) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(p.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u) << p;
  vtkSmartPointer<vtkUnstructuredGrid> g = reader->GetOutput();
  return g;
}

/// A small triangular-lattice patch: 2 rows of 3 sites, spacing 1, and its 7 bonds.
void small_lattice(Eigen::Matrix3Xd& X, Eigen::Matrix2Xi& bonds) {
  X.resize(3, 6);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) X.col(3 * r + c) << c + 0.5 * r, r * std::sqrt(3.0) / 2, 0.0;
  X(2, 4) = 1e-3;  // a little out-of-plane displacement
  bonds.resize(2, 7);
  bonds << 0, 1, 3, 4, 0, 1, 1,  //
      1, 2, 4, 5, 3, 4, 3;
}

}  // namespace

// ------------------------------------------------------------------ VTK frames
TEST_F(OutputTest, LatticeFrameRoundTrip) {
  Eigen::Matrix3Xd X;
  Eigen::Matrix2Xi bonds;
  small_lattice(X, bonds);
  Frame f = points_and_lines(X, bonds);
  f.time = 0.125;
  Eigen::Matrix3Xd vel(3, 6);
  for (int i = 0; i < 6; ++i) vel.col(i) << 0.1 * i, -1.0 / 3.0 * i, 1e-300 * i;
  Eigen::VectorXd damage(6);
  damage << 0, 0.25, 0.5, 1.0 / 3.0, 0.75, 1;
  Eigen::VectorXd strain(7);
  for (int b = 0; b < 7; ++b) strain(b) = 1e-4 * (b - 3) + M_PI * 1e-7;
  f.add_point_vector("velocity", vel)
      .add_point_scalar("damage", damage)
      .add_point_int("fixed", {1, 0, 0, 1, 0, 0})
      .add_cell_scalar("bond_strain", strain)
      .add_cell_int("broken", {0, 0, 1, 0, 0, -1, 0})
      .add_string("units", "non-dimensional (h = 1, E = 1, rho = 1)");

  const fs::path p = dir_ / "lattice.vtu";
  write_vtu(p, f);

  // The file itself: appended raw binary, zlib, 64-bit headers.
  const std::string bytes = slurp(p);
  EXPECT_NE(bytes.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(bytes.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(bytes.find("format=\"appended\""), std::string::npos);
  EXPECT_NE(bytes.find("<AppendedData encoding=\"raw\">"), std::string::npos);

  auto g = read_vtu(p);
  ASSERT_EQ(g->GetNumberOfPoints(), 6);
  ASSERT_EQ(g->GetNumberOfCells(), 7);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(g->GetPoint(i)[k], X(k, i));
  vtkNew<vtkIdList> ids;
  for (int b = 0; b < 7; ++b) {
    EXPECT_EQ(g->GetCellType(b), VTK_LINE);
    g->GetCellPoints(b, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 2);
    EXPECT_EQ(ids->GetId(0), bonds(0, b));
    EXPECT_EQ(ids->GetId(1), bonds(1, b));
  }

  vtkPointData* pd = g->GetPointData();
  ASSERT_EQ(pd->GetNumberOfArrays(), 3);
  vtkDataArray* v = pd->GetArray("velocity");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->GetNumberOfComponents(), 3);
  EXPECT_EQ(v->GetDataType(), VTK_DOUBLE);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(v->GetComponent(i, k), vel(k, i));
  vtkDataArray* d = pd->GetArray("damage");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->GetNumberOfComponents(), 1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(d->GetComponent(i, 0), damage(i));
  vtkDataArray* fx = pd->GetArray("fixed");
  ASSERT_NE(fx, nullptr);
  EXPECT_EQ(fx->GetDataType(), VTK_INT);
  EXPECT_EQ(fx->GetComponent(0, 0), 1.0);
  EXPECT_EQ(fx->GetComponent(1, 0), 0.0);
  EXPECT_EQ(fx->GetComponent(3, 0), 1.0);

  vtkCellData* cd = g->GetCellData();
  ASSERT_EQ(cd->GetNumberOfArrays(), 2);
  vtkDataArray* s = cd->GetArray("bond_strain");
  ASSERT_NE(s, nullptr);
  for (int b = 0; b < 7; ++b) EXPECT_EQ(s->GetComponent(b, 0), strain(b));
  vtkDataArray* br = cd->GetArray("broken");
  ASSERT_NE(br, nullptr);
  EXPECT_EQ(br->GetDataType(), VTK_INT);
  EXPECT_EQ(br->GetComponent(2, 0), 1.0);
  EXPECT_EQ(br->GetComponent(5, 0), -1.0);

  vtkFieldData* fd = g->GetFieldData();
  auto* units = vtkStringArray::SafeDownCast(fd->GetAbstractArray("units"));
  ASSERT_NE(units, nullptr);
  EXPECT_EQ(units->GetValue(0), "non-dimensional (h = 1, E = 1, rho = 1)");
  vtkDataArray* tv = fd->GetArray("TimeValue");
  ASSERT_NE(tv, nullptr);
  EXPECT_EQ(tv->GetComponent(0, 0), 0.125);
  EXPECT_TRUE(temp_files_under(dir_).empty());
}

// A frame made on demand (points, line cells and fields from fill functions) is the same file as
// the frame stored in full, byte for byte, and reads back the same. Sizes span many 32 KiB
// compression blocks, not a multiple of the block or of the writer's fill range.
TEST_F(OutputTest, FrameMadeOnDemandEqualsTheStoredFrame) {
  const int n = 10007, m = 3 * n - 5;
  Eigen::Matrix3Xd X(3, n), V(3, n);
  for (int k = 0; k < n; ++k) {
    X.col(k) << std::sin(0.1 * k), k / 7.0, 1e-3 * std::cos(k);
    V.col(k) << 1.0 / (k + 1), -k * 1e-5, std::exp(-k * 1e-3);
  }
  Eigen::Matrix2Xi bonds(2, m);
  Eigen::VectorXd strain(m), damage(n);
  std::vector<int> broken(static_cast<std::size_t>(m)), fixed(static_cast<std::size_t>(n));
  for (int b = 0; b < m; ++b) {
    bonds(0, b) = b % n;
    bonds(1, b) = (b * 7 + 3) % n;
    strain(b) = 1e-4 * std::sin(b);
    broken[static_cast<std::size_t>(b)] = b % 11 == 0 ? 2 : 0;
  }
  for (int k = 0; k < n; ++k) {
    damage(k) = (k % 13) / 13.0;
    fixed[static_cast<std::size_t>(k)] = k % 97 == 0;
  }

  Frame stored = points_and_lines(X, bonds);
  stored.time = 2.5;
  stored.add_point_vector("velocity", V)
      .add_point_scalar("damage", damage)
      .add_point_int("fixed", fixed)
      .add_cell_scalar("bond_strain", strain)
      .add_cell_int("broken", broken)
      .add_string("units", "non-dimensional");

  // every fill is called for consecutive ranges, once each, in order
  std::vector<std::size_t> next(6, 0);
  bool in_order = true;
  auto track = [&](int which, std::size_t first, std::size_t count) {
    in_order = in_order && first == next[static_cast<std::size_t>(which)];
    next[static_cast<std::size_t>(which)] = first + count;
  };
  Frame lazy = lines_on_demand(
      static_cast<std::size_t>(n),
      [&](std::size_t first, std::size_t count, double* out) {
        track(0, first, count);
        std::copy_n(X.data() + 3 * first, 3 * count, out);
      },
      static_cast<std::size_t>(m),
      [&](std::size_t first, std::size_t count, std::int64_t* out) {
        track(1, first, count);
        for (std::size_t q = 0; q < count; ++q) {
          out[2 * q] = bonds(0, static_cast<Eigen::Index>(first + q));
          out[2 * q + 1] = bonds(1, static_cast<Eigen::Index>(first + q));
        }
      });
  lazy.time = 2.5;
  lazy.add_point_fill("velocity", 3,
                      [&](std::size_t first, std::size_t count, double* out) {
                        track(2, first, count);
                        std::copy_n(V.data() + 3 * first, 3 * count, out);
                      })
      .add_point_fill("damage", 1,
                      [&](std::size_t first, std::size_t count, double* out) {
                        std::copy_n(damage.data() + first, count, out);
                      })
      .add_point_fill(
          "fixed", 1,
          [&](std::size_t first, std::size_t count, double* out) {
            for (std::size_t q = 0; q < count; ++q) out[q] = fixed[first + q];
          },
          true)
      .add_cell_fill("bond_strain", 1,
                     [&](std::size_t first, std::size_t count, double* out) {
                       track(3, first, count);
                       std::copy_n(strain.data() + first, count, out);
                     })
      .add_cell_fill(
          "broken", 1,
          [&](std::size_t first, std::size_t count, double* out) {
            for (std::size_t q = 0; q < count; ++q) out[q] = broken[first + q];
          },
          true)
      .add_string("units", "non-dimensional");
  EXPECT_EQ(lazy.point_count(), static_cast<std::size_t>(n));
  EXPECT_EQ(lazy.cell_count(), static_cast<std::size_t>(m));

  write_vtu(dir_ / "stored.vtu", stored);
  write_vtu(dir_ / "lazy.vtu", lazy);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(next[0], static_cast<std::size_t>(n));
  EXPECT_EQ(next[1], static_cast<std::size_t>(m));
  EXPECT_EQ(next[2], static_cast<std::size_t>(n));
  EXPECT_EQ(next[3], static_cast<std::size_t>(m));
  const std::string a = slurp(dir_ / "stored.vtu"), b = slurp(dir_ / "lazy.vtu");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "the two files differ";

  auto g = read_vtu(dir_ / "lazy.vtu");
  ASSERT_EQ(g->GetNumberOfPoints(), n);
  ASSERT_EQ(g->GetNumberOfCells(), m);
  vtkNew<vtkIdList> ids;
  int bad = 0;
  for (int b2 = 0; b2 < m; ++b2) {
    g->GetCellPoints(b2, ids);
    bad += g->GetCellType(b2) != VTK_LINE || ids->GetNumberOfIds() != 2 || ids->GetId(0) != bonds(0, b2) ||
           ids->GetId(1) != bonds(1, b2);
  }
  EXPECT_EQ(bad, 0);
  for (int k = 0; k < n; k += 101)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(g->GetPoint(k)[c], X(c, k));
      EXPECT_EQ(g->GetPointData()->GetArray("velocity")->GetComponent(k, c), V(c, k));
    }
  vtkDataArray* s = g->GetCellData()->GetArray("bond_strain");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->GetComponent(m - 1, 0), strain(m - 1));
  vtkDataArray* br = g->GetCellData()->GetArray("broken");
  ASSERT_NE(br, nullptr);
  EXPECT_EQ(br->GetDataType(), VTK_INT);
  EXPECT_EQ(br->GetComponent(11 * 100, 0), 2.0);
}

// Bad values made on demand abort the write: one error naming the offender, and no file.
TEST_F(OutputTest, BadValuesMadeOnDemandLeaveNoFile) {
  auto pts = [](std::size_t, std::size_t count, double* out) { std::fill_n(out, 3 * count, 0.5); };
  auto ends = [](std::size_t first, std::size_t count, std::int64_t* out) {
    for (std::size_t q = 0; q < 2 * count; ++q) out[q] = static_cast<std::int64_t>((first + q) % 5000);
  };
  auto expect_refused = [&](const Frame& f, const std::string& needle) {
    const fs::path p = dir_ / "bad.vtu";
    try {
      write_vtu(p, f);
      ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(temp_files_under(dir_).empty());
  };
  // a line end outside the points, in the second fill range
  expect_refused(lines_on_demand(4999, pts, 6000, ends), "connectivity[");
  // a NaN coordinate
  expect_refused(lines_on_demand(
                     5000,
                     [](std::size_t first, std::size_t count, double* out) {
                       std::fill_n(out, 3 * count, 1.0);
                       if (first + count > 4321 && first <= 4321) out[3 * (4321 - first) + 1] = std::nan("");
                     },
                     10, ends),
                 "points");
  // a non-integer value of an integer field
  Frame f = lines_on_demand(5000, pts, 10, ends);
  f.add_cell_fill(
      "broken", 1, [](std::size_t, std::size_t count, double* out) { std::fill_n(out, count, 0.5); }, true);
  expect_refused(f, "broken");
  // stored values beside a fill function
  Field both;
  both.name = "both";
  both.values = {1.0};
  both.fill = [](std::size_t, std::size_t, double*) {};
  Frame g = lines_on_demand(1, pts, 0, ends);
  EXPECT_THROW(g.add_point_field(both), std::invalid_argument);
  EXPECT_THROW(g.add_cell(vtk_cell::line, {0, 0}), std::invalid_argument);
}

// A frame without points or cells is still a valid file.
TEST_F(OutputTest, EmptyFrameRoundTrip) {
  Frame f;
  f.time = 1;
  write_vtu(dir_ / "empty.vtu", f);
  auto g = read_vtu(dir_ / "empty.vtu");
  EXPECT_EQ(g->GetNumberOfPoints(), 0);
  EXPECT_EQ(g->GetNumberOfCells(), 0);
  EXPECT_EQ(g->GetFieldData()->GetArray("TimeValue")->GetComponent(0, 0), 1.0);
}

TEST_F(OutputTest, TriangleFrameRoundTrip) {
  // 3 x 3 vertex grid on [0,2] x [-1,1], 8 counter-clockwise triangles.
  Eigen::Matrix3Xd V(3, 9);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) V.col(3 * j + i) << i, j - 1.0, 0.0;
  Eigen::Matrix3Xi F(3, 8);
  int t = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i, b = a + 1, c = a + 4, d = a + 3;
      F.col(t++) << a, b, c;
      F.col(t++) << a, c, d;
    }
  Frame f = triangles(V, F);
  f.time = 2.5;
  Eigen::Matrix3Xd u = 0.01 * V;
  Eigen::MatrixXd stress(6, 8);  // Voigt xx, yy, zz, yz, xz, xy
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 6; ++k) stress(k, c) = 0.1 * k + c + 1.0 / 7.0;
  f.add_point_vector("displacement", u).add_cell_vector("stress", stress);
  const fs::path p = dir_ / "shell.vtu";
  write_vtu(p, f);

  auto g = read_vtu(p);
  ASSERT_EQ(g->GetNumberOfPoints(), 9);
  ASSERT_EQ(g->GetNumberOfCells(), 8);
  vtkNew<vtkIdList> ids;
  for (int c = 0; c < 8; ++c) {
    EXPECT_EQ(g->GetCellType(c), VTK_TRIANGLE);
    g->GetCellPoints(c, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ids->GetId(k), F(k, c));
  }
  vtkDataArray* du = g->GetPointData()->GetArray("displacement");
  ASSERT_NE(du, nullptr);
  EXPECT_EQ(du->GetNumberOfComponents(), 3);
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(du->GetComponent(i, k), u(k, i));
  vtkDataArray* ds = g->GetCellData()->GetArray("stress");
  ASSERT_NE(ds, nullptr);
  EXPECT_EQ(ds->GetNumberOfComponents(), 6);
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 6; ++k) EXPECT_EQ(ds->GetComponent(c, k), stress(k, c));
}

TEST_F(OutputTest, MixedCellsThroughGeneralCsr) {
  Eigen::Matrix3Xd X(3, 4);
  X << 0, 1, 0, 5,  //
      0, 0, 1, 5,   //
      0, 0, 0, 1;
  Frame f;
  f.points = X;
  f.add_cell(vtk_cell::triangle, {0, 1, 2}).add_cell(vtk_cell::line, {1, 2}).add_cell(vtk_cell::vertex, {3});
  f.add_cell_int("kind", {5, 3, 1});
  write_vtu(dir_ / "mixed.vtu", f);
  auto g = read_vtu(dir_ / "mixed.vtu");
  ASSERT_EQ(g->GetNumberOfCells(), 3);
  EXPECT_EQ(g->GetCellType(0), VTK_TRIANGLE);
  EXPECT_EQ(g->GetCellType(1), VTK_LINE);
  EXPECT_EQ(g->GetCellType(2), VTK_VERTEX);
  vtkNew<vtkIdList> ids;
  g->GetCellPoints(2, ids);
  ASSERT_EQ(ids->GetNumberOfIds(), 1);
  EXPECT_EQ(ids->GetId(0), 3);

  // points_as_vertices: one vertex cell per point.
  Frame pv = points_as_vertices(X);
  write_vtu(dir_ / "points.vtu", pv);
  auto gp = read_vtu(dir_ / "points.vtu");
  EXPECT_EQ(gp->GetNumberOfPoints(), 4);
  EXPECT_EQ(gp->GetNumberOfCells(), 4);
  EXPECT_EQ(gp->GetCellType(3), VTK_VERTEX);
}

TEST_F(OutputTest, FrameValidationNamesTheOffender) {
  Eigen::Matrix3Xd X;
  Eigen::Matrix2Xi bonds;
  small_lattice(X, bonds);
  Frame f = points_and_lines(X, bonds);
  auto expect_throw_mentioning = [](auto&& fn, const std::string& needle) {
    try {
      fn();
      ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_throw_mentioning([&] { f.add_point_scalar("wrong_size_field", Eigen::VectorXd::Zero(5)); }, "wrong_size_field");
  expect_throw_mentioning([&] { f.add_cell_vector("cell_vec", Eigen::MatrixXd::Zero(3, 6)); }, "cell_vec");
  expect_throw_mentioning([&] { f.add_point_field(Field{"raw", 2, std::vector<double>(11), false, {}}); }, "raw");
  f.add_point_scalar("dup", Eigen::VectorXd::Zero(6));
  expect_throw_mentioning([&] { f.add_point_scalar("dup", Eigen::VectorXd::Zero(6)); }, "dup");
  expect_throw_mentioning([&] { f.add_point_field(Field{"half", 1, std::vector<double>(6, 0.5), true, {}}); }, "half");
  expect_throw_mentioning([&] { f.add_string("TimeValue", "x"); }, "TimeValue");

  Frame bad = f;
  bad.connectivity[3] = 6;  // point index out of range
  expect_throw_mentioning([&] { write_vtu(dir_ / "bad.vtu", bad); }, "connectivity[3]");
  Frame bad2 = f;
  bad2.cell_offsets.pop_back();
  expect_throw_mentioning([&] { write_vtu(dir_ / "bad.vtu", bad2); }, "cell_offsets");
  Frame bad3 = f;
  bad3.point_fields[0].values.pop_back();  // tampered after adding
  expect_throw_mentioning([&] { write_vtu(dir_ / "bad.vtu", bad3); }, "dup");
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtu"));
}

// ------------------------------------------------------------------ .pvd series
namespace {

/// Independent .pvd parse with vtkXMLDataParser: (timestep, file) per DataSet.
std::vector<std::pair<double, std::string>> parse_pvd(const fs::path& p) {
  std::vector<std::pair<double, std::string>> out;
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(p.c_str());
  EXPECT_EQ(parser->Parse(), 1) << p;
  vtkXMLDataElement* root = parser->GetRootElement();
  if (root == nullptr) return out;
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (coll == nullptr) coll = root->GetNestedElement(0);
  EXPECT_NE(coll, nullptr);
  if (coll == nullptr) return out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    EXPECT_STREQ(ds->GetName(), "DataSet");
    double t = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(ds->GetScalarAttribute("timestep", t), 1);
    out.emplace_back(t, ds->GetAttribute("file"));
  }
  return out;
}

Frame numbered_frame(int n_points, double time) {
  Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Zero(3, n_points);
  for (int i = 0; i < n_points; ++i) X(0, i) = i;
  Frame f = points_as_vertices(X);
  f.time = time;
  return f;
}

}  // namespace

TEST_F(OutputTest, PvdSeriesThreeFrames) {
  PvdSeries series(dir_);
  EXPECT_TRUE(fs::exists(dir_ / "series.pvd"));  // valid empty index from the start
  EXPECT_TRUE(parse_pvd(dir_ / "series.pvd").empty());
  const double times[3] = {0.0, 0.5, 1.0 / 3.0 + 1.0};
  for (int k = 0; k < 3; ++k) series.add(numbered_frame(k + 2, times[k]));
  EXPECT_EQ(series.size(), 3u);

  const auto ds = parse_pvd(dir_ / "series.pvd");
  ASSERT_EQ(ds.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(ds[k].first, times[k]);  // 17 significant digits: exact
    EXPECT_EQ(ds[k].second, "frames/series_00000" + std::to_string(k) + ".vtu");
    ASSERT_TRUE(fs::exists(dir_ / ds[k].second));
    auto g = read_vtu(dir_ / ds[k].second);
    EXPECT_EQ(g->GetNumberOfPoints(), k + 2);
  }
  // The library's own reader agrees.
  const auto entries = read_pvd(dir_ / "series.pvd");
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[2].time, times[2]);
  EXPECT_EQ(entries[2].file, "frames/series_000002.vtu");
  EXPECT_TRUE(temp_files_under(dir_).empty());

  // Time may not go backwards.
  EXPECT_THROW(series.add(numbered_frame(2, 0.25)), std::invalid_argument);
  EXPECT_EQ(parse_pvd(dir_ / "series.pvd").size(), 3u);
}

TEST_F(OutputTest, PvdSeriesReopenAfterCrash) {
  {
    PvdSeries series(dir_);
    for (int k = 0; k < 3; ++k) series.add(numbered_frame(2, 0.1 * k));
  }
  // Simulate a kill: a frame written but not yet listed, and a torn temporary file.
  fs::copy_file(dir_ / "frames/series_000002.vtu", dir_ / "frames/series_000003.vtu");
  { std::ofstream(dir_ / "frames/.series_000004.vtu.tmp.123.0") << "partial"; }
  { std::ofstream(dir_ / ".series.pvd.tmp.123.1") << "partial"; }

  PvdSeries re = PvdSeries::reopen(dir_);
  EXPECT_EQ(re.size(), 3u);
  EXPECT_FALSE(fs::exists(dir_ / "frames/series_000003.vtu"));
  EXPECT_TRUE(temp_files_under(dir_).empty());
  const fs::path added = re.add(numbered_frame(7, 0.3));
  EXPECT_EQ(added, dir_ / "frames/series_000003.vtu");
  auto ds = parse_pvd(dir_ / "series.pvd");
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds[3].first, 0.3);
  EXPECT_EQ(ds[3].second, "frames/series_000003.vtu");
  EXPECT_EQ(read_vtu(dir_ / ds[3].second)->GetNumberOfPoints(), 7);
  EXPECT_EQ(read_vtu(dir_ / ds[0].second)->GetNumberOfPoints(), 2);

  // Restart from t = 0.1: frames after it are dropped from the index and the disk.
  PvdSeries re2 = PvdSeries::reopen(dir_, "series", 0.1);
  EXPECT_EQ(re2.size(), 2u);
  ds = parse_pvd(dir_ / "series.pvd");
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_FALSE(fs::exists(dir_ / "frames/series_000002.vtu"));
  EXPECT_FALSE(fs::exists(dir_ / "frames/series_000003.vtu"));
  EXPECT_EQ(re2.add(numbered_frame(3, 0.2)), dir_ / "frames/series_000002.vtu");

  // A fresh series in the same directory discards the old frames.
  PvdSeries fresh(dir_);
  EXPECT_TRUE(parse_pvd(dir_ / "series.pvd").empty());
  EXPECT_FALSE(fs::exists(dir_ / "frames/series_000000.vtu"));

  // Reopen without any .pvd starts empty.
  PvdSeries other = PvdSeries::reopen(dir_ / "elsewhere", "crack");
  EXPECT_EQ(other.size(), 0u);
  EXPECT_TRUE(fs::exists(dir_ / "elsewhere/crack.pvd"));
}

// ------------------------------------------------------------------ CSV
TEST_F(OutputTest, CsvRoundTripExact) {
  const fs::path p = dir_ / "history.csv";
  const std::vector<CsvColumn> cols = {{"time", "t0"}, {"tool_x", "h"}, {"force", "E h^2"}, {"broken", ""}};
  const std::vector<std::vector<double>> rows = {
      {0.0, 0.1, 1.0 / 3.0, 0},
      {1e-300, -2.5e17, M_PI, 12},
      {5e-324, std::numeric_limits<double>::max(), -0.0, 1.0 + 1e-15},
      {2.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(), 3}};
  {
    CsvWriter w(p, cols, {"scenario: unit-test"});
    for (const auto& r : rows) w.write_row(r);
    EXPECT_EQ(w.rows(), 4u);
  }
  const auto text = lines_of(p);
  ASSERT_GE(text.size(), 3u);
  EXPECT_EQ(text[0], "# units: non-dimensional (h = 1, E = 1, rho = 1)");
  EXPECT_EQ(text[1], "# scenario: unit-test");
  EXPECT_EQ(text[2], "time [t0],tool_x [h],force [E h^2],broken [-]");
  EXPECT_EQ(text.size(), 7u);
  EXPECT_EQ(slurp(p).back(), '\n');

  const CsvTable t = read_csv(p);
  ASSERT_EQ(t.names, (std::vector<std::string>{"time", "tool_x", "force", "broken"}));
  EXPECT_EQ(t.units, (std::vector<std::string>{"t0", "h", "E h^2", "-"}));
  ASSERT_EQ(t.comments.size(), 2u);
  EXPECT_EQ(t.comments[0], kNonDimensionalUnits);
  ASSERT_EQ(t.data.rows(), 4);
  ASSERT_EQ(t.data.cols(), 4);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      if (std::isnan(rows[r][c]))
        EXPECT_TRUE(std::isnan(t.data(r, c)));
      else
        EXPECT_EQ(t.data(r, c), rows[r][c]) << "row " << r << " col " << c;
    }
  EXPECT_TRUE(std::signbit(t.data(2, 2)));  // -0.0 survives
  EXPECT_EQ(t.column("tool_x")(1), -2.5e17);
  EXPECT_THROW(t.index_of("nope"), std::out_of_range);

  // A caller-given units line replaces the default one.
  CsvWriter w2(dir_ / "si.csv", {{"time", "s"}}, {"units: SI"});
  w2.write_row({1.5});
  EXPECT_EQ(lines_of(dir_ / "si.csv")[0], "# units: SI");
  EXPECT_EQ(read_csv(dir_ / "si.csv").data(0, 0), 1.5);

  // Bad rows and bad headers.
  EXPECT_THROW(w2.write_row({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(dir_ / "x.csv", {{"bad name", "h"}}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(dir_ / "x.csv", {{"a", "h"}, {"a", "h"}}), std::invalid_argument);
}

TEST_F(OutputTest, CsvAppendForRestart) {
  const fs::path p = dir_ / "crack_path.csv";
  const std::vector<CsvColumn> cols = {{"time", "t0"}, {"tip_x", "h"}, {"tip_y", "h"}};
  {
    CsvWriter w(p, cols, {});
    for (int i = 0; i < 5; ++i) w.write_row({0.5 * i, 1.0 * i, -0.1 * i});
  }
  // A kill while the OS was writing could at worst leave a torn line (simulated by hand).
  { std::ofstream(p, std::ios::app) << "2.5,2.4"; }
  EXPECT_EQ(read_csv(p).data.rows(), 5);  // the torn line is ignored

  {
    CsvWriter w(p, cols, {}, /*append=*/true);
    EXPECT_EQ(w.rows(), 5u);
    w.write_row({2.5, 5.0, -0.5});
  }
  CsvTable t = read_csv(p);
  ASSERT_EQ(t.data.rows(), 6);
  EXPECT_EQ(t.data(5, 1), 5.0);
  EXPECT_EQ(t.data(4, 0), 2.0);
  EXPECT_EQ(lines_of(p)[0], "# units: non-dimensional (h = 1, E = 1, rho = 1)");

  // Restart from t = 1.0: later rows go, new ones follow.
  {
    CsvWriter w(p, cols, {}, true, 1.0);
    EXPECT_EQ(w.rows(), 3u);
    w.write_row({1.5, 7.0, 0.0});
  }
  t = read_csv(p);
  ASSERT_EQ(t.data.rows(), 4);
  EXPECT_EQ(t.data(2, 0), 1.0);
  EXPECT_EQ(t.data(3, 1), 7.0);
  EXPECT_TRUE(temp_files_under(dir_).empty());

  // Appending with other columns is refused, naming the file.
  try {
    CsvWriter w(p, {{"time", "t0"}, {"tip_x", "h"}}, {}, true);
    ADD_FAILURE() << "header mismatch not detected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
  // Append to a missing file creates it.
  {
    CsvWriter w(dir_ / "new.csv", cols, {}, true);
    w.write_row({0, 0, 0});
  }
  EXPECT_EQ(read_csv(dir_ / "new.csv").data.rows(), 1);
}

TEST_F(OutputTest, ReadCsvRejectsMalformedRows) {
  { std::ofstream(dir_ / "bad.csv") << "# c\na [x],b [y]\n1,2\n3,oops\n"; }
  try {
    read_csv(dir_ / "bad.csv");
    ADD_FAILURE() << "malformed row accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
  }
  { std::ofstream(dir_ / "short.csv") << "a [x],b [y]\n1,2\n3\n"; }
  EXPECT_THROW(read_csv(dir_ / "short.csv"), std::runtime_error);
  EXPECT_THROW(read_csv(dir_ / "missing.csv"), std::runtime_error);
}

// ------------------------------------------------------------------ atomic writes and JSON
TEST_F(OutputTest, AtomicWriteLeavesNoTempFiles) {
  const fs::path p = dir_ / "scenario.resolved.toml";
  atomic_write_file(p, "a = 1\n");
  atomic_write_file(p, "a = 2\n", /*sync=*/true);
  EXPECT_EQ(slurp(p), "a = 2\n");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"scenario.resolved.toml"});

  { std::ofstream(dir_ / ".scenario.resolved.toml.tmp.99.7") << "x"; }
  { std::ofstream(dir_ / "keep.tmp.txt") << "x"; }
  EXPECT_EQ(remove_atomic_temp_files(dir_), 1u);
  EXPECT_TRUE(fs::exists(dir_ / "keep.tmp.txt"));
}

// The writer that makes the file itself (used by write_vtu with VTK's file writer): the file appears
// whole under its name; a writer that fails leaves the old file as it was and no temporary behind.
TEST_F(OutputTest, AtomicWriteWithAWriterOfItsOwnReplacesWholeOrNotAtAll) {
  const fs::path p = dir_ / "frame.vtu";
  atomic_write_file(p, "old\n");
  atomic_write_file_with(p, [](const fs::path& tmp) { std::ofstream(tmp) << "new\n"; }, /*sync=*/true);
  EXPECT_EQ(slurp(p), "new\n");
  EXPECT_THROW(atomic_write_file_with(p,
                                      [](const fs::path& tmp) {
                                        std::ofstream(tmp) << "half";
                                        throw std::runtime_error("writer failed");
                                      }),
               std::runtime_error);
  EXPECT_EQ(slurp(p), "new\n");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"frame.vtu"});
}

TEST_F(OutputTest, UnwritablePathThrowsNamingThePath) {
  // A regular file used as a directory fails even for root (ENOTDIR), unlike permission bits.
  const fs::path blocker = dir_ / "not_a_dir";
  { std::ofstream(blocker) << "x"; }
  const fs::path target = blocker / "summary.json";
  auto expect_path_in_message = [&](auto&& fn, const fs::path& path) {
    try {
      fn();
      ADD_FAILURE() << "no exception for " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  };
  expect_path_in_message([&] { atomic_write_file(target, "{}"); }, target);
  expect_path_in_message([&] { write_json_summary(target, nlohmann::json{{"a", 1}}); }, target);
  expect_path_in_message([&] { write_vtu(blocker / "f.vtu", numbered_frame(2, 0)); }, blocker / "f.vtu");
  expect_path_in_message([&] { CsvWriter(blocker / "h.csv", {{"time", "t0"}}); }, blocker / "h.csv");
  expect_path_in_message([&] { RunLog(blocker / "log.txt", true); }, blocker / "log.txt");
  expect_path_in_message([&] { PvdSeries(blocker / "out"); }, blocker / "out");
  EXPECT_TRUE(temp_files_under(dir_).empty());
}

TEST_F(OutputTest, JsonSummaryRoundTrip) {
  nlohmann::json j;
  j["solver"] = "lattice";
  j["crack_length"] = 12.75;
  j["forces"] = {0.1, 1.0 / 3.0};
  j["nested"]["steps"] = 1000;
  const fs::path p = dir_ / "summary.json";
  write_json_summary(p, j);
  const std::string text = slurp(p);
  EXPECT_NE(text.find("\n  \"crack_length\": 12.75"), std::string::npos) << text;  // pretty, indent 2
  EXPECT_EQ(text.back(), '\n');
  const nlohmann::json back = read_json_file(p);
  EXPECT_EQ(back, j);
  EXPECT_EQ(back["forces"][1].get<double>(), 1.0 / 3.0);
  { std::ofstream(dir_ / "broken.json") << "{\"a\": "; }
  EXPECT_THROW(read_json_file(dir_ / "broken.json"), std::runtime_error);
}

// ------------------------------------------------------------------ run log
TEST_F(OutputTest, RunLogLevelsAndPeriodicProgress) {
  std::FILE* console = std::tmpfile();
  ASSERT_NE(console, nullptr);
  std::FILE* errors = std::tmpfile();
  ASSERT_NE(errors, nullptr);
  const fs::path p = dir_ / "log.txt";
  {
    RunLogOptions o;
    o.console = console;
    o.error_console = errors;
    o.tty = 0;
    o.console_interval_s = 0;     // every progress call prints on the (non-TTY) console
    o.file_interval_s = 3600;     // but the file only gets the first and the last
    RunLog log(p, o);
    log.info("starting run\nsecond line");
    log.warn("dt close to the stability limit");
    log.error("contact penetration 0.3 h");
    for (int i = 0; i <= 10; ++i) log.progress(i, 10, "t=" + std::to_string(i));
  }
  const auto file = lines_of(p);
  ASSERT_EQ(file.size(), 6u);
  EXPECT_NE(file[0].find(" INFO  starting run"), std::string::npos) << file[0];
  EXPECT_NE(file[1].find(" INFO  second line"), std::string::npos) << file[1];
  EXPECT_NE(file[2].find(" WARN  dt close"), std::string::npos);
  EXPECT_NE(file[3].find(" ERROR contact"), std::string::npos);
  EXPECT_NE(file[4].find(" PROG    0.0% 0/10"), std::string::npos) << file[4];
  EXPECT_NE(file[5].find(" PROG  100.0% 10/10"), std::string::npos) << file[5];
  EXPECT_NE(file[5].find("ETA 0:00:00 | t=10"), std::string::npos) << file[5];
  EXPECT_EQ(file[0].size() > 23 ? file[0][4] : ' ', '-');  // "YYYY-MM-DD ..."

  std::rewind(console);
  std::string out;
  for (int c; (c = std::fgetc(console)) != EOF;) out.push_back(static_cast<char>(c));
  std::rewind(errors);
  std::string err;
  for (int c; (c = std::fgetc(errors)) != EOF;) err.push_back(static_cast<char>(c));
  std::fclose(console);
  std::fclose(errors);
  EXPECT_NE(out.find("starting run"), std::string::npos);
  EXPECT_EQ(out.find("dt close"), std::string::npos);  // warnings go to the error console
  EXPECT_NE(err.find("dt close"), std::string::npos);
  EXPECT_NE(err.find("contact penetration"), std::string::npos);
  int progress_lines = 0;
  for (std::size_t pos = 0; (pos = out.find(" PROG ", pos)) != std::string::npos; ++pos) ++progress_lines;
  EXPECT_EQ(progress_lines, 11);
  EXPECT_EQ(out.find('\r'), std::string::npos);  // no carriage returns off a TTY
}

TEST_F(OutputTest, RunLogTtyProgressRedrawsOneLine) {
  std::FILE* console = std::tmpfile();
  ASSERT_NE(console, nullptr);
  {
    RunLogOptions o;
    o.console = console;
    o.error_console = nullptr;
    o.tty = 1;
    o.tty_interval_s = 0;
    RunLog log(dir_ / "log.txt", o);
    log.progress(0, 4);
    log.progress(1, 4, "F=0.5");
    log.info("frame 1 written");
    log.progress(4, 4);
  }
  std::rewind(console);
  std::string out;
  for (int c; (c = std::fgetc(console)) != EOF;) out.push_back(static_cast<char>(c));
  std::fclose(console);
  EXPECT_NE(out.find("\r\033[K 25.0% 1/4"), std::string::npos);
  EXPECT_NE(out.find("F=0.5"), std::string::npos);
  EXPECT_NE(out.find("\r\033[K100.0% 4/4"), std::string::npos);
  // The info message cleared the progress line, and the line was redrawn after it.
  const auto msg = out.find("frame 1 written\n");
  ASSERT_NE(msg, std::string::npos);
  EXPECT_NE(out.find("F=0.5", msg), std::string::npos);
  EXPECT_EQ(out.back(), '\n');
  // Quiet mode: nothing on the console, everything in the file.
  std::FILE* quiet_console = std::tmpfile();
  {
    RunLogOptions o;
    o.quiet = true;
    o.console = quiet_console;
    o.append = true;
    RunLog log(dir_ / "log.txt", o);
    log.info("quiet line");
    log.progress(1, 2);
  }
  EXPECT_EQ(std::ftell(quiet_console), 0);
  std::fclose(quiet_console);
  const auto file = lines_of(dir_ / "log.txt");
  ASSERT_FALSE(file.empty());
  EXPECT_NE(file.front().find("PROG "), std::string::npos);  // appended, not truncated
  bool found = false;
  for (const auto& l : file) found |= l.find("INFO  quiet line") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(OutputFormat, DurationAndRate) {
  EXPECT_EQ(format_duration(0), "0:00:00");
  EXPECT_EQ(format_duration(3725.9), "1:02:05");
  EXPECT_EQ(format_duration(27 * 3600 + 185), "27:03:05");
  EXPECT_EQ(format_duration(-1), "--:--:--");
  EXPECT_EQ(format_rate(0.5), "0.500/s");
  EXPECT_EQ(format_rate(35.24), "35.2/s");
  EXPECT_EQ(format_rate(12345), "12.3k/s");
  EXPECT_EQ(format_rate(4.5e6), "4.50M/s");
}

// ------------------------------------------------------------------ real kill -9
// The parent test re-runs this binary as a child that writes a run directory in a loop (the
// DISABLED_ test below, selected explicitly), kills it with SIGKILL at a random moment while it
// writes, and checks that the directory is usable; then it restarts the child on the same
// directory (reopen + append), three rounds in all.
namespace {
constexpr const char* kCrashEnv = "TEARLAB_IO_CRASH_DIR";
constexpr int kCrashPoints = 4000;

std::vector<CsvColumn> crash_columns() { return {{"time", "t0"}, {"value", "E"}}; }

bool file_ends_with_newline(const fs::path& p) {
  const std::string s = slurp(p);
  return !s.empty() && s.back() == '\n';
}
}  // namespace

TEST(CrashChild, DISABLED_WritesUntilKilled) {
  const char* d = std::getenv(kCrashEnv);
  if (d == nullptr) GTEST_SKIP() << "only run as the child of OutputTest.SurvivesKillMinus9";
  const fs::path out = d;
  RunLogOptions o;
  o.console = nullptr;
  o.append = true;
  o.file_interval_s = 0;
  RunLog log(out / "log.txt", o);
  PvdSeries series = PvdSeries::reopen(out);
  CsvWriter csv(out / "history.csv", crash_columns(), {}, /*append=*/true);
  Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Random(3, kCrashPoints);
  Eigen::Matrix2Xi bonds(2, kCrashPoints - 1);
  for (int i = 0; i + 1 < kCrashPoints; ++i) bonds.col(i) << i, i + 1;
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (std::size_t step = csv.rows(); std::chrono::steady_clock::now() < t_end; ++step) {
    const double t = static_cast<double>(step);
    csv.write_row({t, std::sin(t)});
    log.progress(step, 1000000, "t=" + std::to_string(t));
    Frame f = points_and_lines(X, bonds);
    f.time = t;
    f.add_point_scalar("phase", Eigen::VectorXd::Constant(kCrashPoints, t));
    series.add(f);
    write_json_summary(out / "summary.json", {{"step", step}, {"time", t}});
  }
}

TEST_F(OutputTest, SurvivesKillMinus9) {
  ASSERT_EQ(::setenv(kCrashEnv, dir_.c_str(), 1), 0);
  std::srand(static_cast<unsigned>(::getpid()));
  std::size_t frames_before = 0;
  for (int round = 0; round < 3; ++round) {
    char arg0[] = "/proc/self/exe";
    char arg1[] = "--gtest_also_run_disabled_tests";
    char arg2[] = "--gtest_filter=CrashChild.DISABLED_WritesUntilKilled";
    char* argv[] = {arg0, arg1, arg2, nullptr};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    ASSERT_EQ(posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv, environ), 0);
    posix_spawn_file_actions_destroy(&fa);

    // Wait until the child has added at least 3 frames in this round. Polling read_pvd while
    // the child rewrites the index also checks that a reader never sees a partial .pvd.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    std::size_t seen = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (fs::exists(dir_ / "series.pvd")) seen = read_pvd(dir_ / "series.pvd").size();
      if (seen >= frames_before + 3) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::rand() % 20000));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child ended by itself (status " << status << ")";
    ASSERT_GE(seen, frames_before + 3) << "child too slow";

    // The .pvd lists only complete, readable frames with increasing times.
    const auto entries = read_pvd(dir_ / "series.pvd");
    ASSERT_GE(entries.size(), frames_before + 3);
    for (std::size_t k = 0; k < entries.size(); ++k) {
      if (k) {
        EXPECT_GT(entries[k].time, entries[k - 1].time);
      }
      if (k + 2 < entries.size()) continue;  // reading the last two frames is enough
      auto g = read_vtu(dir_ / entries[k].file);
      ASSERT_EQ(g->GetNumberOfPoints(), kCrashPoints) << entries[k].file;
      EXPECT_EQ(g->GetNumberOfCells(), kCrashPoints - 1);
      EXPECT_EQ(g->GetPointData()->GetArray("phase")->GetComponent(7, 0), entries[k].time);
    }
    // CSV and log end on complete lines; the CSV is fully readable; the summary parses.
    EXPECT_TRUE(file_ends_with_newline(dir_ / "history.csv"));
    EXPECT_TRUE(file_ends_with_newline(dir_ / "log.txt"));
    const CsvTable t = read_csv(dir_ / "history.csv");
    ASSERT_GE(t.data.rows(), static_cast<Eigen::Index>(entries.size()));
    for (Eigen::Index r = 0; r < t.data.rows(); ++r) EXPECT_EQ(t.data(r, 0), static_cast<double>(r));
    // The summary is rewritten after each frame: it is complete and at most one step behind.
    EXPECT_GE(read_json_file(dir_ / "summary.json")["time"].get<double>(), entries.back().time - 1);
    frames_before = entries.size();
  }
  // A final restart cleans up whatever the last kill left behind.
  PvdSeries series = PvdSeries::reopen(dir_);
  EXPECT_EQ(series.size(), frames_before);
  for (const auto& e : fs::directory_iterator(dir_ / "frames"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  std::size_t vtu_files = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "frames")) vtu_files += e.path().extension() == ".vtu";
  EXPECT_EQ(vtu_files, frames_before);
  ::unsetenv(kCrashEnv);
}
