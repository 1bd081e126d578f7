#pragma once
// tearlab::validation — the comparison of two runs of one scenario (normally the lattice and the
// shell FEM solver; any two output directories work), `tearlab compare`.
//
// Crack traces. A run's crack trace T is a set of polylines in the reference configuration:
//   * lateral tearing: the front polyline of every kept crack (crack_fronts.hpp, rules 1–3; the
//     band medians, so the 1–3 h width of a lattice crack band or an FEM element row drops out);
//   * perforation: one straight ray per petal, from r_min to the petal's tip radius at the
//     petal's angle about the tool axis (path_metrics.hpp).
//
// Distances (in units of h; lengths in the CSV unit divided by Setup::thickness):
//   d(p, T)   = min over the segments (and isolated points) of T of the Euclidean distance of p.
//   Sampling: every segment of A is cut into n = ceil(|seg| / spacing) equal pieces; the sample
//             points are the piece midpoints, each weighted by its length |seg|/n (arc-length
//             weighting), plus the polyline vertices with weight 0 (they count for the maxima).
//             A trace of zero length (isolated points only) weights its points equally.
//   Directed mean  m(A→B) = Σ w_i d(a_i, B) / Σ w_i;   directed max  H(A→B) = max_i d(a_i, B).
//   MEAN PATH DISTANCE  d_mean = (m(A→B) + m(B→A)) / 2         (symmetric)
//   HAUSDORFF DISTANCE  d_H    = max(H(A→B), H(B→A))
//   Sampling error of d_H <= spacing / 2 (default spacing 0.1 h). Both traces empty: 0; one
//   empty: NaN (undefined; the crack counts differ).
//   Examples: parallel segments of equal extent at offset δ: d_mean = d_H = δ. Collinear segments
//   of length L shifted along themselves by a (a <= L): d_H = a, d_mean = a² / (2 L).
//
// Ratios are B over A (NaN when A is 0 or either is undefined):
//   peak force ratio   = peak_push(B) / peak_push(A)    (force_metrics.hpp: max pushing force in
//                                                         the window after the transient)
//   mean force ratio   = mean_push(B) / mean_push(A)
//   dissipated energy ratio = (E_fracture + W_plastic)(B) / (...)(A)   (last row of history.csv)
// Energies side by side: every number of summary.json's "energy" object of either run.
//
// Outputs of write_comparison(OUT): comparison.json (to_json), comparison.csv (one row of numbers,
// io::CsvWriter format, morphology labels as codes with the labels in comment lines),
// comparison.md (to_markdown: the table and the energies).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "validation/run_record.hpp"

namespace tearlab::validation {

/// One polyline of a crack trace [CSV length unit].
using Polyline = std::vector<Eigen::Vector2d>;

/// The crack trace of a run (rules above).
std::vector<Polyline> crack_trace(const RunMetrics& metrics);

/// d(p, T): distance of `p` to the nearest segment or point of `trace` (+inf for an empty trace).
double distance_to_trace(const Eigen::Vector2d& p, const std::vector<Polyline>& trace);

/// Distances between two traces (rules above), in the traces' length unit.
struct PathDistance {
  double mean = kNaN;       ///< d_mean
  double hausdorff = kNaN;  ///< d_H
  double mean_ab = kNaN, mean_ba = kNaN;  ///< m(A→B), m(B→A)
  double max_ab = kNaN, max_ba = kNaN;    ///< H(A→B), H(B→A)
  double length_a = 0.0, length_b = 0.0;  ///< total polyline lengths
};

/// d_mean and d_H of traces `a` and `b` sampled at `spacing` (> 0).
PathDistance path_distance(const std::vector<Polyline>& a, const std::vector<Polyline>& b, double spacing);

/// b / a, NaN when a == 0 or either is not finite.
double ratio(double b, double a);

/// One side of a comparison.
struct ComparedRun {
  std::string label;           ///< "lattice", "fem", or "<solver> (<dir name>)" when both share a solver
  std::filesystem::path dir;
  std::string solver, exit_status;
  std::size_t crack_count = 0;
  Morphology morphology = Morphology::no_crack;
  std::string morphology_reason;
  double peak_force = kNaN, mean_force = kNaN;  ///< pushing force [E h^2]
  double dissipated = kNaN;                     ///< E_fracture + W_plastic [E h^3]
  double crack_length = kNaN;                   ///< [h]
  double wavelength = kNaN, amplitude = kNaN;   ///< oscillation λ, A [h]
  double tongue_mean_width = kNaN;              ///< [h]
  int petals = 0;
  double wall_time_s = kNaN;
  nlohmann::json energies;                      ///< summary.json "energy"
  std::vector<Polyline> trace;
};

/// Everything `tearlab compare` reports.
struct Comparison {
  std::string scenario;        ///< scenario name of run A
  double h = 1.0;              ///< thickness [CSV length unit]
  double spacing = 0.1;        ///< sampling spacing [h]
  ComparedRun a, b;
  PathDistance path;           ///< in units of h
  double peak_force_ratio = kNaN, mean_force_ratio = kNaN, dissipated_ratio = kNaN;
};

/// Compare two analysed runs; `spacing` in units of h. Throws std::invalid_argument when the two
/// runs have different thickness (their lengths would not be comparable).
Comparison compare_runs(const RunRecord& a, const RunRecord& b, double spacing = 0.1);

nlohmann::json to_json(const Comparison& c);
std::string to_markdown(const Comparison& c);

/// Write OUT/comparison.json, OUT/comparison.csv and OUT/comparison.md (OUT must exist).
void write_comparison(const std::filesystem::path& out_dir, const Comparison& c);

}  // namespace tearlab::validation
