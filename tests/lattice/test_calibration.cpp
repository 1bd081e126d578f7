// Calibration of the random beam lattice against the thin-sheet constants it is built for
// (lattice/model.hpp, "Calibration"): E = 1, h = 1, nu = 0.3, rho = 1 (SheetMaterial defaults),
// the default Calibration{C_n, C_b, C_p} of lattice/model.cpp, the default random lattice
// (meshing::make_random_lattice, h = 1) and the solver's default repulsion k_rep = E h.
// Every measurement is made on static equilibria reached by damped dynamics (lattice::Dynamics,
// dt = 0.5 critical_time_step) and repeated for the lattice seeds kSeeds; the tests assert every
// seed and print the per-seed values, their mean and the correction factor C_x / mean that would
// make the mean match (E h, D, M_p scale linearly with C_n, C_b, C_p respectively).
//
// 1. Uniaxial stretch (in-plane E h and nu). Sheet 60h x 30h, edges y0/y1 free. The x0 and x1
//    rows are clamped (Model::fixed: position and rotation held) and displaced affinely,
//    u = (eps x, -nu_d eps y) with eps = 1e-3 and the design nu_d = 0.3, every site starting on
//    the same affine field. Clamping the rows' y would make a stiff end zone (no lateral
//    contraction); prescribing the design contraction there removes it when the lattice has
//    nu = nu_d and leaves an end disturbance proportional to nu - nu_d, which decays over ~W/4.
//    So both constants are read in the middle third, |x - L/2| < L/6, at least 20h from the
//    clamps: eps_xx, eps_yy are the least-squares displacement gradient of all sites there, the
//    membrane force per width is the reaction T / W (T = the x-force of the bonds on the x0 row,
//    equal and opposite on x1: that is checked), so E h = T / (W eps_xx), nu = -eps_yy / eps_xx.
//    (The end-strain value T / (W eps) is printed for comparison.)
// 2. Bending stiffness D = E h^3 / (12 (1 - nu^2)). Cylindrical bending with zero transverse
//    curvature, which is what D measures (a narrow free strip would curl anticlastically and give
//    E h^3 / 12 instead). Sheet 40h x 40h, all four edges clamped to the isometric cylinder
//      (x, y, 0) -> (x_c + sin(phi)/kappa, y, (1 - cos phi)/kappa),  phi = kappa (x - x_c),
//    with site frames rotated by -phi about y (the rotation of the surface normal), kappa = 0.002/h;
//    all sites start on that field and relax (non-affine relaxation only: the cylinder is the exact
//    continuum solution for these boundary values). D is read two ways in the interior, 5h from the
//    clamped rows: (a) energy: the bond energy U of the bonds with both sites inside over their
//    area A = sum L_ref * dual_length / 2 (the bond areas tile the sheet), D = 2 U / (A kappa^2);
//    (b) moment: the moment per width M transmitted across the sections x = 5h, 6h, ..., 35h by the
//    bonds that cross them (|y| < 15h), D = M / kappa. The energy value is the one calibrated and
//    asserted; the moment value must agree with it (on 60h x 60h sheets the two agree to 1 %).
// 3. Plastic bending. sigma_y / E = 0.01, fracture off (gamma_s = 10). Sheet 12h x 32h (arc length
//    12h, so that kappa = 0.3/h bends it by 3.6 rad without self-contact), all edges clamped to the
//    cylinder. The curvature is ramped quasi-statically from 0 in steps of 0.001/h, each followed by
//    20 damped steps (the co-moving update below keeps every site's deviation from the cylinder in
//    its local frame, so only the increment of the non-affine field has to relax; step or rate
//    halved changes M by < 0.5 %); at the checkpoints the sheet is relaxed to static
//    equilibrium and M (the section moment of 2(b), sections x = 3h..9h, |y| < 13h) is read.
//    First yield of the plate is at kappa_y = 2 (1 - nu^2) sigma_y / (E h) = 0.018/h, so
//    kappa = 0.2/h and 0.3/h are 11 and 16 kappa_y, where an elastic-perfectly plastic plate is
//    within 0.3 % of its fully plastic moment. Asserted: M(0.3/h) within 5 % of sigma_y h^2 / 4,
//    and saturation, M(0.2/h) within 5 % of M(0.3/h).
//
// Run time (Release, one core, shared machine): about 2.5 s + 5 s + 3 s.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "lattice/dynamics.hpp"
#include "lattice/forces.hpp"
#include "lattice/model.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

constexpr double kNu = 0.3;                              // design Poisson ratio (E = h = 1)
constexpr double kD = 1.0 / (12 * (1 - kNu * kNu));      // plate bending stiffness [E h^3]
const std::vector<std::uint64_t> kSeeds = {1, 2};

struct Sheet {
  meshing::Lattice lat;
  Model m;
  double L = 0, W = 0;
};

// Sheet [0, L] x [-W/2, W/2] with default material (E = 1, nu = 0.3, h = 1), yield strain
// `yield` (+inf: elastic), no fracture, sites on the `clamp` edges fixed.
void make_sheet(Sheet& s, double L, double W, std::uint64_t seed, double yield, std::uint8_t clamp) {
  meshing::SheetGeometry g;
  g.length = L;
  g.width = W;
  s.L = L;
  s.W = W;
  s.lat = meshing::make_random_lattice(g, 1.0, seed);
  SheetMaterial mat;
  mat.yield_strain = yield;
  mat.fracture_strain = 10;
  s.m = build_model(s.lat, mat, clamp);
}

DynamicsParams relax_params(const Model& m, double damping) {
  DynamicsParams p;
  p.k_rep = 1.0;  // solver default: repulsion_stiffness = 1 E h
  p.damping = damping;
  p.dt = 0.5 * critical_time_step(m, 6 * p.k_rep);
  return p;
}

// Largest net force on a free site.
double residual(const Dynamics& d) {
  const Model& m = d.model();
  double r = 0;
  for (int k = 0; k < m.n; ++k)
    if (!m.fixed[static_cast<std::size_t>(k)]) r = std::max(r, d.forces().col(k).norm());
  return r;
}

// Damped steps until the residual force is below ftol (checked every 50 steps) or max_steps;
// returns the number of steps taken. ftol < 0: exactly max_steps.
int relax(Dynamics& d, double ftol, int max_steps) {
  for (int s = 1; s <= max_steps; ++s) {
    d.step();
    if (ftol >= 0 && s % 50 == 0 && residual(d) < ftol) return s;
  }
  return max_steps;
}

// Least-squares in-plane displacement gradient A (2 x 2, A(a, b) = d u_a / d X_b) of the sites
// `sites`: u = A X + c.
Eigen::Matrix2d fit_gradient(const Model& m, const std::vector<int>& sites) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bx = Eigen::Vector3d::Zero(), by = Eigen::Vector3d::Zero();
  for (int k : sites) {
    const Eigen::Vector3d p(1, m.X_ref(0, k), m.X_ref(1, k));
    N += p * p.transpose();
    bx += (m.X(0, k) - m.X_ref(0, k)) * p;
    by += (m.X(1, k) - m.X_ref(1, k)) * p;
  }
  const Eigen::Matrix3d Ni = N.inverse();
  const Eigen::Vector3d cx = Ni * bx, cy = Ni * by;
  Eigen::Matrix2d A;
  A << cx(1), cx(2), cy(1), cy(2);
  return A;
}

// The cylinder of curvature kappa about the line x = xc (axis along y, centre of curvature at
// z = 1/kappa): position and frame rotation of site k (from its reference position).
Vec3 cyl_pos(const Model& m, int k, double kappa, double xc) {
  const double x = m.X_ref(0, k) - xc, y = m.X_ref(1, k);
  if (kappa == 0) return Vec3(xc + x, y, 0);
  const double phi = kappa * x;
  return Vec3(xc + std::sin(phi) / kappa, y, (1 - std::cos(phi)) / kappa);
}
Mat3 cyl_rot(const Model& m, int k, double kappa, double xc) {
  return Eigen::AngleAxisd(-kappa * (m.X_ref(0, k) - xc), Vec3::UnitY()).toRotationMatrix();
}

// Moves every site from the cylinder k_old to the cylinder k_new keeping its deviation from the
// cylinder in the local frame: with Rd = R_new R_old^T, X <- p_new + Rd (X - p_old), q <- Rd q;
// velocities reset (called on static equilibria or during a quasi-static ramp). Clamped sites
// have no deviation and land exactly on the new cylinder.
void advance_cylinder(Model& m, double k_old, double k_new, double xc) {
  for (int k = 0; k < m.n; ++k) {
    const Mat3 Rd = cyl_rot(m, k, k_new, xc) * cyl_rot(m, k, k_old, xc).transpose();
    const Vec3 dev = m.X.col(k) - cyl_pos(m, k, k_old, xc);
    m.X.col(k) = cyl_pos(m, k, k_new, xc) + Rd * dev;
    Eigen::Quaterniond q(m.Q(0, k), m.Q(1, k), m.Q(2, k), m.Q(3, k));
    q = Eigen::Quaterniond(Rd) * q;
    q.normalize();
    m.Q.col(k) = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    m.V.col(k).setZero();
    m.W.col(k).setZero();
  }
}

// Bonds with both sites at least `margin` from every edge.
std::vector<int> interior_bonds(const Sheet& s, double margin) {
  auto inside = [&](int k) {
    const double x = s.m.X_ref(0, k), y = s.m.X_ref(1, k);
    return x > margin && x < s.L - margin && std::abs(y) < s.W / 2 - margin;
  };
  std::vector<int> out;
  for (std::size_t b = 0; b < s.m.bonds.size(); ++b)
    if (inside(s.m.bonds[b].i) && inside(s.m.bonds[b].j)) out.push_back(static_cast<int>(b));
  return out;
}

// Area of the listed bonds, sum L_ref * dual_length / 2 (these areas tile the sheet).
double bonds_area(const Sheet& s, const std::vector<int>& bonds) {
  double a = 0;
  for (int b : bonds) {
    const std::size_t u = static_cast<std::size_t>(b);
    a += 0.5 * s.m.bonds[u].L0_ref * s.lat.bond_dual_length[u];
  }
  return a;
}

double bonds_energy(const Model& m, const std::vector<int>& bonds) {
  double e = 0;
  for (int bi : bonds) {
    const Bond b = m.bond(static_cast<std::size_t>(bi));
    e += bond_energy(b, m.X.col(b.i), rotation_of(m, b.i), m.X.col(b.j), rotation_of(m, b.j)).total();
  }
  return e;
}

// Bending moment per unit width M_xx across the reference sections x = xs[s] of a sheet bent
// about y (cylinder kappa about x = xc), from the bonds that cross a section with both sites at
// |y| < ymax: the loads of such a bond on its left site (smaller reference x) are the action of
// the right part on the left part, and M_xx = -(their moment about the section's cylinder point)
// . y / (2 ymax), averaged over the sections. Sign: M_xx = D kappa in the elastic range (the
// plate convention; checked against the energy in CylindricalBendingGivesD).
double section_moment(const Model& m, double kappa, double xc, const std::vector<double>& xs, double ymax) {
  double M = 0;
  for (double x_s : xs) {
    const double phi = kappa * (x_s - xc);
    const Vec3 p = kappa == 0 ? Vec3(x_s, 0, 0) : Vec3(xc + std::sin(phi) / kappa, 0, (1 - std::cos(phi)) / kappa);
    for (const BondRecord& r : m.bonds) {
      if (r.broken()) continue;
      const Bond b = m.bond(r);
      const double xi = m.X_ref(0, b.i), xj = m.X_ref(0, b.j);
      if ((xi < x_s) == (xj < x_s)) continue;
      if (std::abs(m.X_ref(1, b.i)) >= ymax || std::abs(m.X_ref(1, b.j)) >= ymax) continue;
      const BondLoad ld = bond_load(b, m.X.col(b.i), rotation_of(m, b.i), m.X.col(b.j), rotation_of(m, b.j));
      const bool i_left = xi < x_s;
      const int kl = i_left ? b.i : b.j;
      const Vec3& f = i_left ? ld.f_i : ld.f_j;
      const Vec3& t = i_left ? ld.tau_i : ld.tau_j;
      M -= (t + (m.X.col(kl) - p).cross(f)).y();
    }
  }
  return M / (static_cast<double>(xs.size()) * 2 * ymax);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string fmt(double x, int prec = 4) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << x;
  return o.str();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- 1. uniaxial stretch ------------------------------------------------------------------

struct StretchResult {
  double Eh = 0, nu = 0, Eh_end = 0;
  double reaction_balance = 0;  // (T_x0 + T_x1) / T: zero in equilibrium
  int steps = 0, max_steps = 0;
};

StretchResult measure_stretch(std::uint64_t seed) {
  const double L = 60, W = 30, eps = 1e-3;
  Sheet s;
  make_sheet(s, L, W, seed, std::numeric_limits<double>::infinity(), meshing::edge::X0 | meshing::edge::X1);
  Model& m = s.m;
  for (int k = 0; k < m.n; ++k) {
    m.X(0, k) = m.X_ref(0, k) * (1 + eps);
    m.X(1, k) = m.X_ref(1, k) * (1 - kNu * eps);
  }
  Dynamics d(m, relax_params(m, 0.1));
  StretchResult r;
  r.max_steps = 40000;
  // bond forces are ~ E h eps h = 1e-3; stop at a residual 1e-5 of that
  r.steps = relax(d, 1e-8, r.max_steps);
  double f0 = 0, f1 = 0;
  for (int k = 0; k < m.n; ++k) {
    if (m.edge_flags[static_cast<std::size_t>(k)] & meshing::edge::X0) f0 += d.forces()(0, k);
    if (m.edge_flags[static_cast<std::size_t>(k)] & meshing::edge::X1) f1 += d.forces()(0, k);
  }
  std::vector<int> mid;
  for (int k = 0; k < m.n; ++k)
    if (std::abs(m.X_ref(0, k) - L / 2) < L / 6) mid.push_back(k);
  const Eigen::Matrix2d A = fit_gradient(m, mid);
  const double T = 0.5 * (f0 - f1);  // tension: the x0 row is pulled towards +x by the sheet
  r.Eh = T / (W * A(0, 0));
  r.nu = -A(1, 1) / A(0, 0);
  r.Eh_end = T / (W * eps);
  r.reaction_balance = (f0 + f1) / T;
  return r;
}

// ---- 2. bending stiffness -----------------------------------------------------------------

struct BendingResult {
  double D_energy = 0, D_moment = 0;  // in units of E h^3 / (12 (1 - nu^2))
  int steps = 0, max_steps = 0;
};

BendingResult measure_bending(std::uint64_t seed) {
  using namespace meshing::edge;
  const double L = 40, W = 40, margin = 5, kappa = 0.002;
  Sheet s;
  make_sheet(s, L, W, seed, std::numeric_limits<double>::infinity(), X0 | X1 | Y0 | Y1);
  Model& m = s.m;
  advance_cylinder(m, 0, kappa, L / 2);
  Dynamics d(m, relax_params(m, 0.03));
  BendingResult r;
  r.max_steps = 40000;
  // moments ~ D kappa; stop at a residual force 2e-5 D kappa / h
  r.steps = relax(d, 2e-5 * kD * kappa, r.max_steps);
  const std::vector<int> in = interior_bonds(s, margin);
  r.D_energy = 2 * bonds_energy(m, in) / (bonds_area(s, in) * kappa * kappa) / kD;
  std::vector<double> xs;
  for (double x = margin; x <= L - margin + 1e-9; x += 1) xs.push_back(x);
  r.D_moment = section_moment(m, kappa, L / 2, xs, W / 2 - margin) / kappa / kD;
  return r;
}

// ---- 3. plastic bending -------------------------------------------------------------------

struct PlasticResult {
  std::vector<double> kappa, M;  // checkpoints and M_xx / (sigma_y h^2 / 4) there
  int steps = 0;
  bool converged = true;
};

PlasticResult measure_plastic(std::uint64_t seed, double yield, const std::vector<double>& checkpoints) {
  using namespace meshing::edge;
  const double L = 12, W = 32, margin = 3, dk = 0.001;
  const int ramp_steps = 20, max_steps = 40000;
  Sheet s;
  make_sheet(s, L, W, seed, yield, X0 | X1 | Y0 | Y1);
  Model& m = s.m;
  const double mp = yield / 4;  // sigma_y h^2 / 4 with E = h = 1
  std::vector<double> xs;
  for (double x = margin; x <= L - margin + 1e-9; x += 1) xs.push_back(x);
  Dynamics d(m, relax_params(m, 0.1));
  PlasticResult r;
  int n = 0;
  for (double target : checkpoints) {
    const int n_target = static_cast<int>(std::lround(target / dk));
    while (n < n_target) {
      advance_cylinder(m, n * dk, (n + 1) * dk, L / 2);
      ++n;
      r.steps += relax(d, -1, ramp_steps);
    }
    const double kappa = n * dk;
    // bond moments ~ M_p; stop at a residual force 4e-5 sigma_y h^2 / 4 / h
    const int st = relax(d, 4e-5 * mp, max_steps);
    r.steps += st;
    r.converged = r.converged && st < max_steps;
    r.kappa.push_back(kappa);
    r.M.push_back(section_moment(m, kappa, L / 2, xs, W / 2 - margin) / mp);
  }
  return r;
}

}  // namespace

TEST(Calibration, UniaxialStretchGivesEhAndNu) {
  const Calibration cal = default_calibration();
  std::vector<double> eh, nu;
  for (std::uint64_t seed : kSeeds) {
    const auto t0 = std::chrono::steady_clock::now();
    const StretchResult r = measure_stretch(seed);
    std::cout << "[stretch seed " << seed << "] Eh ratio " << fmt(r.Eh) << ", nu " << fmt(r.nu) << " (end-strain Eh "
              << fmt(r.Eh_end) << ", reaction balance " << r.reaction_balance << ", " << r.steps << " steps, "
              << fmt(seconds_since(t0), 2) << " s)\n";
    RecordProperty("Eh_ratio_seed" + std::to_string(seed), fmt(r.Eh));
    RecordProperty("nu_seed" + std::to_string(seed), fmt(r.nu));
    EXPECT_LT(r.steps, r.max_steps) << "not relaxed";
    EXPECT_LT(std::abs(r.reaction_balance), 1e-3);
    EXPECT_NEAR(r.Eh, 1.0, 0.03) << "seed " << seed;
    EXPECT_NEAR(r.nu, kNu, 0.03) << "seed " << seed;
    eh.push_back(r.Eh);
    nu.push_back(r.nu);
  }
  std::cout << "[stretch] mean Eh ratio " << fmt(mean(eh)) << ", mean nu " << fmt(mean(nu)) << "; C_n = " << cal.C_n
            << ", C_n for mean Eh = 1: " << fmt(cal.C_n / mean(eh)) << "\n";
  RecordProperty("Eh_ratio_mean", fmt(mean(eh)));
  RecordProperty("nu_mean", fmt(mean(nu)));
}

TEST(Calibration, CylindricalBendingGivesD) {
  const Calibration cal = default_calibration();
  std::vector<double> de, dm;
  for (std::uint64_t seed : kSeeds) {
    const auto t0 = std::chrono::steady_clock::now();
    const BendingResult r = measure_bending(seed);
    std::cout << "[bending seed " << seed << "] D ratio " << fmt(r.D_energy) << " (energy), " << fmt(r.D_moment)
              << " (section moment), " << r.steps << " steps, " << fmt(seconds_since(t0), 2) << " s\n";
    RecordProperty("D_ratio_seed" + std::to_string(seed), fmt(r.D_energy));
    RecordProperty("D_ratio_moment_seed" + std::to_string(seed), fmt(r.D_moment));
    EXPECT_LT(r.steps, r.max_steps) << "not relaxed";
    EXPECT_NEAR(r.D_energy, 1.0, 0.05) << "seed " << seed;
    EXPECT_NEAR(r.D_moment, 1.0, 0.05) << "seed " << seed;
    EXPECT_NEAR(r.D_moment, r.D_energy, 0.03 * r.D_energy) << "energy and moment disagree, seed " << seed;
    de.push_back(r.D_energy);
    dm.push_back(r.D_moment);
  }
  std::cout << "[bending] mean D ratio " << fmt(mean(de)) << " (energy), " << fmt(mean(dm)) << " (moment); C_b = "
            << cal.C_b << ", C_b for mean D = 1: " << fmt(cal.C_b / mean(de)) << "\n";
  RecordProperty("D_ratio_mean", fmt(mean(de)));
}

TEST(Calibration, PlasticMomentSaturatesAtSigmaYH2Over4) {
  const Calibration cal = default_calibration();
  const double yield = 0.01;
  const std::vector<double> checkpoints = {0.1, 0.15, 0.2, 0.3};  // kappa h
  std::vector<double> m_sat, sat_ratio;
  for (std::uint64_t seed : kSeeds) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlasticResult r = measure_plastic(seed, yield, checkpoints);
    std::cout << "[plastic seed " << seed << "] M / (sigma_y h^2/4):";
    for (std::size_t i = 0; i < r.kappa.size(); ++i) std::cout << " " << fmt(r.M[i]) << " at kappa h = " << r.kappa[i] << ";";
    std::cout << " " << r.steps << " steps, " << fmt(seconds_since(t0), 2) << " s\n";
    const double M2 = r.M[2], M3 = r.M[3];
    RecordProperty("Mp_ratio_seed" + std::to_string(seed), fmt(M3));
    EXPECT_TRUE(r.converged) << "not relaxed";
    EXPECT_NEAR(M3, 1.0, 0.05) << "M at kappa h = 0.3, seed " << seed;
    EXPECT_NEAR(M2 / M3, 1.0, 0.05) << "M not saturated: M(0.2/h) / M(0.3/h), seed " << seed;
    m_sat.push_back(M3);
    sat_ratio.push_back(M2 / M3);
  }
  std::cout << "[plastic] mean Mp ratio (kappa h = 0.3) " << fmt(mean(m_sat)) << ", mean M(0.2/h)/M(0.3/h) "
            << fmt(mean(sat_ratio)) << "; C_p = " << cal.C_p << ", C_p for mean M(0.3/h) = sigma_y h^2/4 (if M were "
            << "linear in C_p): " << fmt(cal.C_p / mean(m_sat)) << "\n";
  RecordProperty("Mp_ratio_mean", fmt(mean(m_sat)));
}
