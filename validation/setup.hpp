#pragma once
// tearlab::validation — the run's geometry as plain numbers (Setup), the tunable thresholds of the
// analysis (Options, resolved against the geometry by resolve()), and the tool-path frame (s, n).
//
// Units: every length is in the length unit of the run's CSV files (h in non-dimensional runs).
// Setup::thickness is h in that unit. Lengths in Options are MULTIPLES OF h (link_distance = 3
// means 3 h); a NaN in Options means "derive from the geometry" (rules given per field) and is
// replaced by resolve().
//
// Geometry conventions (project-wide): the sheet lies in z = 0, x ∈ [0, L] along the tool path,
// y ∈ [-W/2, W/2] across; the notch cuts in from the edge x = 0, centred at y = notch_y.
//
// Tool-path frame: d = in-plane unit direction of the tool path (tool_direction with its z part
// removed, normalised; +x if the tool moves along the sheet normal), o = tool_start projected onto
// z = 0. For a reference point p = (x, y):
//     s(p) = (p - o) · d            distance along the tool path from the tool start [h]
//     n(p) = (p - o) · (e_z × d)    signed offset from the tool path centre line [h]
// For the usual direction d = +x: s = x - x_start, n = y - y_start.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include <Eigen/Core>

namespace tearlab::validation {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The scenario geometry the metrics need, as plain numbers (the caller reads the scenario file).
struct Setup {
  double sheet_length = 0.0;   ///< L [h], sheet extent along x
  double sheet_width = 0.0;    ///< W [h], sheet extent along y
  double thickness = 1.0;      ///< h, in the CSV length unit (1 for non-dimensional runs)
  double notch_length = 0.0;   ///< [h] notch length from the edge x = 0
  double notch_width = 0.0;    ///< [h] notch width (0: a slit)
  double notch_y = 0.0;        ///< [h] y of the notch centre line
  Eigen::Vector3d tool_start{0.0, 0.0, 0.0};      ///< [h] tool reference point at t = 0
  Eigen::Vector3d tool_direction{1.0, 0.0, 0.0};  ///< tool path direction (need not be normalised)
  /// D [h]: the tool's size across its path (cylinder diameter; blade width for a blade; for a
  /// cone only used to derive defaults, 0 is fine). Ratios λ/D, A/D are NaN when D <= 0.
  double tool_diameter = 0.0;
};

/// Thresholds of the analysis. Lengths are multiples of h; NaN fields are derived by resolve().
struct Options {
  // ---- crack fronts (crack_fronts.hpp)
  double link_distance = 3.0;            ///< two broken bonds closer than this [h] are in one cluster
  std::size_t min_cluster_points = 10;   ///< clusters with fewer points are noise
  double min_cluster_extent = 10.0;      ///< clusters whose bounding box (s, n) is smaller than this on both sides [h] are noise
  double bin_width = kNaN;               ///< s-bin width [h]; NaN: max(2 h, D/10)
  double band_gap = kNaN;                ///< a gap in n larger than this [h] splits a bin into bands; NaN: link_distance
  std::size_t min_band_points = 2;       ///< bands with fewer points are dropped
  double two_band_fraction = 0.3;        ///< a cluster with >= 2 bands in at least this fraction of its bins holds two cracks
  double join_overlap = kNaN;            ///< cracks overlapping in s by at most this [h] are chained into the main path; NaN: 2 bin widths
  // ---- single-crack oscillation (path_metrics.hpp)
  double transient_length = kNaN;        ///< path length [h] skipped at the start of the main path; NaN: D (0 if D <= 0)
  double side_hysteresis = kNaN;         ///< |n| [h] the path must exceed to count as on one side; NaN: max(h, D/20)
  // ---- tongue (path_metrics.hpp)
  double tongue_origin = kNaN;           ///< s [h] where w = 0 for the power-law fit; NaN: where the two cracks start
  double tongue_min_width = kNaN;        ///< tongue widths below this [h] are left out of the fit; NaN: 2 band_gap
  // ---- petals (path_metrics.hpp)
  double petal_r_min = kNaN;             ///< only crack points at radius > r_min [h] from the axis count; NaN: max(3 h, 0.2 r_95)
  int petal_bins = 72;                   ///< angular histogram bins over 360°
  double petal_min_separation_deg = 25.0;  ///< two petals are at least this far apart [deg]
  double petal_min_peak_fraction = 0.2;  ///< a petal's (smoothed) histogram peak is >= this fraction of the highest
  // ---- force (force_metrics.hpp)
  double force_transient = kNaN;         ///< tool travel [h] skipped before force statistics; NaN: min(D, half the travel)
  double min_periodicity = 0.3;          ///< autocorrelation peak needed to call the force periodic
  double min_periods = 3.0;              ///< periods the analysed window must hold to call the force periodic
  // ---- morphology (morphology.hpp)
  double petal_axis_cos = 0.7;           ///< |d_z| >= this (d = unit tool direction): the tool perforates the sheet
  double two_front_fraction = 0.5;       ///< two-crack morphologies need two fronts over at least this fraction of the cracked s-range
  double oscillation_min_amplitude = 0.1;  ///< oscillatory needs A >= this × D (and >= side_hysteresis)
  int oscillation_min_side_changes = 2;  ///< oscillatory needs at least this many side changes
  double concertina_min_plastic_fraction = 0.5;  ///< concertina needs W_plastic/(W_plastic + E_fracture) >= this
};

/// Options with every NaN replaced by its rule above and every length converted to the CSV
/// length unit (multiplied by h = setup.thickness). `travel` is the tool travel of the run
/// (used by force_transient; NaN if unknown, then force_transient = D).
/// Throws std::invalid_argument for thickness <= 0 or a non-positive link_distance/bin_width.
Options resolve(const Options& options, const Setup& setup, double travel = kNaN);

/// The tool-path frame (s, n) described at the top of this file.
struct PathFrame {
  Eigen::Vector2d origin{0.0, 0.0};     ///< tool start projected onto z = 0 [h]
  Eigen::Vector2d direction{1.0, 0.0};  ///< unit in-plane tool direction d
  Eigen::Vector2d normal{0.0, 1.0};     ///< e_z × d

  double s(double x, double y) const { return (Eigen::Vector2d(x, y) - origin).dot(direction); }
  double n(double x, double y) const { return (Eigen::Vector2d(x, y) - origin).dot(normal); }
  /// Reference coordinates (x, y) of the frame point (s, n).
  Eigen::Vector2d xy(double s_, double n_) const { return origin + s_ * direction + n_ * normal; }
};

/// The frame of `setup`: d = (tool_direction.x, tool_direction.y) normalised, or +x when that is
/// shorter than 1e-12 (a tool moving along the sheet normal).
PathFrame path_frame(const Setup& setup);

/// Unit tool direction in 3D (tool_direction normalised; +x if it is zero).
Eigen::Vector3d unit_tool_direction(const Setup& setup);

}  // namespace tearlab::validation
