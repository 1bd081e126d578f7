#pragma once
// tearlab::validation — the report of `tearlab validate`: the PRL's quantities measured on the
// runs of a Plan (plan.hpp) by each solver, against the paper, with tolerances.
//
// Quantities (paper value, tolerance, measured from):
//   morphology, Fig. 2a/2b/2c (oscillatory / two_crack_tongue / concertina): the label of the
//     cylinder morphology case at D_m with r = inf, 1/4, 1/40; exact match.
//   Fig. 3 (blade) concertina, Fig. 4 (cone, r = 1/20) petals: the label; exact.
//   transition (text and Fig. 2d), over every cylinder case of the solver:
//     "one crack for σ_y/E >= γ_s/2" (D > 10 h, r >= 1/2: label oscillatory),
//     "two cracks below γ_s/2" (D > 10 h, r < 1/2: two_crack_tongue or concertina),
//     "straight for D <= 10 h" (label straight): the fraction of cases that agree; all must.
//   λ–w exponent (Fig. 3d): log-log least squares of the fold wavelength λ against the mean
//     tongue width w̄ over the blade cases (analysis.hpp: λ = force period × tip advance ratio);
//     paper 2/3, tolerance ± 0.15. Needs >= 2 cases with distinct w̄.
//   c_λ = geometric mean of λ / (w̄^{2/3} h^{1/3}) over the blade cases; paper 2.1 ± 0.1,
//     tolerance ± 0.3.
//   w–x exponent (Fig. 3e): log-log fit of the tongue width w(x) pooled over the blade cases
//     (path_metrics.hpp: x from where the two cracks start, w >= tongue_min_width); paper 3/4,
//     tolerance ± 0.15. c_θ = exp(mean(log w − (3/4) log x)) / h^{1/4}; paper 2.4, tolerance ± 0.4.
//   petal count (Fig. 4): the ductile cone's PetalMetrics::count; paper 4, exact.
//   perforation force F/(Γ h) (brittle cone; paper n/cos(π/n) = 5.66 at n = 4), tolerance ± 15 %:
//     F is conjugate to the radius R = (u − u_c) tan α of the tool's intersection with the sheet
//     plane (α = cone half angle, u_c = the tool displacement at first contact: the first row
//     with pushing force P > 1 % of its maximum), so F = P / tan α by the work balance
//     P du = F dR; P = the mean pushing force over the second half of the travel after contact.
//     Γ = 2.26 E h γ_s² (the brittle toughness the project measures by trouser tearing,
//     tests/lattice/test_toughness.cpp, docs/results.md); the value with the run's own
//     Γ = (E_fracture + W_plastic)/(ℓ h) and the crack count n are reported next to it.
//   brittle toughness Γ/(E h) of the brittle cylinder morphology case (paper: Γ/(E h) ~ 1e-1 for
//     γ_s = 0.4); tolerance: within a factor 2 of 0.1.
//   λ/D and A/D of the brittle cylinder case: reported (the paper gives no value: "scale with D").
// A cell reads "not run: <reason>" when the solver refused or failed every case the quantity
// needs; a quantity with some cases missing uses the others and says so.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/plan.hpp"
#include "validation/reference.hpp"
#include "validation/run_record.hpp"

namespace tearlab::validation {

/// Least-squares fit of log y = log c + p log x over the points with x > 0, y > 0, and the
/// prefactor with the exponent fixed: c_fixed = exp(mean(log y − p_fixed log x)).
struct PowerLawFit {
  std::size_t points = 0;
  double exponent = kNaN, prefactor = kNaN, r2 = kNaN;  ///< NaN with < 2 points or equal x
  double prefactor_fixed = kNaN;                        ///< NaN with no point
};
PowerLawFit power_law_fit(const std::vector<double>& x, const std::vector<double>& y, double fixed_exponent);

/// The brittle perforation force (rules above) from a cone run's history.
struct PerforationForce {
  double contact_displacement = kNaN;  ///< u_c [h]
  double mean_push = kNaN;             ///< P [E h^2]
  double radial_force = kNaN;          ///< F = P / tan α [E h^2]
};
PerforationForce perforation_force(const History& history, const Setup& setup, double half_angle_deg);

/// One case run by one solver, as the harness saw it.
struct SolverOutcome {
  enum class Status { ok, not_run, failed };
  std::string solver;
  Status status = Status::not_run;
  std::string reason;                 ///< why not run / failed
  std::optional<RunRecord> run;       ///< the analysed run (status ok)
  double wall_s = kNaN;               ///< wall time of the run (summary.json)
  bool reused = false;                ///< a finished run of an earlier validate was reused
  bool has_reference = false;         ///< a golden file exists for (case, solver)
  std::filesystem::path reference_file;
  ReferenceCheck reference;           ///< when has_reference and status ok
};

struct CaseOutcome {
  CaseSpec spec;
  std::vector<SolverOutcome> solvers;  ///< in the order of ValidationReport::solvers
};

/// One row of the summary table.
struct TableCell {
  std::string text;     ///< the measured value, or "not run: ..."
  std::string verdict;  ///< "yes", "no", "n/a" (no tolerance), "not run", "failed"
  std::string miss;     ///< for "no": by how much, in words
};
struct TableRow {
  std::string quantity, paper, tolerance;
  std::vector<TableCell> cells;  ///< per solver
};

/// One solver's runs of a case on several sheet seeds (the case and its copies <id>_seed<k>).
struct SolverEnsemble {
  std::string solver;
  std::vector<int> seeds;                  ///< the seeds whose run finished, ascending
  std::vector<std::string> cases;          ///< the case id of each of those seeds
  std::vector<std::string> labels;         ///< morphology label per seed
  std::vector<double> mean_force, peak_force, dissipated;  ///< per seed [E h^2, E h^2, E h^3]
  std::vector<double> path_pairs;          ///< mean path distance [h] of every pair of seeds i < j
};

/// A case of the plan run on several seeds (--seeds N >= 2), each solver against itself and the
/// lattice against the FEM: the spread of one solver from seed to seed is the floor below which a
/// distance between the two solvers says nothing (docs/validation.md, "Seed to seed").
///  - within a solver: the mean path distance (comparison.hpp) of each pair of its seeds;
///  - across: the mean path distance of the lattice's run on seed i and the FEM's on seed j, for
///    every i and j (the two solvers' seeds share no randomness: the lattice's draws the sites,
///    the FEM's the out-of-plane imperfection, so seed i of one is not paired with seed i of the
///    other); empty unless the report has both solvers.
struct SeedEnsemble {
  std::string case_id;                     ///< the seed-1 case
  std::vector<SolverEnsemble> solvers;     ///< in the order of ValidationReport::solvers
  std::vector<double> cross_pairs;         ///< lattice seed i against FEM seed j [h]
};

struct ValidationReport {
  Plan plan;
  std::vector<std::string> solvers;
  std::vector<CaseOutcome> cases;
  std::vector<TableRow> table;
  nlohmann::json derived;  ///< fits and per-solver derived numbers (report.json "derived")
  std::vector<SeedEnsemble> ensembles;  ///< the cases with >= 2 seeds (plan.seeds >= 2)
};

/// Build the table and the derived numbers from the outcomes (rules above).
ValidationReport build_report(const Plan& plan, const std::vector<std::string>& solvers, std::vector<CaseOutcome> cases);

/// report.json: plan, cases (status, reason, directory, metrics summary), table, derived,
/// ensembles (when the plan has several seeds).
nlohmann::json report_json(const ValidationReport& r);

/// The role of a case's rendered last frame in report_markdown's `figures`: "render/CASE/SOLVER".
std::string render_role(const std::string& case_id, const std::string& solver);

/// report.md. `figures`: file names (relative to the report) that exist, keyed by role
/// ("morphologies", "forces", "phase_diagram", "concertina_lambda_w", "concertina_w_x",
/// "perforation", "seed_ensembles", and render_role(case, solver) for the pictures of `tearlab render`, shown in a
/// table of the cases beside the crack-path figure); `header`: lines placed under the title
/// (command, date, wall time).
std::string report_markdown(const ValidationReport& r, const std::vector<std::pair<std::string, std::string>>& figures,
                            const std::vector<std::string>& header);

/// table.csv: quantity, paper, tolerance, then value and verdict per solver (text CSV, quoted).
std::string table_csv(const ValidationReport& r);

}  // namespace tearlab::validation
