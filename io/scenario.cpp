#include "io/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace tearlab::io {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

KeyDef D(std::string path, double def, Dim dim, double lo, double hi, bool lo_ex, bool hi_ex,
         std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Double;
  k.def = def;
  k.dim = dim;
  k.min = lo;
  k.max = hi;
  k.min_exclusive = lo_ex;
  k.max_exclusive = hi_ex;
  k.doc = std::move(doc);
  return k;
}
KeyDef Pos(std::string path, double def, Dim dim, std::string doc) {  // > 0, finite
  return D(std::move(path), def, dim, 0, 1e300, true, false, std::move(doc));
}
KeyDef NonNeg(std::string path, double def, Dim dim, std::string doc) {
  return D(std::move(path), def, dim, 0, 1e300, false, false, std::move(doc));
}
KeyDef Any(std::string path, double def, Dim dim, std::string doc) {
  return D(std::move(path), def, dim, -1e300, 1e300, false, false, std::move(doc));
}
KeyDef E(std::string path, std::string def, std::vector<std::string> choices, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Enum;
  k.def = std::move(def);
  k.choices = std::move(choices);
  k.doc = std::move(doc);
  return k;
}
KeyDef S(std::string path, std::string def, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::String;
  k.def = std::move(def);
  k.doc = std::move(doc);
  return k;
}
KeyDef B(std::string path, bool def, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Bool;
  k.def = def;
  k.doc = std::move(doc);
  return k;
}
KeyDef I(std::string path, std::int64_t def, double lo, double hi, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Int;
  k.def = def;
  k.min = lo;
  k.max = hi;
  k.doc = std::move(doc);
  return k;
}
KeyDef V3(std::string path, std::vector<double> def, Dim dim, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Vec3;
  k.def = std::move(def);
  k.dim = dim;
  k.doc = std::move(doc);
  return k;
}
KeyDef L(std::string path, std::vector<std::string> def, std::vector<std::string> choices,
         std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::StringList;
  k.def = std::move(def);
  k.choices = std::move(choices);
  k.doc = std::move(doc);
  return k;
}

const std::vector<std::string> kEdges = {"x0", "x1", "y0", "y1"};
const std::vector<std::string> kFields = {"displacement",     "velocity",        "stretching_energy",
                                          "bending_energy",   "plastic_strain",  "bond_strain",
                                          "broken",           "reference_position"};

std::vector<KeyDef> make_keys() {
  return {
      E("units.system", "nondimensional", {"nondimensional", "SI"},
        "nondimensional: lengths in h, stresses in E, densities in rho, times in h/c (c = sqrt(E/rho)); SI: m, Pa, kg/m^3, s"),

      Pos("sheet.length", 1280, Dim::Length, "sheet extent along the tool path (x)"),
      Pos("sheet.width", 320, Dim::Length, "sheet extent across the tool path (y)"),
      Pos("sheet.thickness", 1, Dim::Length, "sheet thickness h (the lattice has mean area h^2 per site)"),
      NonNeg("sheet.notch_length", 150, Dim::Length, "length of the notch cut in from the short edge x = 0"),
      NonNeg("sheet.notch_width", 0, Dim::Length, "width of the notch (0: a slit)"),
      Any("sheet.notch_y", 0, Dim::Length, "y of the notch centre line"),
      L("sheet.clamped", {"y0", "y1"}, kEdges, "clamped edges: x0 (x = 0), x1 (x = length), y0 (y = -width/2), y1 (y = +width/2)"),
      I("sheet.seed", 1, 0, 9.2e18, "seed of the random lattice (same seed, same lattice)"),
      D("sheet.min_spacing", 0.7, Dim::Ratio, 0.1, 0.8, false, false,
        "minimum distance between lattice sites, as a fraction of h"),
      NonNeg("sheet.imperfection", 0.02, Dim::Ratio,
             "amplitude of a seeded random out-of-plane offset of each lattice site and FEM node, as a fraction of h (stress-free); breaks the up-down symmetry so that compressed regions can buckle"),
      L("sheet.cuts", {}, {}, "straight cuts \"x0, y0, x1, y1\" (reference positions in the sheet's plane) made before the run, besides the notch: the lattice leaves out every bond whose chord crosses one, as if broken at rest (e.g. radial cuts fixing the petal number under a cone); lattice solver only"),
      S("sheet.mesh_file", "", "optional gmsh .geo or .msh sheet replacing the rectangle (path relative to the scenario file)"),

      Pos("material.E", 1, Dim::Stress, "Young's modulus E"),
      D("material.nu", 0.3, Dim::Ratio, -1, 0.5, true, true, "Poisson ratio (FEM; the lattice reports its own)"),
      Pos("material.density", 1, Dim::Density, "mass density rho"),
      D("material.yield_strain", kInf, Dim::Strain, 0, kInf, true, false,
        "yield strain sigma_y/E of the ideal elastic-plastic law; inf: elastic until fracture"),
      Pos("material.fracture_strain", 0.4, Dim::Strain, "fracture strain gamma_s: a lattice bond breaks when its strain exceeds it; an FEM face when its tensile or shear strain exceeds gamma_s x the calibration factor of solver.fem.failure_calibration x solver.fem.failure_strain_scale, with the crack band rule of solver.fem.failure_regularisation"),

      E("tool.shape", "cylinder", {"cylinder", "blade", "cone"}, "rigid tool: cylinder (axis normal to the sheet), blade (tilted rectangular plate), cone (apex down)"),
      Pos("tool.diameter", 100, Dim::Length, "cylinder diameter D"),
      Pos("tool.blade_width", 15, Dim::Length, "blade width b (across the path)"),
      Pos("tool.blade_thickness", 2, Dim::Length, "blade thickness (along the path)"),
      D("tool.tilt", 45, Dim::Angle, 0, 85, false, false, "blade tilt from the sheet normal, leaning into the motion"),
      D("tool.half_angle", 45, Dim::Angle, 1, 89, false, false, "cone half-angle"),
      NonNeg("tool.tip_radius", 0, Dim::Length, "cone: radius of its rounded tip, a spherical cap tangent to the lateral surface (0: sharp); tool.start stays the sharp cone's apex, the cap's lowest point is tip_radius (1/sin(half_angle) - 1) above it"),
      D("tool.height", kInf, Dim::Length, 0, kInf, true, false, "tool extent along its own axis (inf: unbounded)"),
      V3("tool.start", {-51, 0, 0}, Dim::Length, "reference point of the tool at t = 0 (cylinder axis at z = 0; blade bottom-edge centre; cone apex)"),
      V3("tool.direction", {1, 0, 0}, Dim::None, "direction of the tool path (normalised)"),
      Pos("tool.speed", 0.01, Dim::Velocity, "tool speed (quasi-static: well below the wave speed c)"),
      Pos("tool.travel", 1000, Dim::Length, "distance the tool travels; the run ends there"),
      NonNeg("tool.friction", 0.25, Dim::Ratio, "Coulomb friction coefficient mu between tool and sheet (static = dynamic)"),
      Pos("tool.stiffness", 1, Dim::Ratio, "contact penalty stiffness, in units of E h (force per length of overlap)"),

      B("substrate.enabled", false, "rigid substrate (half-space) under the sheet"),
      Any("substrate.height", -1, Dim::Length, "z of the substrate surface"),
      Pos("substrate.stiffness", 1, Dim::Ratio, "substrate penalty stiffness, in units of E h"),
      NonNeg("substrate.friction", 0, Dim::Ratio, "Coulomb friction coefficient between substrate and sheet"),

      B("shell.enabled", false, "run the shell problem of this table instead of the tearing experiment (solver.kind = \"fem\"): no tool, no substrate, sheet.clamped unused; the supports and loads below, ramped by the load factor lambda from 0 to 1. Node groups: all, the rectangle's edges x0, x1, y0, y1 and notch, or the physical curves of sheet.mesh_file (which may be curved)"),
      I("shell.steps", 10, 1, 1e6, "load steps from lambda = 0 to 1 (each halved on divergence down to 1e-6, regrown after easy steps)"),
      L("shell.pinned", {}, {}, "node groups held at their reference positions"),
      L("shell.clamped", {}, {}, "node groups pinned, with the rotation about their boundary edges held too"),
      L("shell.symmetry_x", {}, {}, "node groups on a symmetry plane normal to x: u_x = 0 and no rotation out of that plane"),
      L("shell.symmetry_y", {}, {}, "node groups on a symmetry plane normal to y"),
      L("shell.symmetry_z", {}, {}, "node groups on a symmetry plane normal to z"),
      L("shell.fix_x", {}, {}, "node groups with u_x = 0 (e.g. a rigid diaphragm in the y-z plane: fix_y and fix_z)"),
      L("shell.fix_y", {}, {}, "node groups with u_y = 0"),
      L("shell.fix_z", {}, {}, "node groups with u_z = 0"),
      L("shell.displacement_groups", {}, {}, "node groups moved by lambda x shell.displacement (all three components prescribed)"),
      V3("shell.displacement", {0, 0, 0}, Dim::Length, "prescribed displacement of shell.displacement_groups at lambda = 1"),
      L("shell.rotation_groups", {}, {}, "node groups whose boundary edges are clamped to a normal rotated by lambda x rotation_angle about rotation_axis (an edge rotation; the nodes stay free: e.g. an end moment by rotation)"),
      V3("shell.rotation_axis", {0, 1, 0}, Dim::None, "axis of the prescribed edge rotation (normalised)"),
      Any("shell.rotation_angle", 0, Dim::Angle, "prescribed edge rotation at lambda = 1"),
      L("shell.point_force_groups", {}, {}, "node groups that share lambda x shell.point_force equally (each group carries the whole force)"),
      V3("shell.point_force", {0, 0, 0}, Dim::Force, "total force on each of shell.point_force_groups at lambda = 1"),
      L("shell.edge_force_groups", {}, {}, "node groups whose boundary edges carry lambda x shell.edge_force per unit length"),
      V3("shell.edge_force", {0, 0, 0}, Dim::LineForce, "distributed edge force at lambda = 1 (dead load)"),
      L("shell.edge_moment_groups", {}, {}, "node groups whose boundary edges carry lambda x shell.edge_moment per unit length, about each edge"),
      Any("shell.edge_moment", 0, Dim::Force, "edge moment per unit length at lambda = 1 (moment/length, i.e. a force), about the edge as it turns; positive curls the edge towards the side of the face normal (e.g. an end moment rolling up a strip)"),
      Any("shell.pressure", 0, Dim::Stress, "pressure at lambda = 1 along the reference normal of the (consistently oriented) faces, dead load"),
      V3("shell.body_force", {0, 0, 0}, Dim::BodyForce, "body force per volume at lambda = 1 (e.g. self weight), dead load"),
      L("shell.probes", {}, {}, "probe points \"x, y, z\" (reference positions; the nearest node is used): displacement written to history.csv every step"),

      E("solver.kind", "lattice", {"lattice", "fem"}, "which solver runs the scenario"),
      D("solver.lattice.dt_factor", 0.5, Dim::Ratio, 0, 1, true, false, "time step as a fraction of the Gershgorin bound 2/omega_max (measured stability limit: 1.5-2 times the bound)"),
      NonNeg("solver.lattice.damping", 0.01, Dim::Ratio, "viscous damping rate gamma, in units of c/h (about twice the frequency of the slowest flexural mode that matters, a wave of length ~2D: critical damping of the sheet's response to the tool)"),
      D("solver.lattice.bond_damping", 0, Dim::Ratio, 0, 0.1, false, false, "dashpot rate gamma_b on the deformation rate of every intact bond (relative velocity less the pair's rigid motion, and relative rotation rate), in units of c/h: an isolated pair's relative motion decays at gamma_b; unlike solver.lattice.damping it does not resist the rigid motion of the sheet or a flap (lattice/dynamics.hpp). 0: none"),
      Pos("solver.lattice.repulsion_stiffness", 1, Dim::Ratio, "self-avoidance stiffness between non-bonded sites, in units of E h"),
      D("solver.lattice.skin", 0.6, Dim::Ratio, 0, 10, true, false, "Verlet skin of the self-contact neighbour list, as a fraction of h (a rebuild when a site has moved skin/2; the pairs found do not depend on it, only the cost: docs/results.md)"),
      D("solver.lattice.contact_radius", 0.5, Dim::Ratio, 0, 5, true, false, "radius of a site for tool and substrate contact, as a fraction of h"),
      B("solver.lattice.plastic_transverse_shear", false, "let the bonds' transverse shear (the chord tilting out of the sheet's plane against the ends' rotations) yield as the other modes do; false keeps it elastic: it stands for the thin sheet's Kirchhoff constraint, and yielding it lets a fold kink at a site and break its bonds in shear (docs/lattice.md)"),
      E("solver.lattice.bond_kernel", "vector", {"vector", "scalar"}, "bond kernel: vector (the elastic bonds 8 at a time in SIMD lanes, the rest through the scalar bond law) or scalar (the bond law one bond at a time: the reference, slower); the two agree to rounding (lattice/bond_block.hpp)"),
      Pos("solver.fem.mesh_size", 4, Dim::Length, "target element size away from the crack band"),
      Pos("solver.fem.band_size", 2, Dim::Length, "element size in the refined band along the expected crack path (a Kirchhoff element spans two thicknesses or more; the crack band rule keeps the fracture energy per length)"),
      NonNeg("solver.fem.band_halfwidth", 0, Dim::Length, "half-width of the refined band (0: the tool diameter)"),
      D("solver.fem.mesh_jitter", 0, Dim::Ratio, 0, 0.3, false, false, "random in-plane move of every interior FEM node, up to this fraction of its shortest edge, seeded by sheet.seed (boundary and slit nodes stay): each seed gets its own mesh, as each lattice seed its own sites, so that an ensemble over seeds samples the element rows an element-deletion crack runs along (meshing/mesh_jitter.hpp; docs/validation.md). Planar sheets only. 0: the mesh as gmsh makes it"),
      E("solver.fem.band_mesh", "auto", {"auto", "frontal", "random"}, "nodes of the refined band: frontal: the nodes gmsh's Frontal-Delaunay algorithm places, the same for every seed (an element-deletion crack then follows the same element rows on every seed); random: a random set at the band's size, seeded by sheet.seed (random sequential addition, as the lattice's sites) and triangulated by gmsh, so that each seed has its own element rows (meshing/random_band.hpp; docs/validation.md), generated sheets with a band only; auto: random for tearing runs on a generated sheet with a band, frontal otherwise (shell problems, sheet.mesh_file, no band)"),
      I("solver.fem.layers", 5, 5, 99, "integration layers through the thickness"),
      E("solver.fem.linear_solver", "auto", {"auto", "lu", "ilu_gmres"}, "linear solver of each Newton iteration: lu: MUMPS' LU; ilu_gmres: GMRES preconditioned by ILU(1) to a relative 1e-6, a Newton solve whose linear solve fails redone with the LU (serial runs; several ranks take the LU); auto: ilu_gmres for dynamic tearing runs (inertia and damping on the diagonal: about 20 GMRES iterations, the runs about 20 % faster, docs/fem.md), lu for quasi-static runs and shell problems (thin shells' matrices are beyond ILU(1); shell problems factorise without MUMPS' scaling, -fem_mat_mumps_icntl_8 0 unless solver.fem.petsc_options names it: the same results, the LU 13-36 % faster, docs/fem.md). A -fem_ksp_type or -fem_pc_type in solver.fem.petsc_options overrides both"),
      S("solver.fem.petsc_options", "", "extra PETSc options database entries (solver prefix fem_), e.g. \"-fem_snes_monitor -fem_snes_rtol 1e-10\""),
      E("solver.fem.bending", "auto", {"auto", "shared_gradient", "midedge_average", "quadratic_patch"}, "bending discretisation of the rotation-free triangle: auto: shared_gradient for shell problems ([shell]), midedge_average for tearing runs (half the assembly time on a small tearing run, within a few % on their Frontal-Delaunay meshes); midedge_average: mid-edge normals averaged across each edge (passes the patch test; exact on point-symmetric patches only); quadratic_patch: curvature of the quadratic interpolant over the face and its three neighbours (exact for quadratic surfaces on any patch, fails the patch test: wrong limits on alternating and criss-cross grids); shared_gradient: mid-side gradients of a least-squares quadratic per edge, shared by its two faces (both properties; a 12-node stencil); docs/fem.md"),
      E("solver.fem.quadrature", "simpson", {"simpson", "gauss", "midpoint"}, "rule through the thickness (simpson: odd layers, exact elastic bending and fully plastic moment when layers - 1 is a multiple of 4)"),
      Pos("solver.fem.step", 0.5, Dim::Length, "tool travel per load step: halved on divergence, regrown by 1.5 after easy steps up to this value"),
      Pos("solver.fem.step_near_failure", 0.16, Dim::Length, "tearing runs: the largest load step while some face is near failure (its failure ratio, the strain ratio that more than half of its thickness points reach, at least 0.8) or the step deleted faces. The FEM's toughness depends on the step in which the crack runs (a face is deleted between steps, strained past its limit by up to a step's increment): on the quick brittle cylinder Gamma = 0.166, 0.208, 0.199, 0.185 E h at steps 0.5, 0.25, 0.16, 0.1 h, and the lattice calibration (solver.fem.failure_calibration) holds at 0.16 h (docs/fem.md, \"Steps near failure\"). At least solver.fem.step: no cap"),
      Pos("solver.fem.min_step", 1e-4, Dim::Length, "smallest tool-travel increment before the run gives up"),
      NonNeg("solver.fem.regularisation", 1e-6, Dim::Ratio, "nodal spring to the last converged positions, in units of E h (keeps detached fragments non-singular; its work is booked as dissipation)"),
      E("solver.fem.failure_regularisation", "crack_band", {"crack_band", "none"}, "element-size regularisation of the failure strain: crack_band: gamma_s sqrt(h / l_e) (equal fracture energy per crack length at any element size l_e); none: gamma_s"),
      E("solver.fem.failure_calibration", "lattice", {"lattice", "none"}, "lattice: the FEM's failure strain is gamma_s x 1.55 on a frontal band, x 1.45 on a random one (solver.fem.band_mesh; after the crack band rule), the factor that gives the FEM the lattice's toughness on the quick brittle cylinder tear, measured (fem/failure.hpp, docs/validation.md); none: gamma_s"),
      Pos("solver.fem.failure_strain_scale", 1, Dim::Ratio, "further factor on the FEM's failure strain, after the crack band rule and solver.fem.failure_calibration"),
      I("solver.fem.max_deletion_passes", 30, 1, 100000, "deletion and re-solve passes per load step at most"),
      I("solver.fem.deletions_per_pass", 8, 1, 100000, "most-strained failing elements deleted per pass"),
      Pos("solver.fem.contact_scale", 10, Dim::Ratio, "FEM penalty stiffness per node = contact_scale x tool.stiffness (or substrate.stiffness) x E h x (mean nodal area / h^2): nodes stand for larger areas than lattice sites and the implicit solve takes stiffer contact"),
      B("solver.fem.self_contact", true, "repulsion of range h between the shell's nodes and between a node and an edge (terms that hold energy at rest excluded; the nodes of one face included), the lattice's self-avoidance: stiffness solver.lattice.repulsion_stiffness x E h x solver.fem.contact_scale x (mean nodal area / h^2). Keeps faces from being crushed onto a line and layers from passing through each other (fem/self_contact.hpp); tearing runs only"),
      B("solver.fem.contact_lookahead", true, "contact look-ahead of each Newton iteration of a tearing run (serial runs): where the full Newton step takes nodes out of contact into the tool or the substrate, the direction is solved again with their penalty added, linearised at the iterate (a primal active-set iteration, at most 3 extra linear solves), and replaces the Newton direction if it is one of descent. The function and Jacobian stay exact, so the converged state is the same; the line search cuts fewer steps (fem/petsc_newton.hpp; docs/fem.md)"),
      B("solver.fem.dynamic", true, "inertia (solver.fem.integrator, with solver.fem.damping) instead of quasi-static steps, for the bursts of tearing; tearing runs only (shell problems are quasi-static)"),
      E("solver.fem.integrator", "backward_euler", {"newmark", "backward_euler"}, "dynamic: backward_euler: L-stable, its numerical dissipation booked from its exact energy identity (W_numerical); newmark: trapezoidal rule, no numerical dissipation, its book open by the rule's quadrature error (energy is gained in the bursts of tearing)"),
      NonNeg("solver.fem.damping", 0.01, Dim::Ratio, "dynamic: mass-proportional damping rate c, in units of c/h (force -c m v on every node; its work is booked as damping); the lattice's default"),
      E("solver.fem.after_deletion", "continue", {"resolve", "continue"}, "dynamic runs, after deleting elements: continue: one deletion pass per step, the next steps (increment halved) carry the release; resolve: re-solve at the same load, pass after pass (quasi-static runs always do)"),

      S("output.directory", "", "output directory (default: out/<scenario name>); relative to the working directory"),
      Pos("output.frame_interval", 20, Dim::Length, "tool travel between VTK frames"),
      Pos("output.history_interval", 1, Dim::Length, "tool travel between rows of history.csv"),
      NonNeg("output.checkpoint_interval", 50, Dim::Length,
             "tool travel between checkpoints (OUT/checkpoint.bin, continued by `tearlab resume OUT`); 0: none by travel. A checkpoint is also written on SIGINT/SIGTERM"),
      NonNeg("output.checkpoint_minutes", 10, Dim::None,
             "wall-clock minutes between checkpoints, whichever of this and checkpoint_interval comes first; 0: none by wall-clock time"),
      L("output.fields", kFields, kFields, "fields written to the VTK frames"),
  };
}

/// Exactly N finite numbers in `text`, separated by commas and/or spaces ("x, y, z").
template <std::size_t N>
bool finite_numbers(const std::string& text, std::array<double, N>& x) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  for (double& v : x)
    if (!(in >> v) || !std::isfinite(v)) return false;
  std::string rest;
  return !(in >> rest);
}

SpecError err(const Scenario& s, const std::string& key, const std::string& why) {
  return SpecError(s.source_file, s.resolved.line(key), key, why);
}

// Distance from the point (x, y) to the sheet material: the rectangle
// [0, L] x [-W/2, W/2] minus the notch [0, nl] x [ny - nw/2, ny + nw/2].
// Zero inside the material.
double distance_to_material(const SheetParams& sh, double x, double y) {
  const double hw = 0.5 * sh.width;
  const double nlo = sh.notch_y - 0.5 * sh.notch_width, nhi = sh.notch_y + 0.5 * sh.notch_width;
  const bool in_notch_band = y > nlo && y < nhi && sh.notch_length > 0 && sh.notch_width > 0;
  const double cx = std::clamp(x, 0.0, sh.length), cy = std::clamp(y, -hw, hw);
  double d = std::hypot(x - cx, y - cy);
  const bool q_in_notch = cx < sh.notch_length && cy > nlo && cy < nhi && in_notch_band;
  if (q_in_notch) d += std::min({sh.notch_length - cx, cy - nlo, nhi - cy});
  return d;
}

// Radius of the tool's footprint in the sheet plane (z = 0) when its reference point
// is at height z (a lower bound for the blade: half its width).
double footprint_radius(const ToolParams& t, double z, double thickness) {
  if (t.shape == "cylinder") return std::abs(z) <= 0.5 * t.height ? 0.5 * t.diameter : -1;
  if (t.shape == "blade") {
    // bottom edge at z; reaches the plane if it is at or below it and tall enough
    const double reach = t.height * std::cos(t.tilt_deg * M_PI / 180.0);
    return (z <= 0.5 * thickness && z + reach >= 0) ? 0.5 * t.blade_width : -1;
  }
  // cone: apex at z, opening upwards; a rounded tip (tip_radius rt) is a spherical cap centred at
  // rt / sin(beta) above the apex, tangent to the lateral surface at rt (1/sin(beta) - sin(beta))
  if (z > 0) return -1;
  const double beta = t.half_angle_deg * M_PI / 180.0, d = -z;
  if (d > t.height) return t.height * std::tan(beta);
  const double rt = t.tip_radius, c = rt / std::sin(beta);
  if (rt > 0 && d < c - rt) return -1;                                             // above the cap
  if (rt > 0 && d < c - rt * std::sin(beta)) return std::sqrt(rt * rt - (c - d) * (c - d));  // the cap
  return d * std::tan(beta);
}

// The shell problem ([shell]): what can be checked before the mesh exists (the group names are
// checked against the mesh by the FEM driver, naming the key).
void check_shell(Scenario& s) {
  ShellProblemParams& sp = s.shell;
  if (s.solver_kind != "fem")
    throw err(s, "shell.enabled", "the shell problem runs with the FEM solver: set solver.kind = \"fem\"");
  auto norm = [](const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  if (!sp.rotation_groups.empty()) {
    const double n = norm(sp.rotation_axis);
    if (!(n > 1e-12) || !std::isfinite(n)) throw err(s, "shell.rotation_axis", "must be a nonzero vector");
    for (double& c : sp.rotation_axis) c /= n;
  }
  for (const auto& [key, v] : {std::pair{"shell.displacement", sp.displacement}, {"shell.point_force", sp.point_force},
                               {"shell.edge_force", sp.edge_force}, {"shell.body_force", sp.body_force}})
    if (!std::isfinite(norm(v))) throw err(s, key, "components must be finite");
  if (!std::isfinite(sp.edge_moment)) throw err(s, "shell.edge_moment", "must be finite");
  // [[shell.support]] and [[shell.load]]: each value of the shape its kind needs
  bool entry_loaded = false;
  auto entry_err = [&](const ShellEntry& e, const std::string& key, const std::string& why) {
    return SpecError(s.source_file, key == "value" && e.value_line ? e.value_line : e.line, e.name + "." + key, why);
  };
  auto shape = [&](const ShellEntry& e, std::size_t n, const char* what) {
    if (e.value.size() != n)
      throw entry_err(e, "value",
                      e.value.empty() ? fmt::format("a {} needs {}", e.kind, what)
                                      : fmt::format("a {} takes {}, got {} number{}", e.kind, what, e.value.size(),
                                                    e.value.size() == 1 ? "" : "s"));
    for (double v : e.value)
      if (!std::isfinite(v)) throw entry_err(e, "value", "must be finite");
  };
  for (ShellEntry& e : sp.supports) {
    if (e.kind == "displacement") {
      shape(e, 3, "3 numbers (the displacement at lambda = 1)");
      entry_loaded = entry_loaded || norm({e.value[0], e.value[1], e.value[2]}) > 0;
    } else if (e.kind == "rotation") {
      shape(e, 1, "one number (the angle at lambda = 1, degrees)");
      const double n = norm(e.axis);
      if (!(n > 1e-12) || !std::isfinite(n)) throw entry_err(e, "axis", "must be a nonzero vector");
      for (double& c : e.axis) c /= n;
      entry_loaded = entry_loaded || e.value[0] != 0;
    } else if (!e.value.empty()) {
      throw entry_err(e, "value", fmt::format("a {} support takes no value", e.kind));
    }
    if (e.kind == "fix" && e.components.empty())
      throw entry_err(e, "components", "a fix support lists the components it holds, e.g. [\"x\", \"z\"]");
    if (e.kind != "fix" && e.kind != "displacement" && !e.components.empty())
      throw entry_err(e, "components", fmt::format("a {} support takes no components", e.kind));
    if (e.group.empty()) throw entry_err(e, "group", "names no node group");
  }
  for (ShellEntry& e : sp.loads) {
    const bool vector_load = e.kind == "point_force" || e.kind == "edge_force" || e.kind == "body_force";
    if (vector_load)
      shape(e, 3, "3 numbers (a vector)");
    else
      shape(e, 1, "one number");
    if (e.group.empty()) {
      if (e.kind == "pressure" || e.kind == "body_force")
        e.group = "all";
      else
        throw entry_err(e, "group", fmt::format("a {} needs the node group it acts on", e.kind));
    }
    for (double v : e.value) entry_loaded = entry_loaded || v != 0;
  }
  const bool loaded = entry_loaded || norm(sp.point_force) > 0 || norm(sp.edge_force) > 0 || norm(sp.body_force) > 0 ||
                      sp.pressure != 0 || (!sp.displacement_groups.empty() && norm(sp.displacement) > 0) ||
                      (!sp.rotation_groups.empty() && sp.rotation_angle_deg != 0) ||
                      sp.edge_moment != 0;
  if (!loaded)
    throw err(s, "shell.enabled",
              "the shell problem has no load: set a force, pressure, body force or edge moment, or a prescribed "
              "displacement or rotation of some groups");
  if (norm(sp.point_force) > 0 && sp.point_force_groups.empty())
    throw err(s, "shell.point_force", "is set but shell.point_force_groups names no group to carry it");
  if (norm(sp.edge_force) > 0 && sp.edge_force_groups.empty())
    throw err(s, "shell.edge_force", "is set but shell.edge_force_groups names no group to carry it");
  if (sp.edge_moment != 0 && sp.edge_moment_groups.empty())
    throw err(s, "shell.edge_moment", "is set but shell.edge_moment_groups names no group to carry it");
  // the rectangle's node groups are known now (a mesh file's are checked once it is read)
  if (s.sheet.mesh_file.empty()) {
    const std::vector<std::string> known = {"all", "x0", "x1", "y0", "y1", "notch"};
    for (const auto& [key, list] :
         std::vector<std::pair<const char*, const std::vector<std::string>*>>{
             {"shell.pinned", &sp.pinned},
             {"shell.clamped", &sp.clamped},
             {"shell.symmetry_x", &sp.symmetry_x},
             {"shell.symmetry_y", &sp.symmetry_y},
             {"shell.symmetry_z", &sp.symmetry_z},
             {"shell.fix_x", &sp.fix_x},
             {"shell.fix_y", &sp.fix_y},
             {"shell.fix_z", &sp.fix_z},
             {"shell.displacement_groups", &sp.displacement_groups},
             {"shell.rotation_groups", &sp.rotation_groups},
             {"shell.point_force_groups", &sp.point_force_groups},
             {"shell.edge_force_groups", &sp.edge_force_groups},
             {"shell.edge_moment_groups", &sp.edge_moment_groups}})
      for (const std::string& g : *list)
        if (std::find(known.begin(), known.end(), g) == known.end())
          throw err(s, key,
                    fmt::format("the rectangle has no node group '{}' (it has: all, x0, x1, y0, y1, notch; a "
                                "sheet.mesh_file adds its physical groups)",
                                g));
    for (const auto* entries : {&sp.supports, &sp.loads})
      for (const ShellEntry& e : *entries)
        if (std::find(known.begin(), known.end(), e.group) == known.end())
          throw entry_err(e, "group",
                          fmt::format("the rectangle has no node group '{}' (it has: all, x0, x1, y0, y1, notch; a "
                                      "sheet.mesh_file adds its physical groups)",
                                      e.group));
  }
  if (s.substrate.enabled) throw err(s, "substrate.enabled", "the shell problem has no substrate");
}

void check_physics(Scenario& s) {
  const SheetParams& sh = s.sheet;
  if (sh.notch_length >= sh.length)
    throw err(s, "sheet.notch_length",
              fmt::format("notch length {} is not shorter than the sheet length {}", sh.notch_length, sh.length));
  if (sh.notch_width >= sh.width)
    throw err(s, "sheet.notch_width",
              fmt::format("notch width {} is not narrower than the sheet width {}", sh.notch_width, sh.width));
  if (std::abs(sh.notch_y) + 0.5 * sh.notch_width >= 0.5 * sh.width)
    throw err(s, "sheet.notch_y",
              fmt::format("the notch (centre y = {}, width {}) reaches past the sheet edge |y| = {}",
                          sh.notch_y, sh.notch_width, 0.5 * sh.width));
  if (sh.notch_width > 0 && sh.notch_length == 0)
    throw err(s, "sheet.notch_length", "a notch of nonzero width needs a nonzero length");

  if (s.shell.enabled) {
    check_shell(s);
    return;
  }
  ToolParams& t = s.tool;
  const double dn = std::sqrt(t.direction[0] * t.direction[0] + t.direction[1] * t.direction[1] +
                              t.direction[2] * t.direction[2]);
  if (!(dn > 1e-12) || !std::isfinite(dn)) throw err(s, "tool.direction", "must be a nonzero vector");
  for (double& c : t.direction) c /= dn;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(t.start[static_cast<std::size_t>(i)])) throw err(s, "tool.start", "components must be finite");

  // The tool must meet the sheet somewhere along its path ...
  const int n = 2000;
  bool meets = false;
  for (int i = 0; i <= n && !meets; ++i) {
    const double sp = t.travel * i / n;
    const double x = t.start[0] + t.direction[0] * sp, y = t.start[1] + t.direction[1] * sp,
                 z = t.start[2] + t.direction[2] * sp;
    const double r = footprint_radius(t, z, sh.thickness);
    if (r > 0 && distance_to_material(sh, x, y) < r) meets = true;
  }
  if (!meets)
    throw err(s, "tool.start",
              fmt::format("the {} never meets the sheet along its path (start [{}, {}, {}], direction "
                          "[{:.3g}, {:.3g}, {:.3g}], travel {})",
                          t.shape, t.start[0], t.start[1], t.start[2], t.direction[0], t.direction[1],
                          t.direction[2], t.travel));
  // ... and must not start buried in it (an in-plane tool may touch the notch faces).
  if (t.shape == "cylinder") {
    const double r0 = footprint_radius(t, t.start[2], sh.thickness);
    // depth of overlap: sample the footprint disk's boundary and centre
    double worst = 0;
    for (int k = 0; k < 64 && r0 > 0; ++k) {
      for (double f : {0.25, 0.5, 0.75, 0.98}) {
        const double a = 2 * M_PI * k / 64;
        const double px = t.start[0] + f * r0 * std::cos(a), py = t.start[1] + f * r0 * std::sin(a);
        if (distance_to_material(sh, px, py) == 0 && px > 0 && px < sh.length &&
            std::abs(py) < 0.5 * sh.width)
          worst = std::max(worst, (1 - f) * r0);
      }
    }
    if (worst > sh.thickness)
      throw err(s, "tool.start",
                fmt::format("the cylinder starts overlapping the sheet material by about {:.3g}; start it "
                            "in the notch or outside the sheet",
                            worst));
  }

  // Sizes that a run could not reach on any machine are input errors, caught before anything
  // is allocated or written.
  const double sites = s.sheet.length * s.sheet.width / (sh.thickness * sh.thickness);
  if (sites > 2e7)
    throw err(s, "sheet.length",
              fmt::format("the sheet ({} x {}) would need about {:.3g} lattice sites of area h^2 (h = {}); at most "
                          "2e7 are accepted (about 2 KB each)",
                          s.sheet.length, s.sheet.width, sites, sh.thickness));
  if (sh.length < 4 * sh.thickness || sh.width < 4 * sh.thickness)
    throw err(s, "sheet.width", fmt::format("the sheet must be at least 4h long and wide (h = {})", sh.thickness));
  const double c = std::sqrt(s.material.E / s.material.density);
  if (t.speed > 0.5 * c)
    throw err(s, "tool.speed",
              fmt::format("tool speed {} is not below half the wave speed c = sqrt(E/rho) = {:.4g}", t.speed, c));
  // time step of the lattice ~ 0.1-0.2 h/c: estimate the number of steps
  const double steps = t.travel / t.speed / (0.1 * sh.thickness / c);
  if (steps > 1e10)
    throw err(s, "tool.speed",
              fmt::format("the tool would need about {:.3g} time steps to travel {} at speed {}; at most 1e10 are "
                          "accepted",
                          steps, t.travel, t.speed));
  if (s.output.history_interval < 1e-6 * t.travel)
    throw err(s, "output.history_interval",
              fmt::format("history interval {} would write more than 1e6 rows over a travel of {}",
                          s.output.history_interval, t.travel));
  if (s.output.checkpoint_interval > 0 && s.output.checkpoint_interval < 1e-3 * t.travel)
    throw err(s, "output.checkpoint_interval",
              fmt::format("checkpoint interval {} would write more than 1000 checkpoints over a travel of {} (0: "
                          "none by travel)",
                          s.output.checkpoint_interval, t.travel));
  if (s.output.frame_interval < 1e-4 * t.travel)
    throw err(s, "output.frame_interval",
              fmt::format("frame interval {} would write more than 10 000 frames over a travel of {}",
                          s.output.frame_interval, t.travel));

  if (s.substrate.enabled && s.substrate.height > -0.5 * sh.thickness + 1e-12)
    throw err(s, "substrate.height",
              fmt::format("the substrate surface z = {} cuts through the sheet (mid-plane z = 0, "
                          "thickness {}): it must be below -thickness/2",
                          s.substrate.height, sh.thickness));
  if (s.output.frame_interval < s.output.history_interval)
    throw err(s, "output.frame_interval",
              fmt::format("frame interval {} is shorter than the history interval {}",
                          s.output.frame_interval, s.output.history_interval));
}

}  // namespace

KeyDef Nums(std::string path, std::string doc) {
  KeyDef k;
  k.path = std::move(path);
  k.type = ValueType::Numbers;
  k.def = std::vector<double>{};
  k.dim = Dim::None;
  k.doc = std::move(doc);
  return k;
}

// [[shell.support]] and [[shell.load]]: one entry per support or load, each naming its group and
// its own value (docs/scenario.md).
std::vector<TableArrayDef> make_arrays() {
  TableArrayDef sup;
  sup.path = "shell.support";
  sup.doc =
      "One support of the shell problem per entry, on a node group (all, the rectangle's edges x0, x1, y0, y1 "
      "and notch, or the physical points, curves and surfaces of sheet.mesh_file), several of one kind "
      "allowed. Kinds: pinned (held at the reference position), clamped (pinned, rotation about its "
      "boundary edges held), symmetry_x / symmetry_y / symmetry_z (on a symmetry plane normal to that "
      "axis), fix (the components listed in `components` held), displacement (moved by lambda x `value`, "
      "3 numbers [length]; the components listed in `components`, all by default), rotation (boundary "
      "edges clamped to a normal turned by lambda x `value` [deg], one number, about `axis`). Entries add "
      "to the single-group keys above.";
  sup.members = {
      E("kind", "pinned",
        {"pinned", "clamped", "symmetry_x", "symmetry_y", "symmetry_z", "fix", "displacement", "rotation"},
        "what the support holds"),
      S("group", "", "node group it acts on"),
      Nums("value", "displacement: 3 numbers [length]; rotation: the angle at lambda = 1 [deg]; other kinds: none"),
      V3("axis", {0, 1, 0}, Dim::None, "rotation: the axis of the edge rotation (normalised)"),
      L("components", {}, {"x", "y", "z"}, "fix: the components held (required); displacement: those prescribed (all when empty)"),
  };
  sup.required = {"kind", "group"};
  TableArrayDef load;
  load.path = "shell.load";
  load.doc =
      "One dead load of the shell problem per entry, scaled by the load factor lambda, several of one kind "
      "allowed (e.g. the two opposite forces of a pinched hemisphere). Kinds and their `value`: point_force "
      "(3 numbers [force], the group's total, shared equally by its nodes), edge_force (3 numbers [force/"
      "length] on the group's boundary edges), edge_moment (one number [moment/length = force] about each "
      "boundary edge of the group, positive curling it towards the face normal), pressure (one number "
      "[stress] along the reference normal of the faces with all three nodes in the group; default group "
      "all), body_force (3 numbers [force/volume] on those faces). Entries add to the single-group keys above.";
  load.members = {
      E("kind", "point_force", {"point_force", "edge_force", "edge_moment", "pressure", "body_force"},
        "what the load is"),
      S("group", "", "node group it acts on (pressure and body_force: all when empty)"),
      Nums("value", "the load at lambda = 1: 3 numbers for point_force, edge_force, body_force; 1 for edge_moment and pressure"),
  };
  load.required = {"kind", "value"};
  return {sup, load};
}

const Spec& scenario_spec() {
  static const Spec spec(make_keys(), make_arrays());
  return spec;
}

Scenario parse_scenario(const std::string& text, const std::string& file,
                        const std::vector<std::string>& overrides) {
  Scenario s;
  s.source_file = file;
  s.name = std::filesystem::path(file).stem().string();
  s.resolved = scenario_spec().resolve(text, file, overrides);
  const Resolved& r = s.resolved;

  s.si_units = r.get_string("units.system") == "SI";
  s.sheet.length = r.get_double("sheet.length");
  s.sheet.width = r.get_double("sheet.width");
  s.sheet.thickness = r.get_double("sheet.thickness");
  s.sheet.notch_length = r.get_double("sheet.notch_length");
  s.sheet.notch_width = r.get_double("sheet.notch_width");
  s.sheet.notch_y = r.get_double("sheet.notch_y");
  s.sheet.clamped = r.get_list("sheet.clamped");
  s.sheet.seed = static_cast<std::uint64_t>(r.get_int("sheet.seed"));
  s.sheet.min_spacing = r.get_double("sheet.min_spacing");
  s.sheet.imperfection = r.get_double("sheet.imperfection");
  s.sheet.mesh_file = r.get_string("sheet.mesh_file");
  if (!s.sheet.mesh_file.empty()) {
    namespace fs = std::filesystem;
    fs::path p(s.sheet.mesh_file);
    if (p.is_relative()) p = fs::path(file).parent_path() / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      throw err(s, "sheet.mesh_file", fmt::format("mesh file '{}' does not exist", p.string()));
    std::ifstream probe(p);
    if (!probe) throw err(s, "sheet.mesh_file", fmt::format("mesh file '{}' is not readable", p.string()));
    const std::string ext = p.extension().string();
    if (ext != ".geo" && ext != ".msh")
      throw err(s, "sheet.mesh_file", fmt::format("'{}' is neither a .geo nor a .msh file", p.string()));
    s.sheet.mesh_file = fs::absolute(p).lexically_normal().string();
    s.resolved.values["sheet.mesh_file"] = s.sheet.mesh_file;  // the resolved file works from any directory
  }

  s.material.E = r.get_double("material.E");
  s.material.nu = r.get_double("material.nu");
  s.material.density = r.get_double("material.density");
  s.material.yield_strain = r.get_double("material.yield_strain");
  s.material.fracture_strain = r.get_double("material.fracture_strain");

  s.tool.shape = r.get_string("tool.shape");
  s.tool.diameter = r.get_double("tool.diameter");
  s.tool.blade_width = r.get_double("tool.blade_width");
  s.tool.blade_thickness = r.get_double("tool.blade_thickness");
  s.tool.tilt_deg = r.get_double("tool.tilt");
  s.tool.half_angle_deg = r.get_double("tool.half_angle");
  s.tool.tip_radius = r.get_double("tool.tip_radius");
  s.tool.height = r.get_double("tool.height");
  const auto& st = r.get_vec("tool.start");
  const auto& dir = r.get_vec("tool.direction");
  for (std::size_t i = 0; i < 3; ++i) {
    s.tool.start[i] = st[i];
    s.tool.direction[i] = dir[i];
  }
  s.tool.speed = r.get_double("tool.speed");
  s.tool.travel = r.get_double("tool.travel");
  s.tool.friction = r.get_double("tool.friction");
  s.tool.stiffness = r.get_double("tool.stiffness");

  s.substrate.enabled = r.get_bool("substrate.enabled");
  s.substrate.height = r.get_double("substrate.height");
  s.substrate.stiffness = r.get_double("substrate.stiffness");
  s.substrate.friction = r.get_double("substrate.friction");

  s.solver_kind = r.get_string("solver.kind");
  for (const std::string& c : r.get_list("sheet.cuts")) {
    std::array<double, 4> x{};
    if (!finite_numbers(c, x))
      throw err(s, "sheet.cuts", fmt::format("cut '{}' is not four finite numbers \"x0, y0, x1, y1\"", c));
    if (x[0] == x[2] && x[1] == x[3]) throw err(s, "sheet.cuts", fmt::format("cut '{}' has no length", c));
    s.sheet.cuts.push_back(x);
  }
  if (!s.sheet.cuts.empty() && s.solver_kind != "lattice")
    throw err(s, "sheet.cuts", "cuts are made by the lattice solver only (solver.kind = \"lattice\")");
  s.lattice.dt_factor = r.get_double("solver.lattice.dt_factor");
  s.lattice.damping = r.get_double("solver.lattice.damping");
  s.lattice.bond_damping = r.get_double("solver.lattice.bond_damping");
  s.lattice.repulsion_stiffness = r.get_double("solver.lattice.repulsion_stiffness");
  s.lattice.skin = r.get_double("solver.lattice.skin");
  s.lattice.contact_radius = r.get_double("solver.lattice.contact_radius");
  s.lattice.plastic_transverse_shear = r.get_bool("solver.lattice.plastic_transverse_shear");
  s.lattice.bond_kernel = r.get_string("solver.lattice.bond_kernel");
  s.fem.mesh_size = r.get_double("solver.fem.mesh_size");
  s.fem.band_size = r.get_double("solver.fem.band_size");
  s.fem.band_halfwidth = r.get_double("solver.fem.band_halfwidth");
  s.fem.mesh_jitter = r.get_double("solver.fem.mesh_jitter");
  s.fem.band_mesh = r.get_string("solver.fem.band_mesh");
  if (s.fem.band_mesh == "random" && !s.sheet.mesh_file.empty())
    throw err(s, "solver.fem.band_mesh",
              "a random band is placed in the generated sheet; sheet.mesh_file brings its own nodes");
  if (s.fem.band_mesh == "random" && !(s.fem.band_size < s.fem.mesh_size))
    throw err(s, "solver.fem.band_mesh",
              fmt::format("a random band needs a band: solver.fem.band_size ({}) must be below solver.fem.mesh_size ({})",
                          s.fem.band_size, s.fem.mesh_size));
  s.fem.layers = r.get_int("solver.fem.layers");
  s.fem.petsc_options = r.get_string("solver.fem.petsc_options");
  s.fem.linear_solver = r.get_string("solver.fem.linear_solver");
  s.fem.quadrature = r.get_string("solver.fem.quadrature");
  s.fem.bending = r.get_string("solver.fem.bending");
  s.fem.step = r.get_double("solver.fem.step");
  s.fem.step_near_failure = r.get_double("solver.fem.step_near_failure");
  s.fem.min_step = r.get_double("solver.fem.min_step");
  s.fem.regularisation = r.get_double("solver.fem.regularisation");
  s.fem.failure_regularisation = r.get_string("solver.fem.failure_regularisation");
  s.fem.failure_strain_scale = r.get_double("solver.fem.failure_strain_scale");
  s.fem.failure_calibration = r.get_string("solver.fem.failure_calibration");
  s.fem.max_deletion_passes = r.get_int("solver.fem.max_deletion_passes");
  s.fem.deletions_per_pass = r.get_int("solver.fem.deletions_per_pass");
  s.fem.dynamic = r.get_bool("solver.fem.dynamic");
  s.fem.self_contact = r.get_bool("solver.fem.self_contact");
  s.fem.contact_lookahead = r.get_bool("solver.fem.contact_lookahead");
  s.fem.damping = r.get_double("solver.fem.damping");
  s.fem.integrator = r.get_string("solver.fem.integrator");
  s.fem.after_deletion = r.get_string("solver.fem.after_deletion");
  s.fem.contact_scale = r.get_double("solver.fem.contact_scale");

  {
    ShellProblemParams& sp = s.shell;
    sp.enabled = r.get_bool("shell.enabled");
    for (const std::string which : {"shell.support", "shell.load"}) {
      const auto& entries = r.arrays.at(which);
      for (std::size_t i = 0; i < entries.size(); ++i) {
        const Resolved& e = entries[i];
        ShellEntry x;
        x.name = fmt::format("{}[{}]", which, i + 1);
        x.line = r.array_lines.at(which)[i];
        x.kind = e.get_string("kind");
        x.group = e.get_string("group");
        x.value = e.get_vec("value");
        x.value_line = e.line("value");
        if (which == "shell.support") {
          const auto& a = e.get_vec("axis");
          x.axis = {a[0], a[1], a[2]};
          x.components = e.get_list("components");
          sp.supports.push_back(std::move(x));
        } else {
          sp.loads.push_back(std::move(x));
        }
      }
    }
    sp.steps = r.get_int("shell.steps");
    sp.pinned = r.get_list("shell.pinned");
    sp.clamped = r.get_list("shell.clamped");
    sp.symmetry_x = r.get_list("shell.symmetry_x");
    sp.symmetry_y = r.get_list("shell.symmetry_y");
    sp.symmetry_z = r.get_list("shell.symmetry_z");
    sp.fix_x = r.get_list("shell.fix_x");
    sp.fix_y = r.get_list("shell.fix_y");
    sp.fix_z = r.get_list("shell.fix_z");
    sp.displacement_groups = r.get_list("shell.displacement_groups");
    sp.rotation_groups = r.get_list("shell.rotation_groups");
    sp.point_force_groups = r.get_list("shell.point_force_groups");
    sp.edge_force_groups = r.get_list("shell.edge_force_groups");
    sp.edge_moment_groups = r.get_list("shell.edge_moment_groups");
    sp.edge_moment = r.get_double("shell.edge_moment");
    auto vec3 = [&](const char* key) {
      const std::vector<double>& v = r.get_vec(key);
      return std::array<double, 3>{v[0], v[1], v[2]};
    };
    sp.displacement = vec3("shell.displacement");
    sp.rotation_axis = vec3("shell.rotation_axis");
    sp.point_force = vec3("shell.point_force");
    sp.edge_force = vec3("shell.edge_force");
    sp.body_force = vec3("shell.body_force");
    sp.rotation_angle_deg = r.get_double("shell.rotation_angle");
    sp.pressure = r.get_double("shell.pressure");
    for (const std::string& p : r.get_list("shell.probes")) {
      std::array<double, 3> x{};
      if (!finite_numbers(p, x))
        throw err(s, "shell.probes", fmt::format("probe '{}' is not three finite numbers \"x, y, z\"", p));
      sp.probes.push_back(x);
    }
  }

  // solver.fem.band_mesh = auto: a random band for a tearing run on a generated sheet with a band
  // (each seed its own element rows, as each lattice seed its own sites), gmsh's frontal band
  // otherwise (a shell problem, a user's mesh, no band)
  // (scenario.resolved.toml records the choice, so that a resumed run keeps it)
  if (s.fem.band_mesh == "auto") {
    s.fem.band_mesh =
        !s.shell.enabled && s.sheet.mesh_file.empty() && s.fem.band_size < s.fem.mesh_size ? "random" : "frontal";
    s.resolved.values["solver.fem.band_mesh"] = s.fem.band_mesh;
  }

  s.output.directory = r.get_string("output.directory");
  if (s.output.directory.empty()) s.output.directory = "out/" + s.name;
  s.output.frame_interval = r.get_double("output.frame_interval");
  s.output.history_interval = r.get_double("output.history_interval");
  s.output.checkpoint_interval = r.get_double("output.checkpoint_interval");
  s.output.checkpoint_minutes = r.get_double("output.checkpoint_minutes");
  s.output.fields = r.get_list("output.fields");

  check_physics(s);
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SpecError(path, 0, "", "scenario file does not exist");
  if (fs::is_directory(path, ec)) throw SpecError(path, 0, "", "is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, 0, "", "scenario file is not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, overrides);
}

std::string units_banner(const Scenario& s) {
  return s.si_units ? "units: SI (m, Pa, kg/m^3, s)"
                    : "units: non-dimensional (h = 1, E = 1, rho = 1; time in h/c, c = sqrt(E/rho))";
}

std::string resolved_toml(const Scenario& s) {
  std::string header = fmt::format(
      "# tearlab resolved scenario: every key with its value; (default) marks keys not set by the user.\n"
      "# source: {}\n# {}\n",
      s.source_file, units_banner(s));
  return scenario_spec().to_toml(s.resolved, s.si_units, header);
}

std::string scenario_markdown() {
  return scenario_spec().to_markdown(
      "Scenario file reference",
      "A scenario is a TOML file describing one tearing experiment. Every key is optional and has the "
      "default shown; unknown keys are errors. Generated by `tearlab spec --markdown` from the spec in "
      "`io/scenario.cpp`; do not edit by hand.\n\n"
      "Units: with `units.system = \"nondimensional\"` (the default) lengths are in sheet thicknesses h, "
      "stresses in E, densities in rho and times in h/c with c = sqrt(E/rho). With `\"SI\"` every value is "
      "read in SI units. Angles are in degrees.\n\n"
      "Coordinates: the sheet lies in z = 0 with x in [0, length] along the tool path and y in "
      "[-width/2, width/2]; the notch is cut in from the edge x = 0.\n\n"
      "Any key can be overridden from the command line: `--set section.key=value` (TOML syntax for the "
      "value; bare words are strings).");
}

}  // namespace tearlab::io
