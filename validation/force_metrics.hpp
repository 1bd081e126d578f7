#pragma once
// tearlab::validation — the force on the tool and the energy budget (OUT/history.csv).
//
// history.csv (written by every solver): "time [h/c],tool_displacement [h],force_x [E h^2],
// force_y,force_z,E_axial,...,W_plastic,E_fracture,...,W_tool [E h^3],balance_error,broken_bonds".
// force = the reaction of the sheet ON THE TOOL; a tool moving along d is resisted by a force
// with F·d < 0. Energies are cumulative; the run's values are those of the last row.
//
// Rules:
//   * Pushing force P = -F·d (d = unit tool direction, 3D): the force the drive must apply along
//     the path, positive when the sheet resists. Magnitude |F| = sqrt(Fx² + Fy² + Fz²).
//   * Window: rows with tool displacement u >= force_transient (the first contact and the
//     initial crack growth are left out). mean, std (population) and peak (max) of P in the
//     window; peak_push_all = max of P over the whole run.
//   * Period (dominant_period), AUTOCORRELATION of the signal against tool displacement:
//       1. samples in the window, sorted by u (rows repeated at the same u keep the last);
//          resampled by linear interpolation on a uniform grid of spacing Δu = median spacing;
//       2. a least-squares straight line is subtracted (a slow rise of the mean force is not
//          a period);
//       3. R(k) = [Σ_{i<M-k} f_i f_{i+k} / (M-k)] / [Σ_i f_i² / M], k = 0..M/2 (unbiased, R(0) = 1);
//       4. k_0 = first lag with R < 0; R_max = max R over [k_0, M/2]; the period lag k* is the
//          FIRST local maximum in [k_0, M/2) with R >= R_max/2 (the fundamental, not a multiple),
//          refined by a parabola through R(k*-1), R(k*), R(k*+1):
//             period = (k* + δ) Δu,  δ = (R_{k-1} - R_{k+1}) / (2 (R_{k-1} - 2R_k + R_{k+1})), |δ| <= 1/2.
//       periodicity = R(k*); the force is PERIODIC if periodicity >= min_periodicity and the
//       window spans >= min_periods periods. Units: h of tool travel.
//   * Concertina fold wavelength from the force: λ_u = the force period in tool travel (each
//     fold is one rise-peak-fall cycle of the force, PRL Fig. 3). See analysis.hpp for the
//     conversion to crack advance.
//   * Toughness: Γ = (E_fracture + W_plastic)_end / (ℓ h) [E h], with ℓ the total crack length
//     (sum of crack polyline lengths; sum of petal tip radii for perforation) and h the
//     thickness: the PRL's "energy of broken elements and plastic dissipation per unit area of
//     crack extension". Γ_fracture = E_fracture / (ℓ h) alone; plastic_fraction =
//     W_plastic / (W_plastic + E_fracture). Columns that are absent give NaN.

#include <cstddef>
#include <filesystem>
#include <vector>

#include "validation/setup.hpp"

namespace tearlab::validation {

/// The columns of history.csv that the metrics use.
struct History {
  std::vector<double> time;               ///< [h/c]
  std::vector<double> tool_displacement;  ///< u [h]
  std::vector<Eigen::Vector3d> force;     ///< reaction on the tool [E h^2]
  double E_fracture_end = kNaN;           ///< last row of E_fracture [E h^3] (NaN if absent)
  double W_plastic_end = kNaN;            ///< last row of W_plastic [E h^3] (NaN if absent)
  double W_tool_end = kNaN;               ///< last row of W_tool [E h^3] (NaN if absent)
  std::size_t rows() const { return tool_displacement.size(); }
};

/// Read history.csv: tool_displacement, force_x, force_y, force_z are required (std::runtime_error
/// naming the file and column otherwise), time, E_fracture (or the FEM's E_deleted), W_plastic, W_tool optional.
History read_history(const std::filesystem::path& path);

/// Result of dominant_period.
struct PeriodEstimate {
  double period = kNaN;         ///< [unit of u]
  double periodicity = kNaN;    ///< R(k*)
  double spacing = kNaN;        ///< Δu of the resampled grid
  double window = 0.0;          ///< u span analysed
  double periods_in_window = kNaN;
  std::size_t samples = 0;      ///< M
  bool periodic = false;
};

/// Period of f(u) over u >= u_from by autocorrelation (rules above). Needs >= 8 resampled
/// samples; otherwise (or with no autocorrelation peak) period = NaN, periodic = false.
PeriodEstimate dominant_period(const std::vector<double>& u, const std::vector<double>& f, double u_from,
                               double min_periodicity, double min_periods);

/// Force statistics (rules above).
struct ForceMetrics {
  std::size_t samples = 0;             ///< rows in the window
  double window_from = kNaN, window_to = kNaN;  ///< u range [h]
  double mean_push = kNaN, std_push = kNaN, peak_push = kNaN, min_push = kNaN;  ///< P in the window [E h^2]
  double peak_push_all = kNaN;         ///< max P over the run [E h^2]
  double mean_magnitude = kNaN, peak_magnitude = kNaN;  ///< |F| in the window [E h^2]
  PeriodEstimate period;               ///< of P(u), in h of tool travel
};

/// Force metrics of `history` for a tool moving along unit `direction`; transient = force_transient.
ForceMetrics force_metrics(const History& history, const Eigen::Vector3d& direction, double transient,
                           double min_periodicity, double min_periods);

/// Toughness from the energy budget (rules above).
struct Toughness {
  double E_fracture = kNaN, W_plastic = kNaN;  ///< [E h^3]
  double dissipated = kNaN;                    ///< E_fracture + W_plastic [E h^3]
  double crack_length = kNaN;                  ///< ℓ [h]
  double Gamma = kNaN;                         ///< [E h]
  double Gamma_fracture = kNaN;                ///< [E h]
  double plastic_fraction = kNaN;              ///< W_plastic / dissipated
};

/// Γ from the last row of `history`, crack length ℓ [h] and thickness h. A missing W_plastic
/// counts as 0 (a solver without plasticity); a missing E_fracture gives NaN.
Toughness toughness(const History& history, double crack_length, double h);

}  // namespace tearlab::validation
