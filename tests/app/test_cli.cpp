// tearlab as a user runs it: every bad scenario gives one clear line on stderr, exit code 2 and
// no output directory; `mesh` and `spec` write what they promise.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/csv_writer.hpp"
#include "tests/app/cli_harness.hpp"
#include "io/json_summary.hpp"
#include "io/vtk_writer.hpp"

#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace fs = std::filesystem;

namespace {

using tearlab::test::run_cli;
using Result = tearlab::test::CliResult;

fs::path scratch_dir(const std::string& name) { return tearlab::test::scratch_dir("app", name); }

}  // namespace

TEST(Cli, EveryBadScenarioGivesOneLineAndExitCode2) {
  const fs::path scratch = scratch_dir("bad");
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(TEARLAB_TEST_DATA) / "bad")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    SCOPED_TRACE(e.path().filename().string());
    const fs::path out = scratch / ("out_" + e.path().stem().string());
    for (const char* cmd : {"run", "mesh"}) {
      const Result r = run_cli(std::string(cmd) + " " + e.path().string() + " --out " + out.string(), scratch);
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(r.err.rfind("tearlab: error: ", 0), 0u) << r.err;
      EXPECT_NE(r.err.find(e.path().filename().string()), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out)) << "a half-made output directory was left behind";
    }
  }
  EXPECT_GE(n, 50);
}

TEST(Cli, MissingFileUnknownOptionAndUnwritableOutput) {
  const fs::path scratch = scratch_dir("misc");
  Result r = run_cli("run /no/such/file.toml", scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  r = run_cli("run --frobnicate x", scratch);
  EXPECT_EQ(r.code, 2);
  // the output directory's parent is a regular file: cannot be created, even as root
  const fs::path blocker = scratch / "file";
  std::ofstream(blocker) << "x";
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";
  r = run_cli("mesh " + sc + " --out " + (blocker / "out").string(), scratch);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("output.directory"), std::string::npos) << r.err;
  // --set errors name the key
  r = run_cli("mesh " + sc + " --set sheet.thickness=-1 --out " + (scratch / "o2").string(), scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("sheet.thickness"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch / "o2"));
}

TEST(Cli, SpecPrintsEveryKeyAndAValidTemplate) {
  const fs::path scratch = scratch_dir("spec");
  Result r = run_cli("spec --markdown", scratch);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("| `thickness` |"), std::string::npos);
  r = run_cli("spec", scratch);
  ASSERT_EQ(r.code, 0);
  std::ofstream(scratch / "template.toml") << r.out;
  r = run_cli("check " + (scratch / "template.toml").string(), scratch);
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(Cli, MeshWritesTheLayoutAndParaViewFiles) {
  const fs::path scratch = scratch_dir("mesh");
  const fs::path out = scratch / "out";
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";
  Result r = run_cli("mesh " + sc + " --quiet --out " + out.string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"scenario.resolved.toml", "log.txt", "series.pvd", "lattice.vtu", "fem_mesh.vtu", "summary.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto j = tearlab::io::read_json_file(out / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  const double coord = j["lattice"]["coordination_mean_interior"];
  EXPECT_GT(coord, 5.8);
  EXPECT_LT(coord, 6.2);
  const auto pvd = tearlab::io::read_pvd(out / "series.pvd");
  ASSERT_EQ(pvd.size(), 1u);
  vtkNew<vtkXMLUnstructuredGridReader> rd;
  rd->SetFileName((out / pvd[0].file).c_str());
  rd->Update();
  EXPECT_EQ(rd->GetOutput()->GetNumberOfPoints(), static_cast<vtkIdType>(j["lattice"]["sites"]));
  EXPECT_EQ(rd->GetOutput()->GetNumberOfCells(), static_cast<vtkIdType>(j["lattice"]["bonds"]));
  EXPECT_NE(rd->GetOutput()->GetPointData()->GetArray("clamped"), nullptr);
  // a second call into the same directory needs --overwrite
  r = run_cli("mesh " + sc + " --quiet --out " + out.string(), scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  r = run_cli("mesh " + sc + " --quiet --overwrite --out " + out.string(), scratch);
  EXPECT_EQ(r.code, 0) << r.err;
  // the resolved scenario reproduces the run
  r = run_cli("check " + (out / "scenario.resolved.toml").string(), scratch);
  EXPECT_EQ(r.code, 0) << r.err;
}

// solver.fem.mesh_jitter reaches the FEM mesh that `mesh` writes: the same nodes, most of them
// moved in the plane, none by more than 0.2 of the largest element size (the rule itself:
// tests/meshing/test_mesh_jitter.cpp).
TEST(Cli, MeshJitterMovesTheInteriorNodesOfTheFemMesh) {
  const fs::path scratch = scratch_dir("mesh_jitter");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";
  Result r = run_cli("mesh " + sc + " --quiet --out " + (scratch / "plain").string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("mesh " + sc + " --quiet --set solver.fem.mesh_jitter=0.2 --out " + (scratch / "jit").string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  auto points = [](const fs::path& f) {
    vtkNew<vtkXMLUnstructuredGridReader> rd;
    rd->SetFileName(f.c_str());
    rd->Update();
    std::vector<std::array<double, 3>> p(static_cast<std::size_t>(rd->GetOutput()->GetNumberOfPoints()));
    for (std::size_t k = 0; k < p.size(); ++k) rd->GetOutput()->GetPoint(static_cast<vtkIdType>(k), p[k].data());
    return p;
  };
  const auto a = points(scratch / "plain" / "fem_mesh.vtu"), b = points(scratch / "jit" / "fem_mesh.vtu");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  std::size_t moved = 0;
  double largest = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = std::hypot(b[k][0] - a[k][0], b[k][1] - a[k][1]);
    EXPECT_EQ(a[k][2], b[k][2]) << k;
    moved += d > 0;
    largest = std::max(largest, d);
  }
  EXPECT_GT(moved, a.size() / 2);
  EXPECT_GT(largest, 0.0);
  EXPECT_LT(largest, 0.2 * 4.0);  // solver.fem.mesh_size = 4 h away from the band
  std::ifstream log(scratch / "jit" / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("FEM mesh jitter 0.2"), std::string::npos);
}

// solver.fem.band_mesh = random: the sheet's seed chooses the FEM band's nodes (another seed,
// another mesh; the same seed, the same mesh), and the log says so; the frontal band is the same
// for every seed; a tearing run's default (auto) is the random band.
TEST(Cli, ARandomBandGivesEachSheetSeedItsOwnFemMesh) {
  const fs::path scratch = scratch_dir("random_band");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml";
  auto mesh = [&](const std::string& name, const std::string& sets) {
    const Result r = run_cli("mesh " + sc + " --quiet " + sets + " --out " + (scratch / name).string(), scratch);
    EXPECT_EQ(r.code, 0) << r.err;
    vtkNew<vtkXMLUnstructuredGridReader> rd;
    rd->SetFileName((scratch / name / "fem_mesh.vtu").c_str());
    rd->Update();
    std::vector<std::array<double, 3>> p(static_cast<std::size_t>(rd->GetOutput()->GetNumberOfPoints()));
    for (std::size_t k = 0; k < p.size(); ++k) rd->GetOutput()->GetPoint(static_cast<vtkIdType>(k), p[k].data());
    return p;
  };
  const auto f1 = mesh("f1", "--set sheet.seed=1 --set solver.fem.band_mesh=frontal"),
             f2 = mesh("f2", "--set sheet.seed=2 --set solver.fem.band_mesh=frontal");
  const auto d1 = mesh("d1", "--set sheet.seed=1");
  const auto r1 = mesh("r1", "--set sheet.seed=1 --set solver.fem.band_mesh=random"),
             r1b = mesh("r1b", "--set sheet.seed=1 --set solver.fem.band_mesh=random"),
             r2 = mesh("r2", "--set sheet.seed=2 --set solver.fem.band_mesh=random");
  ASSERT_GT(f1.size(), 100u);
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(r1, r1b);
  EXPECT_EQ(r1, d1);
  EXPECT_NE(r1, r2);
  EXPECT_NE(r1, f1);
  EXPECT_NEAR(static_cast<double>(r1.size()), static_cast<double>(f1.size()), 0.05 * static_cast<double>(f1.size()));
  std::ifstream log(scratch / "r2" / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("FEM band: random nodes at band_size 2, seed 2"), std::string::npos) << text;
}

// The quick plan's plastic D = 6 h cylinder (sigma_y/E = gamma_s/4) on a random band, seed 3,
// through its first 4 h, where the tool meets the slit's mouth: a Newton solve whose line search
// failed there came back "converged" by PETSc's step-norm test at iteration 0 with |F| = 6.55, and
// the energy guard stopped the run at 2.25 h with 0.76 E h^3 unbooked (fem/petsc_newton.cpp; that
// was on the band's first random stream, shared with the lattice's: its mesh is not this one). The
// step is now cut back instead: the run goes on, and its energy book closes. The mechanism itself
// is FemNewton.AStepNormEndAfterAFailedLineSearchIsNotConvergence.
TEST(Cli, ThePlasticSmallCylinderOnARandomBandPassesTheSlitMouth) {
  const fs::path scratch = scratch_dir("random_band_mouth");
  const std::string sc = std::string(TEARLAB_SOURCE_DIR) + "/validation/cases/cylinder.toml";
  const Result r = run_cli("run " + sc +
                               " --quiet --threads 1 --set solver.kind=fem --set sheet.length=120 --set sheet.width=40 "
                               "--set sheet.notch_length=10 --set tool.diameter=6 --set tool.start=[-4,0,0] "
                               "--set material.yield_strain=0.1 --set sheet.seed=3 --set solver.fem.band_mesh=random "
                               "--set tool.travel=4 --out " + (scratch / "out").string(),
                           scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = tearlab::io::read_json_file(scratch / "out" / "summary.json");
  EXPECT_EQ(j["exit_status"], "ok");
  EXPECT_EQ(j["energy_balance_ok"], true);
  EXPECT_NEAR(static_cast<double>(j["tool_travel"]), 4.0, 1e-9);
}

// solver.fem.mesh_jitter on a curved user mesh is bad input found once the mesh is read (so not in
// tests/data/bad, whose files fail at parsing): one line naming the key and the file, exit code 2,
// no output directory, for `run` and `mesh`.
TEST(Cli, MeshJitterOnACurvedMeshIsOneErrorAndNoDirectory) {
  const fs::path scratch = scratch_dir("mesh_jitter_curved");
  const fs::path sc = scratch / "curved_jitter.toml";
  std::ofstream(sc) << "[sheet]\nmesh_file = \"" << TEARLAB_SOURCE_DIR
                    << "/scenarios/meshes/hemisphere_quarter.geo\"\nlength = 10.0\nwidth = 10.0\nthickness = 0.04\n"
                       "notch_length = 0.0\n[solver]\nkind = \"fem\"\n[solver.fem]\nmesh_jitter = 0.1\n";
  for (const char* cmd : {"run", "mesh"}) {
    SCOPED_TRACE(cmd);
    const fs::path out = scratch / (std::string("out_") + cmd);
    const Result r = run_cli(std::string(cmd) + " " + sc.string() + " --out " + out.string(), scratch);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("solver.fem.mesh_jitter"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("curved_jitter.toml"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "a half-made output directory was left behind";
  }
}

// The two bond kernels (solver.lattice.bond_kernel: vector, the default, and the scalar
// reference) tear the tiny sheet alike: the same broken bonds in the same order, and histories
// equal to rounding (they differ by the compiler's contraction of multiply-adds, ~1e-13 after
// 10 h of travel; the bound leaves room for its growth).
TEST(Cli, BondKernelsGiveTheSameRun) {
  const fs::path scratch = scratch_dir("kernels");
  const std::string base = "run " + std::string(TEARLAB_SOURCE_DIR) +
                           "/scenarios/brittle_cylinder_small.toml --set sheet.length=60 --set sheet.width=24"
                           " --set sheet.notch_length=10 --set tool.diameter=8 --set tool.start=[-4.5,0,0]"
                           " --set tool.travel=10 --threads 1 --quiet --out ";
  Result r = run_cli(base + (scratch / "vector").string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(base + (scratch / "scalar").string() + " --set solver.lattice.bond_kernel=\"scalar\"", scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream resolved(scratch / "scalar" / "scenario.resolved.toml");
  std::stringstream text;
  text << resolved.rdbuf();
  EXPECT_NE(text.str().find("bond_kernel = 'scalar'"), std::string::npos);
  const auto a = tearlab::io::read_csv(scratch / "vector" / "history.csv");
  const auto b = tearlab::io::read_csv(scratch / "scalar" / "history.csv");
  ASSERT_EQ(a.data.rows(), b.data.rows());
  ASSERT_GT(a.data.rows(), 10);
  for (const char* col : {"force_x [E h^2]", "E_axial [E h^3]", "E_bending [E h^3]", "W_tool [E h^3]", "E_fracture [E h^3]"}) {
    const std::string name = std::string(col).substr(0, std::string(col).find(' '));
    const Eigen::VectorXd x = a.column(name), y = b.column(name);
    // (plain loops: Eigen's vectorised maxCoeff trips a GCC 12 -Wmaybe-uninitialized false positive)
    double scale = 1e-300, diff = 0;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      scale = std::max(scale, std::abs(x[k]));
      diff = std::max(diff, std::abs(x[k] - y[k]));
    }
    EXPECT_LT(diff, 1e-9 * scale) << name;
  }
  const Eigen::VectorXd broken = a.column("broken_bonds");
  EXPECT_GT(broken[broken.size() - 1], 0) << "the sheet tore";
  std::ifstream ca(scratch / "vector" / "crack_path.csv"), cb(scratch / "scalar" / "crack_path.csv");
  std::stringstream sa, sb;
  sa << ca.rdbuf();
  sb << cb.rdbuf();
  // the same bonds broke at the same steps (the columns are reference positions and times)
  EXPECT_EQ(sa.str(), sb.str());
}
