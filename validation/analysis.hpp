#pragma once
// tearlab::validation — all metrics of one run, from its output directory (crack_path.csv and
// history.csv, formats in README.md "Outputs") and its geometry (Setup), as a struct, as JSON
// and as a flat one-row CSV.
//
// Pipeline (analyse()):
//   1. options = resolve(options, setup, travel = largest tool displacement in history.csv).
//   2. Perforation if |d_z| >= petal_axis_cos (d = unit tool direction): petal_metrics around the
//      tool start (x, y); crack length ℓ = Σ petal tip radii (the PRL's U_c = n Γ h R_c).
//      Otherwise (lateral cutting): extract_crack_fronts, main_path, oscillation_metrics on the
//      main path, tongue_metrics on all cracks, tip_lead on the broken bonds; ℓ = Σ Crack::length
//      over all cracks.
//   3. force_metrics and toughness(ℓ) from history.csv; classify().
//   4. Concertina numbers (lateral runs with a valid tongue and a force period):
//        fold period λ_u = force period [h of tool travel];
//        tip advance ratio r = d s_tip / d u: least-squares slope of the crack tip position
//          s_tip(u) = max s of the kept clusters' broken bonds with tool displacement <= u,
//          over the bonds broken at u >= force_transient (1 when the tip keeps pace with the tool);
//        fold wavelength in the sheet λ = λ_u r (crack advance per force cycle; λ_u if r is NaN);
//        c_λ = λ / (w̄^{2/3} h^{1/3}) with w̄ = the tongue's mean width: a one-number estimate
//          to compare with the PRL's c_λ = 2.1 ± 0.1 (a λ(w) fit needs runs at several w).
//   Counts: crack_count = cracks (or petals) of length >= min_cluster_extent.
//
// JSON layout (to_json): {"units", "setup", "options", "cracks": {points, clusters_found,
// clusters_kept, noise_points, count, total_length, bin_width, list: [{cluster, side, points,
// s_min, s_max, length, mean_n, polyline: [[x, y], ...]}], main_path: [[x, y], ...]},
// "oscillation", "tongue", "tip_lead", "petals", "force", "toughness", "concertina", "morphology": {label,
// code, reason}}. Each metrics section holds the fields of the struct of the same name
// (path_metrics.hpp, force_metrics.hpp, ConcertinaMetrics below), plus tongue.c_theta =
// prefactor_34 / h^{1/4} and force.period_method; "oscillation", "tongue", "tip_lead", "concertina" are null
// for perforation runs and "petals" for lateral ones. Undefined quantities are JSON null (never NaN).
//
// Flat CSV (write_metrics_csv): io::CsvWriter format, one header "name [unit],..." and ONE row
// of numbers; the label is the column morphology_code (Morphology's integer value) and the
// comment line "morphology: <label> (<code>)"; the code table is in another comment line.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/crack_fronts.hpp"
#include "validation/force_metrics.hpp"
#include "validation/morphology.hpp"
#include "validation/path_metrics.hpp"
#include "validation/setup.hpp"

namespace tearlab::validation {

/// Concertina numbers (pipeline step 4).
struct ConcertinaMetrics {
  double fold_period_tool_travel = kNaN;  ///< λ_u [h]
  double tip_advance_ratio = kNaN;        ///< r = d s_tip / d u
  double fold_wavelength = kNaN;          ///< λ = λ_u r [h]
  double mean_tongue_width = kNaN;        ///< w̄ [h]
  double c_lambda = kNaN;                 ///< λ / (w̄^{2/3} h^{1/3})
};

/// Everything analyse() computes.
struct RunMetrics {
  Setup setup;
  Options options;                 ///< resolved
  bool perforation = false;
  std::size_t crack_points = 0;    ///< rows of crack_path.csv
  CrackFronts fronts;              ///< lateral runs only
  std::vector<FrontPoint> main;    ///< main path (lateral runs)
  OscillationMetrics oscillation;
  TongueMetrics tongue;
  TipLead tip_lead;                ///< lateral runs only
  PetalMetrics petals;             ///< perforation runs only
  std::size_t crack_count = 0;
  double total_crack_length = 0.0; ///< ℓ [h]
  ForceMetrics force;
  Toughness toughness;
  ConcertinaMetrics concertina;
  MorphologyDecision morphology;
};

/// The pipeline above on already-read inputs.
RunMetrics analyse(const std::vector<CrackPoint>& points, const History& history, const Setup& setup,
                   const Options& options = {});

/// Read OUT/crack_path.csv and OUT/history.csv from `out_dir` and analyse them. A missing
/// crack_path.csv counts as no broken bond; a missing history.csv throws std::runtime_error.
RunMetrics analyse_directory(const std::filesystem::path& out_dir, const Setup& setup, const Options& options = {});

/// The JSON layout above; polylines are included unless include_polylines is false.
nlohmann::json to_json(const RunMetrics& metrics, bool include_polylines = true);

/// All metrics of a run directory as JSON (analyse_directory + to_json). The CLI-facing entry.
nlohmann::json analyse_run(const std::filesystem::path& out_dir, const Setup& setup, const Options& options = {});

/// One scalar of the flat CSV.
struct FlatMetric {
  std::string name;  ///< e.g. "oscillation.wavelength"
  std::string unit;  ///< e.g. "h", "E h^2", "-"
  double value;      ///< NaN where undefined
};

/// The scalar metrics in a fixed order (the same columns for every run).
std::vector<FlatMetric> flat_metrics(const RunMetrics& metrics);

/// Write to_json(metrics) to `path` (2-space indent, atomically: temporary file + rename).
void write_metrics_json(const std::filesystem::path& path, const RunMetrics& metrics);

/// Write the flat CSV above to `path` (overwrites). Throws std::runtime_error on I/O errors.
void write_metrics_csv(const std::filesystem::path& path, const RunMetrics& metrics);

}  // namespace tearlab::validation
