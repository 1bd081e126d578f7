#include "validation/morphology.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace tearlab::validation {

const char* to_string(Morphology m) {
  switch (m) {
    case Morphology::no_crack: return "no_crack";
    case Morphology::straight: return "straight";
    case Morphology::oscillatory: return "oscillatory";
    case Morphology::two_crack_tongue: return "two_crack_tongue";
    case Morphology::concertina: return "concertina";
    case Morphology::petals: return "petals";
  }
  return "unknown";
}

MorphologyDecision classify(const MorphologyInputs& in, const Options& o) {
  MorphologyDecision d;
  const double dz = std::abs(in.tool_direction.z()) / std::max(1e-300, in.tool_direction.norm());
  if (dz >= o.petal_axis_cos) {
    d.label = in.petal_count >= 1 ? Morphology::petals : Morphology::no_crack;
    d.reason = fmt::format("rule 1: tool moves through the sheet (|d_z| = {:.3g} >= {:.3g}); {} petal(s)", dz,
                           o.petal_axis_cos, in.petal_count);
    return d;
  }
  if (in.cracks == 0) {
    d.label = Morphology::no_crack;
    d.reason = "rule 2: no crack survives the noise filter";
    return d;
  }
  if (in.two_front_fraction >= o.two_front_fraction) {
    const bool plastic = in.plastic_fraction >= o.concertina_min_plastic_fraction;
    d.label = in.force_periodic && plastic ? Morphology::concertina : Morphology::two_crack_tongue;
    d.reason = fmt::format(
        "rule 3: two fronts over {:.2f} >= {:.2f} of the cracked range; force periodic: {}; plastic fraction "
        "{:.3g} (needs >= {:.3g})",
        in.two_front_fraction, o.two_front_fraction, in.force_periodic ? "yes" : "no", in.plastic_fraction,
        o.concertina_min_plastic_fraction);
    return d;
  }
  const double a_min = std::max(o.oscillation_min_amplitude * std::max(0.0, in.tool_diameter), in.side_hysteresis);
  if (in.side_changes >= o.oscillation_min_side_changes && in.amplitude >= a_min) {
    d.label = Morphology::oscillatory;
    d.reason = fmt::format("rule 4: {} side changes (>= {}), amplitude {:.3g} >= {:.3g}", in.side_changes,
                           o.oscillation_min_side_changes, in.amplitude, a_min);
    return d;
  }
  d.label = Morphology::straight;
  d.reason = fmt::format(
      "rule 5: single front ({:.2f} two-front fraction), {} side changes, amplitude {:.3g} (oscillatory needs >= {} "
      "and >= {:.3g})",
      in.two_front_fraction, in.side_changes, in.amplitude, o.oscillation_min_side_changes, a_min);
  return d;
}

}  // namespace tearlab::validation
