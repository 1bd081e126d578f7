#pragma once
// tearlab::validation — the tearing morphology of a run (PRL Fig. 2d phase diagram, Fig. 4).
//
// Decision rule (first match wins; thresholds are Options fields):
//   1. PERFORATION: |d_z| >= petal_axis_cos (d = unit tool direction; the tool moves through the
//      sheet): "petals" if at least one petal was found (PetalMetrics::count >= 1), else "no_crack".
//   2. "no_crack" if no crack survives the noise filter (crack_fronts.hpp).
//   3. TWO FRONTS: two_front_fraction >= Options::two_front_fraction (two distinct crack fronts
//      over at least that fraction of the cracked s-range, path_metrics.hpp):
//        "concertina" if the pushing force is PERIODIC (force_metrics.hpp: autocorrelation peak
//        >= min_periodicity over >= min_periods periods) AND dissipation is plastic-dominated
//        (W_plastic / (W_plastic + E_fracture) >= concertina_min_plastic_fraction: the folds are
//        plastic; NaN fails); otherwise "two_crack_tongue".
//   4. "oscillatory" if the main path changes side of the centre line at least
//      oscillation_min_side_changes times after the transient AND its amplitude
//      A >= max(oscillation_min_amplitude × D, side_hysteresis).
//   5. "straight" otherwise (a single crack that stays within that band of the centre line).

#include <string>

#include "validation/setup.hpp"

namespace tearlab::validation {

enum class Morphology { no_crack = 0, straight = 1, oscillatory = 2, two_crack_tongue = 3, concertina = 4, petals = 5 };

/// "no_crack", "straight", "oscillatory", "two_crack_tongue", "concertina", "petals".
const char* to_string(Morphology m);

/// The numbers the rule uses.
struct MorphologyInputs {
  Eigen::Vector3d tool_direction{1.0, 0.0, 0.0};  ///< unit tool direction
  int petal_count = 0;
  std::size_t cracks = 0;           ///< cracks that survived the noise filter
  double two_front_fraction = 0.0;
  int side_changes = 0;             ///< in the window (OscillationMetrics::side_changes)
  double amplitude = kNaN;          ///< A [h] (NaN: no oscillation measured)
  double tool_diameter = 0.0;       ///< D [h]
  double side_hysteresis = 0.0;     ///< δ [h] (resolved)
  bool force_periodic = false;
  double plastic_fraction = kNaN;
};

/// The label and a one-line reason naming the rule and the numbers that decided it.
struct MorphologyDecision {
  Morphology label = Morphology::no_crack;
  std::string reason;
};

/// Apply the decision rule above with resolved `options`.
MorphologyDecision classify(const MorphologyInputs& in, const Options& options);

}  // namespace tearlab::validation
