#pragma once
// tearlab::contact — explicit (DEM) contact between sheet points and rigid tools / substrate.
//
// Model: linear spring–dashpot normal force plus a Cundall–Strack tangential spring with a
// Coulomb cap (static = dynamic coefficient mu), as in LAMMPS `pair gran/hooke/history`
// (Cundall & Strack, Geotechnique 29, 47 (1979); Silbert et al., PRE 64, 051302 (2001)), with
// the history vector kept in the current tangent plane by "project and rescale" (as LAMMPS
// `pair granular` does; Luding, Granular Matter 10, 235 (2008), discusses the choice).
//
// A sheet point is a sphere of radius r at x; the tool surface is the zero set of its SDF
// (contact/sdf.hpp), evaluated at x: phi, n = grad phi (unit, pointing from the tool toward the
// point). One step of length dt, with v = v_point - v_tool (relative velocity, the tool only
// translates):
//   overlap         delta = r - phi;  no contact if delta <= 0 (history is then cleared)
//   normal          v_n = v . n;  f_n = max(0, k_n delta - gamma_n v_n)     [force]
//                   F_n = f_n n   (repulsive; the dashpot resists approach and separation,
//                                  the clamp forbids attraction)
//   history         xi <- (xi - (xi.n) n) |xi| / |xi - (xi.n) n|   (project, keep length)
//                   xi <- xi + v_t dt,   v_t = v - v_n n                   [length]
//   trial           F_t* = -k_t xi
//   Coulomb         stick  if |F_t*| <= mu f_n:  F_t = F_t*
//                   slide  otherwise:           F_t = mu f_n F_t*/|F_t*|,  xi <- -F_t / k_t
//   dissipation     D = mu f_n (|xi_trial| - |xi_new|) = (|F_t*| - mu f_n) mu f_n / k_t  (slide)
//                   (the work of the friction force over the plastic slip increment; steady
//                   sliding at speed V gives D = mu f_n V dt), 0 when sticking. When a contact
//                   opens, the stored tangential spring energy k_t |xi|^2 / 2 is released and
//                   also booked as dissipation.
//   dashpot loss    D_d = (k_n delta - f_n) v_n dt >= 0 (= gamma_n v_n^2 dt unless clamped),
//                   booked separately from the friction loss.
//   energy budget   (work of the tool) - (work of the contact forces on the points)
//                   = change of stored contact energy + sum of D + sum of D_d
//                   (exact in continuous time; tests/contact checks it for a pushed point).
//   result          F = F_n + F_t on the point; -F on the tool.
// Frictionless contacts (mu = 0 or k_t = 0) have no tangential force and report `sliding`
// whenever the relative velocity has a tangential part.
// Units: k_n, k_t [force/length]; gamma_n [force time/length]; mu dimensionless; energies
// [force length]. In tearlab's non-dimensional units (h = E = rho = 1) forces are in E h^2.
//
// Stability (explicit integration): dt < 2 / omega with omega^2 = k_n / m (and k_t / m); keep
// k_n dt^2 / m well below 1.

#include <Eigen/Core>

#include "contact/sdf.hpp"
#include "contact/tool.hpp"

namespace tearlab::contact {

/// Parameters of the explicit contact law (see the file comment for the formulas).
struct DemContactParams {
  double kn = 1.0;       ///< normal stiffness k_n [force/length], > 0
  double gamma_n = 0.0;  ///< normal dashpot gamma_n [force time/length], >= 0
  double kt = 1.0;       ///< tangential stiffness k_t [force/length], >= 0 (0: frictionless)
  double mu = 0.0;       ///< Coulomb coefficient (static = dynamic), >= 0
};

/// Outcome of one contact evaluation.
struct DemContactResult {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< force ON THE POINT (tool gets -force)
  double normal_force = 0.0;   ///< f_n >= 0
  double overlap = 0.0;        ///< delta = r - phi (> 0 in contact, else 0)
  bool in_contact = false;
  bool sliding = false;        ///< Coulomb cap active this step
  double dissipation = 0.0;    ///< friction energy dissipated in this step (>= 0)
  double damping_dissipation = 0.0;  ///< normal-dashpot energy dissipated in this step (>= 0)
  /// Energy stored in the contact springs after the step: k_n delta^2/2 + k_t |xi|^2/2.
  double stored_energy = 0.0;
};

/// One contact step for a point of radius r against an SDF evaluated at its position.
///   sdf:      the tool's world SdfEval at the point (only phi and grad are used).
///   radius:   r [length] (tearlab: usually half the sheet thickness).
///   v_rel:    v_point - v_tool [length/time].
///   dt:       step length [time] (> 0).
///   xi:       tangential history (3-vector, in/out), zero for a new contact; the caller keeps
///             one per (point, tool) pair (one is enough: all tools are convex).
DemContactResult dem_contact_force(const SdfEval& sdf, double radius,
                                   const Eigen::Vector3d& v_rel, double dt,
                                   const DemContactParams& params, Eigen::Vector3d& xi);

/// Accumulates the reaction on one tool (or the substrate) over a run.
///   force:          reaction on the tool in the current step, = -(sum of forces on points)
///   work:           work done BY the tool ON the sheet, W += (-force) . v_tool dt per step
///                   (zero for a static tool such as the substrate)
///   friction_loss:  sum of DemContactResult::dissipation (booked for static tools too)
///   damping_loss:   sum of DemContactResult::damping_dissipation
///   contacts, sliding: counts in the current step
/// Usage per step: begin_step(); add(...) for each contact; end_step(v_tool, dt).
struct ToolReaction {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  double work = 0.0;
  double friction_loss = 0.0;
  double damping_loss = 0.0;
  long contacts = 0;
  long sliding = 0;

  /// Zeroes the per-step force and counts (cumulative work and loss are kept).
  void begin_step();
  /// Books one contact: force -= r.force, friction_loss += r.dissipation,
  /// damping_loss += r.damping_dissipation, contacts and sliding counted. Open contacts
  /// (r.in_contact false) only book their released history energy.
  void add(const DemContactResult& r);
  /// Books the work of this step: work += (-force) . v_tool dt.
  void end_step(const Eigen::Vector3d& v_tool, double dt);
};

/// Contact of all points with one tool for one explicit step, at time t:
///   X, V:     3 x N positions and velocities of the points (column j = point j);
///   radius:   common point radius r;
///   history:  3 x N tangential histories (in/out; resized and zeroed if its size differs);
///   F:        3 x N forces, the contact forces are ADDED;
///   reaction: begin_step() is called, every contact is added, then end_step(v_tool(t), dt).
/// The tool is evaluated at p(t) with surface velocity v(t); blocks of points that are provably
/// farther than `radius` from it and carry no history are skipped. Runs with OpenMP over fixed
/// blocks of points and sums the reaction block by block in block order, so the result does
/// not depend on the number of threads. Returns reaction.contacts.
long apply_tool_contact(const Tool& tool, double t, double dt, const Eigen::Matrix3Xd& X,
                        const Eigen::Matrix3Xd& V, double radius, const DemContactParams& params,
                        Eigen::Matrix3Xd& history, Eigen::Matrix3Xd& F, ToolReaction& reaction);

}  // namespace tearlab::contact
