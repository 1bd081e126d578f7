#pragma once
// A tearing experiment as plain data: the scenario.
//
// Read from a TOML file (see docs/scenario.md, generated from the spec in
// scenario.cpp by `tearlab spec`), checked key by key against the spec and then as a
// whole for physical sense (thickness > 0, a notch shorter than the sheet, a tool
// whose path meets the sheet, ...). Each solver takes a Scenario and nothing else.
//
// Coordinates: the sheet lies in z = 0, x in [0, length] along the tool path,
// y in [-width/2, width/2]; the notch is cut in from the short edge x = 0, centred
// at y = notch_y. Edge names: "x0" (x = 0), "x1" (x = length), "y0" (y = -width/2),
// "y1" (y = +width/2).
//
// Units: non-dimensional by default (lengths in h, stresses in E, densities in rho,
// times in h/c with c = sqrt(E/rho)); with units.system = "SI" every value is read
// in SI units (m, Pa, kg/m^3, s) and outputs say so in their headers.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/spec.hpp"

namespace tearlab::io {

struct SheetParams {
  double length = 0, width = 0, thickness = 0;  // [h]
  double notch_length = 0, notch_width = 0, notch_y = 0;
  std::vector<std::string> clamped;  // edge names
  std::uint64_t seed = 1;
  double min_spacing = 0.7;          // [h] minimum site distance of the random lattice
  double imperfection = 0.02;        // [h] random out-of-plane offset amplitude of the lattice
  std::string mesh_file;             // optional user sheet (.geo/.msh), absolute path
  std::vector<std::array<double, 4>> cuts;  // sheet.cuts: segments x0, y0, x1, y1 cut at t = 0 (lattice)
};

struct MaterialParams {
  double E = 1, nu = 0.3, density = 1;
  double yield_strain = 0;     // sigma_y / E; +inf: elastic until fracture
  double fracture_strain = 0;  // gamma_s
};

struct ToolParams {
  std::string shape;  // cylinder | blade | cone
  double diameter = 0;                         // cylinder D
  double blade_width = 0, blade_thickness = 0, tilt_deg = 0;  // blade
  double half_angle_deg = 0;                   // cone
  double tip_radius = 0;                       // cone: rounded tip (0: sharp)
  double height = 0;                           // tool extent along its axis
  std::array<double, 3> start{}, direction{};  // direction is normalised
  double speed = 0, travel = 0, friction = 0, stiffness = 0;
};

struct SubstrateParams {
  bool enabled = false;
  double height = 0, stiffness = 0, friction = 0;
};

/// A shell problem without a tool ([shell], shell.enabled; FEM only): supports and loads on node
/// groups, ramped by the load factor lambda from 0 to 1 over `steps` load steps; probes.
/// Node groups: "all", the edges x0, x1, y0, y1 (and "notch") of the rectangle, or the physical
/// curves of sheet.mesh_file by name.
/// One entry of [[shell.support]] or [[shell.load]] (plain data; checked by check_shell).
/// `value`: the numbers given (shape by kind: 3 for a vector, 1 for a scalar, none for a support that
/// holds only); `axis` and `components`: supports only. `name` ("shell.load[2]") and the lines name
/// the entry in messages.
struct ShellEntry {
  std::string name, kind, group;
  std::vector<double> value;
  std::array<double, 3> axis{0, 1, 0};
  std::vector<std::string> components;
  int line = 0, value_line = 0;
};

struct ShellProblemParams {
  bool enabled = false;
  std::int64_t steps = 10;
  std::vector<std::string> pinned, clamped, symmetry_x, symmetry_y, symmetry_z, fix_x, fix_y, fix_z;
  std::vector<std::string> displacement_groups, rotation_groups, point_force_groups, edge_force_groups;
  std::vector<std::string> edge_moment_groups;
  std::array<double, 3> displacement{}, rotation_axis{0, 1, 0}, point_force{}, edge_force{}, body_force{};
  double rotation_angle_deg = 0, pressure = 0;
  double edge_moment = 0;  ///< moment per unit edge length about each edge [force]
  std::vector<std::array<double, 3>> probes;  ///< reference positions
  std::vector<ShellEntry> supports, loads;     ///< [[shell.support]], [[shell.load]]
};

struct LatticeSolverParams {
  double dt_factor = 0, damping = 0, bond_damping = 0, repulsion_stiffness = 0, skin = 0;
  double contact_radius = 0;
  bool plastic_transverse_shear = false;  // else only in-plane sway yields (lattice/beam_bond.hpp)
  std::string bond_kernel = "vector";     // vector | scalar (lattice/bond_block.hpp)
};

struct FemSolverParams {
  double mesh_size = 0, band_size = 0, band_halfwidth = 0;
  double mesh_jitter = 0;  ///< interior nodes moved by up to this fraction of their shortest edge
  std::string band_mesh = "frontal";  ///< frontal | random (meshing/random_band.hpp); the file's "auto" is resolved at parsing
  std::int64_t layers = 5;
  std::string petsc_options;
  std::string linear_solver = "auto";  ///< auto | lu | ilu_gmres (fem/petsc_newton.hpp LinearSolver)
  std::string quadrature = "simpson", failure_regularisation = "crack_band";
  std::string bending = "auto";  ///< auto | shared_gradient | midedge_average | quadratic_patch
  double step = 0.5, min_step = 1e-4, regularisation = 1e-6, contact_scale = 10;
  double step_near_failure = 0.16;  // the largest load step while a face is near failure (fem/scenario_run.cpp)
  double failure_strain_scale = 1;  ///< factor on the failure strain after the crack band rule
  std::string failure_calibration = "lattice";  ///< lattice | none (fem/failure.hpp)
  std::int64_t max_deletion_passes = 30, deletions_per_pass = 8;
  bool dynamic = true;
  bool self_contact = true;                    // repulsion of range h between nodes (fem/self_contact.hpp)
  bool contact_lookahead = true;               // Newton direction with the nodes it takes into a tool (fem/petsc_newton.hpp)
  double damping = 0.01;                       // [c/h], dynamic only
  std::string integrator = "backward_euler";   // newmark | backward_euler
  std::string after_deletion = "continue";     // resolve | continue
};

struct OutputParams {
  std::string directory;           // resolved against the working directory
  double frame_interval = 0;       // [h] of tool travel between VTK frames
  double history_interval = 0;     // [h] of tool travel between history rows
  double checkpoint_interval = 0;  // [h] of tool travel between checkpoints (0: none)
  double checkpoint_minutes = 0;   // wall-clock minutes between checkpoints (0: none)
  std::vector<std::string> fields;
};

struct Scenario {
  std::string source_file;  // path as given
  std::string name;         // file stem
  bool si_units = false;
  SheetParams sheet;
  MaterialParams material;
  ToolParams tool;
  SubstrateParams substrate;
  ShellProblemParams shell;
  std::string solver_kind;  // lattice | fem
  LatticeSolverParams lattice;
  FemSolverParams fem;
  OutputParams output;
  Resolved resolved;  // every key with its value, for echoing and for solver sub-tables
};

/// The declared keys of a scenario file.
const Spec& scenario_spec();

/// Reads, validates and resolves a scenario file. Throws SpecError (one message, naming
/// the file, the line where known, the key and the reason) for any problem, including a
/// missing or unreadable file.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same from text (`file` is used in messages and to resolve relative paths).
Scenario parse_scenario(const std::string& text, const std::string& file,
                        const std::vector<std::string>& overrides = {});

/// The resolved scenario as TOML (scenario.resolved.toml).
std::string resolved_toml(const Scenario& s);

/// docs/scenario.md
std::string scenario_markdown();

/// Header line for every output file: the units system in words.
std::string units_banner(const Scenario& s);

}  // namespace tearlab::io
