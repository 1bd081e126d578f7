#pragma once
// Synthetic inputs with known answers for the tearlab::validation tests: crack bands along a
// curve y = g(x) (jittered, like the band of broken bonds a crack leaves), radial cracks,
// isolated outliers, histories with a prescribed force and energy budget, written in the
// solvers' formats (README.md "Outputs") with io::CsvWriter, and a per-test temporary directory.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "io/csv_writer.hpp"
#include "validation/crack_fronts.hpp"
#include "validation/force_metrics.hpp"
#include "validation/setup.hpp"

namespace tearlab::validation::testing {

namespace fs = std::filesystem;
inline constexpr double kPi = 3.14159265358979323846;
/// validation::Setup under another name: inside a GoogleTest body the name `Setup` finds
/// testing::Test::Setup (GoogleTest's trap for misspelled SetUp) before the struct.
using Geometry = ::tearlab::validation::Setup;

/// A fresh temporary directory per test, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("tearlab_validation_") + info->test_suite_name() + "_" + info->name() + "_" +
                       std::to_string(::getpid());
    for (char& c : name)
      if (c == '/') c = '_';  // parameterised tests are named "Prefix/Suite", "Case/0"
    dir_ = fs::temp_directory_path() / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

/// The small lateral-cutting geometry of scenarios/*_cylinder_small.toml (D = 25 h).
inline Setup cylinder_setup() {
  Setup s;
  s.sheet_length = 320.0;
  s.sheet_width = 80.0;
  s.notch_length = 37.5;
  s.notch_width = 27.0;
  s.tool_start = Eigen::Vector3d(24.0, 0.0, 0.0);
  s.tool_direction = Eigen::Vector3d(1.0, 0.0, 0.0);
  s.tool_diameter = 25.0;
  return s;
}

/// Points of a crack band along y = g(x), x ∈ [x0, x1]: per step of `step` in x, `per_step`
/// points at x0 + (i + U(0,1)) step, y = g(x) + U(-jitter, jitter). The tool displacement at
/// which a point breaks is x - 24 (the tool 1 h ahead of the notch tip, moving with the tip).
inline void add_band(std::vector<CrackPoint>& pts, std::mt19937& rng, const std::function<double(double)>& g,
                     double x0, double x1, double step = 0.5, int per_step = 2, double jitter = 1.0) {
  std::uniform_real_distribution<double> u01(0.0, 1.0), uj(-jitter, jitter);
  const int n = static_cast<int>(std::floor((x1 - x0) / step));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < per_step; ++k) {
      CrackPoint p;
      p.x = x0 + (i + u01(rng)) * step;
      p.y = g(p.x) + uj(rng);
      p.tool_displacement = std::max(0.0, p.x - 24.0);
      p.time = p.tool_displacement / 0.02;
      p.mode = (k % 2) ? 2 : 1;
      pts.push_back(p);
    }
}

/// `count` isolated broken bonds placed uniformly in [x0, x1] × [y0, y1].
inline void add_outliers(std::vector<CrackPoint>& pts, std::mt19937& rng, int count, double x0, double x1, double y0,
                         double y1) {
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  for (int i = 0; i < count; ++i) {
    CrackPoint p;
    p.x = ux(rng);
    p.y = uy(rng);
    p.tool_displacement = std::max(0.0, p.x - 24.0);
    p.time = p.tool_displacement / 0.02;
    pts.push_back(p);
  }
}

/// Write crack_path.csv in the solvers' format.
inline void write_crack_path(const fs::path& path, const std::vector<CrackPoint>& pts) {
  io::CsvWriter w(path,
                  {{"x", "h"}, {"y", "h"}, {"z", "h"}, {"time", "h/c"}, {"tool_displacement", "h"}, {"mode", "-"}},
                  {"units: non-dimensional (h = 1, E = 1, rho = 1; time in h/c, c = sqrt(E/rho))",
                   "synthetic crack path (tests/validation)",
                   "one row per broken bond: reference midpoint, time, tool travel, mode (1 tensile, 2 shear)"});
  for (const auto& p : pts) w.write_row({p.x, p.y, p.z, p.time, p.tool_displacement, static_cast<double>(p.mode)});
}

/// Write history.csv in the lattice solver's column layout: rows at u = 0, du, ..., u_end with
/// force(u) = the reaction on the tool, and E_fracture, W_plastic growing linearly from 0 to
/// their end values.
inline void write_history(const fs::path& path, double u_end, double du,
                          const std::function<Eigen::Vector3d(double)>& force, double E_fracture_end,
                          double W_plastic_end) {
  const std::string e = "E h^3";
  io::CsvWriter w(path,
                  {{"time", "h/c"},        {"tool_displacement", "h"}, {"force_x", "E h^2"},  {"force_y", "E h^2"},
                   {"force_z", "E h^2"},   {"E_axial", e},             {"E_shear", e},        {"E_bending", e},
                   {"E_torsion", e},       {"E_repulsion", e},         {"E_contact", e},      {"E_kinetic", e},
                   {"W_plastic", e},       {"E_fracture", e},          {"W_damping", e},      {"W_friction", e},
                   {"W_tool", e},          {"balance_error", e},       {"broken_bonds", "-"}},
                  {"units: non-dimensional (h = 1, E = 1, rho = 1; time in h/c, c = sqrt(E/rho))",
                   "synthetic history (tests/validation)"});
  const int n = static_cast<int>(std::floor(u_end / du + 1e-9));
  for (int i = 0; i <= n; ++i) {
    const double u = i * du;
    const double f = u_end > 0.0 ? u / u_end : 1.0;
    const Eigen::Vector3d F = force(u);
    const double Ef = f * E_fracture_end, Wp = f * W_plastic_end;
    w.write_row({u / 0.02, u, F.x(), F.y(), F.z(), 1.0, 0.1, 0.01, 0.0, 0.0, 0.0, 0.0, Wp, Ef, 0.0, 0.0,
                 Ef + Wp + 1.11, 0.0, static_cast<double>(i)});
  }
}

/// A constant pushing force of 1 along +x (reaction -1).
inline Eigen::Vector3d flat_force(double) { return Eigen::Vector3d(-1.0, 0.0, 0.0); }

/// Sawtooth pushing force along +x: rises linearly from 1 to 1.5 over each `period`, then drops.
inline std::function<Eigen::Vector3d(double)> sawtooth_force(double period, double noise, unsigned seed) {
  auto rng = std::make_shared<std::mt19937>(seed);
  return [=](double u) {
    std::uniform_real_distribution<double> un(-noise, noise);
    const double frac = u / period - std::floor(u / period);
    return Eigen::Vector3d(-(1.0 + 0.5 * frac + un(*rng)), 0.0, 0.0);
  };
}

}  // namespace tearlab::validation::testing
