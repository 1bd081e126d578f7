#pragma once
// tearlab::validation — metrics of crack paths: the oscillation of a single crack, the tongue
// between two cracks, the petals around a perforating tool. Inputs come from crack_fronts.hpp;
// lengths in the CSV length unit (h), (s, n) = tool-path frame (setup.hpp).
//
// Oscillation of a single crack (oscillation_metrics), path n(s) = main path front points:
//   * Side. The path is on side +1 where n > +δ, on side -1 where n < -δ (δ = side_hysteresis),
//     and keeps its previous side in between (hysteresis: noise about the centre line n = 0 does
//     not count). A SIDE CHANGE is a flip +1 -> -1 or -1 -> +1. Its position s_c is the mean of the
//     first and the last zero crossing of n between the last sample confirmed on the old side
//     and the first sample on the new side (each zero crossing linearly interpolated).
//   * Window. Only side changes at s_c >= s_first + transient_length count for λ and A (the
//     initial transient is skipped); side_changes counts those, side_changes_total all of them.
//   * Wavelength. With m >= 2 side changes c_1 < ... < c_m in the window:
//         λ = 2 (c_m - c_1) / (m - 1)        (twice the mean distance between successive crossings)
//   * Amplitude. Each full half-cycle [c_k, c_{k+1}] has a peak p_k = the n of largest |n| among
//     its front points. A = mean_k |p_k|. Successive peaks have opposite signs, so this is half
//     the mean peak-to-peak |p_k| + |p_{k+1}| (up to the weight of the two end half-cycles).
//   * Ratios λ/D and A/D (NaN if D <= 0), the mean, RMS and largest |n| about the centre line.
//
// Tongue between two cracks (tongue_metrics):
//   * Pair. Among all pairs of cracks, the pair with most DISTINCT common bins (bins where both
//     have a front point and the two points differ: merged bins of a split cluster do not count).
//     "upper" is the one with the larger mean n.
//   * w(x) = n_upper - n_lower at each distinct common bin, at x = (s_upper + s_lower)/2 - x_0,
//     where x_0 = tongue_origin if given, else where the two cracks start: the smaller of their
//     s_min.
//   * two_front_fraction = distinct common bins / bins occupied by any crack.
//   * Fit (log-log least squares over the points with x > 0 and w >= tongue_min_width):
//         log w = log c + p log x       ->  w = c x^p, with R² of the log fit;
//     and with the exponent fixed at the paper's 3/4: c_34 = exp(mean(log w - (3/4) log x)),
//     so that c_θ = c_34 / h^{1/4} compares with the PRL's w = c_θ h^{1/4} x^{3/4}, c_θ = 2.4.
//
// Petals (petal_metrics), tool moving along the sheet normal, axis point a = tool start (x, y):
//   * Points at radius r = |p - a| > r_min are used; r_min = petal_r_min if given, else
//     max(3 h, 0.2 r_95) with r_95 the 95th percentile of r over all points (this drops the
//     central damaged hole).
//   * Histogram of their angles θ = atan2(y - a_y, x - a_x) in petal_bins bins over [0°, 360°),
//     smoothed circularly with a Gaussian of σ = 1 bin (kernel ±3 bins).
//   * Peaks: circular local maxima (h_i > h_{i-1}, h_i >= h_{i+1}) of height >= petal_min_peak_fraction
//     × the highest, accepted greedily by height if at least petal_min_separation_deg from every
//     accepted peak. count = number of peaks.
//   * Each used point joins the nearest peak if within half the separation; a petal's angle is
//     the circular mean of its points' angles; its tip radius the largest r among its points
//     that are linked to its innermost point (connected_components with link_distance, in x, y),
//     so stray bonds beyond the tip do not lengthen the petal.
//   * spacing_deviation_deg = largest |Δθ - 360°/count| between successive petals.

#include <cstddef>
#include <vector>

#include "validation/crack_fronts.hpp"

namespace tearlab::validation {

/// Oscillation of a single crack path (rules above).
struct OscillationMetrics {
  bool valid = false;              ///< at least 2 side changes in the window (λ and A defined)
  std::size_t samples = 0;         ///< front points in the window
  double window_s_min = kNaN, window_s_max = kNaN;  ///< s range analysed [h]
  double hysteresis = kNaN;        ///< δ used [h]
  int side_changes_total = 0;      ///< side changes over the whole path
  int side_changes = 0;            ///< side changes in the window
  std::vector<double> crossings;   ///< s of the side changes in the window [h]
  std::vector<double> peaks;       ///< signed peak n of each full half-cycle [h]
  double wavelength = kNaN;        ///< λ [h]
  double amplitude = kNaN;         ///< A [h]
  double wavelength_over_D = kNaN, amplitude_over_D = kNaN;
  double mean_offset = kNaN;       ///< mean n in the window [h]
  double rms_offset = kNaN;        ///< sqrt(mean n²) in the window [h]
  double max_offset = kNaN;        ///< max |n| in the window [h]
};

/// Oscillation metrics of `path` (front points in increasing s). transient, hysteresis in h;
/// D = tool diameter (ratios NaN if D <= 0).
OscillationMetrics oscillation_metrics(const std::vector<FrontPoint>& path, double transient, double hysteresis,
                                       double D);

/// Tongue between two cracks (rules above).
struct TongueMetrics {
  bool valid = false;            ///< a pair with >= 3 distinct common bins was found
  int lower = -1, upper = -1;    ///< indices into the cracks vector
  std::size_t common_bins = 0;   ///< distinct common bins of the pair
  double two_front_fraction = 0.0;
  double origin = kNaN;          ///< x_0 [h] (s coordinate)
  std::vector<double> x, w;      ///< x = s - x_0 and w at each distinct common bin [h]
  std::size_t fit_points = 0;    ///< points used in the fit
  double prefactor = kNaN;       ///< c of w = c x^p [h^(1-p)]
  double exponent = kNaN;        ///< p
  double r2 = kNaN;              ///< R² of the log-log fit
  double prefactor_34 = kNaN;    ///< c_34 of w = c_34 x^{3/4} [h^{1/4}]
  double mean_width = kNaN, max_width = kNaN;  ///< over all distinct common bins [h]
  double width_at_start = kNaN;  ///< w at the smallest x [h]
};

/// Tongue metrics of `cracks`. origin: x_0 (NaN: automatic); min_width: tongue_min_width [h].
TongueMetrics tongue_metrics(const std::vector<Crack>& cracks, double origin, double min_width);

/// Where the crack's tip runs against the tool (lateral runs). The broken bonds are taken in the
/// order of the tool's travel u when they broke; the tip at each is the largest s broken so far
/// within |n| <= D of the tool's line (damage at the clamps does not count), and its LEAD over the
/// tool's leading edge is s_tip - (u + D/2) (a cylinder of diameter D centred at s = u). The
/// statistics are over the bonds broken in the last (1 - from) of the travel over which bonds
/// broke (the slit's start skipped). A lead of a fraction of D: the tool cuts at its nose; of
/// order D or more: the crack runs ahead of the tool on the energy the sheet stores.
struct TipLead {
  bool valid = false;             ///< at least 10 samples
  std::size_t samples = 0;
  double median = kNaN, p10 = kNaN, p90 = kNaN;  ///< [h]
  double median_over_D = kNaN;
};

/// The tip lead of `points` (rules above); D <= 0 gives an invalid result.
TipLead tip_lead(const std::vector<CrackPoint>& points, const PathFrame& frame, double D, double from = 0.4);

/// Petals around a perforating tool (rules above).
struct PetalMetrics {
  bool valid = false;                  ///< at least one petal
  int count = 0;                       ///< number of radial cracks
  double r_min = kNaN;                 ///< radius cut used [h]
  std::size_t points_used = 0;         ///< points at r > r_min
  std::vector<double> angles_deg;      ///< petal angles in [0, 360), increasing
  std::vector<double> tip_radius;      ///< [h], same order
  std::vector<std::size_t> petal_points;  ///< points joined to each petal
  double spacing_deviation_deg = kNaN;
  std::vector<double> histogram;       ///< smoothed angular histogram (petal_bins values)
};

/// Petal metrics of `points` around axis point `axis` (x, y). h = thickness; `options` resolved.
PetalMetrics petal_metrics(const std::vector<CrackPoint>& points, const Eigen::Vector2d& axis, double h,
                           const Options& options);

}  // namespace tearlab::validation
