#pragma once
// tearlab::validation — golden reference files: the expected outcome of one small validation case
// run by one solver, in plain text with the tolerances inside (validation/reference/*.ref).
//
// Format, one item per line ('#' starts a comment line; blank lines are ignored):
//     KEY = VALUE                 metadata (case, solver, scenario, ...): not checked
//     KEY = VALUE exact           the measured value must equal VALUE (a label, or an integer)
//     KEY = VALUE abs X           |measured - VALUE| <= X
//     KEY = VALUE rel X           |measured - VALUE| <= X |VALUE|
// VALUE "none" means undefined (NaN); it matches only an undefined measurement, and a defined
// VALUE never matches an undefined one. KEY is "morphology" (the label, morphology.hpp) or a
// column name of the flat metrics (analysis.hpp flat_metrics(): crack.count, force.peak_push,
// oscillation.wavelength, ...).
//
// Keys recorded by make_reference() (reference_keys()), with n = crack.count of the run:
//   every run:         morphology (exact); crack.count (abs 0 if n <= 1, else abs 1);
//                      crack.total_length (rel 0.25 if n <= 1, else rel 0.5);
//                      toughness.Gamma (rel 0.35 if n <= 1, else rel 0.5: Γ = dissipation / ℓ h
//                      carries the spread of ℓ);
//                      force.peak_push (rel 0.25); force.mean_push (rel 0.2)
//   oscillatory:       oscillation.amplitude (rel 0.5); oscillation.wavelength (rel 0.5 with >= 4
//                      side changes, else rel 1: λ from two or three crossings is a rough number)
//   two_crack_tongue,
//   concertina:        tongue.mean_width (rel 0.35), concertina.fold_wavelength (rel 0.5)
//   petals:            petals.count (abs 0)
// The tolerances cover the spread between two lattice seeds measured in docs/validation.md (a
// proxy for the trajectory changes a different compiler or CPU brings); a run with the same seed,
// thread count and build reproduces its file exactly.

#include <filesystem>
#include <string>
#include <vector>

#include "validation/analysis.hpp"

namespace tearlab::validation {

enum class ToleranceKind { metadata, exact, absolute, relative };

struct ReferenceEntry {
  std::string key;
  std::string value;            ///< as written ("oscillatory", "31.25", "none")
  ToleranceKind kind = ToleranceKind::metadata;
  double tolerance = 0.0;       ///< X of abs / rel
};

struct Reference {
  std::vector<std::string> comments;  ///< header comment lines, without "# "
  std::vector<ReferenceEntry> entries;
  /// The value of metadata or checked key `key`, "" when absent.
  std::string value(const std::string& key) const;
};

/// Parse the format above; `file` names the source in error messages. Throws std::runtime_error
/// "FILE:LINE: reason" for a malformed line, an unknown tolerance kind or a negative tolerance.
Reference parse_reference(const std::string& text, const std::string& file);
Reference read_reference(const std::filesystem::path& path);

/// The text of `ref` (comments first, then the entries, aligned).
std::string format_reference(const Reference& ref);
/// Write format_reference(ref) to `path` atomically.
void write_reference(const std::filesystem::path& path, const Reference& ref);

/// A measured value by key: the morphology label (text) or a flat metric (number, NaN undefined).
struct MeasuredValue {
  bool found = false;
  bool is_text = false;
  std::string text;
  double number = kNaN;
  std::string formatted() const;  ///< text, "none", or the number with 6 significant digits
};
MeasuredValue measured_value(const RunMetrics& metrics, const std::string& key);

/// The checked keys and tolerances make_reference() records for `metrics` (rules above).
std::vector<ReferenceEntry> reference_keys(const RunMetrics& metrics);

/// A reference for `metrics`: `metadata` (key, value) pairs, then reference_keys() with the
/// measured values, under a header naming how to check and regenerate it.
Reference make_reference(const RunMetrics& metrics, const std::vector<std::pair<std::string, std::string>>& metadata);

/// Result of checking one entry.
struct ReferenceCheckLine {
  std::string key, expected, measured, tolerance;  ///< tolerance as written ("rel 0.3")
  bool ok = false;
};
struct ReferenceCheck {
  bool ok = true;
  std::vector<ReferenceCheckLine> lines;  ///< checked entries only (metadata skipped)
  std::size_t failures() const;
};

/// Check every non-metadata entry of `ref` against `metrics` (rules above). A key that names no
/// metric fails with measured "unknown key".
ReferenceCheck check_reference(const Reference& ref, const RunMetrics& metrics);

}  // namespace tearlab::validation
