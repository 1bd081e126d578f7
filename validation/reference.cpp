#include "validation/reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "io/json_summary.hpp"

namespace tearlab::validation {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

bool parse_double(const std::string& s, double& v) {
  if (s == "none") {
    v = kNaN;
    return true;
  }
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

std::string tolerance_text(const ReferenceEntry& e) {
  switch (e.kind) {
    case ToleranceKind::metadata: return "";
    case ToleranceKind::exact: return "exact";
    case ToleranceKind::absolute: return fmt::format("abs {:g}", e.tolerance);
    case ToleranceKind::relative: return fmt::format("rel {:g}", e.tolerance);
  }
  return "";
}

std::string format_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string("none"); }

}  // namespace

std::string Reference::value(const std::string& key) const {
  for (const auto& e : entries)
    if (e.key == key) return e.value;
  return "";
}

Reference parse_reference(const std::string& text, const std::string& file) {
  Reference r;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  auto fail = [&](const std::string& why) { throw std::runtime_error(fmt::format("{}:{}: {}", file, no, why)); };
  while (std::getline(in, line)) {
    ++no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      if (r.entries.empty()) r.comments.push_back(trim(t.substr(1)));
      continue;
    }
    const auto eq = t.find('=');
    if (eq == std::string::npos) fail("expected 'KEY = VALUE [exact | abs X | rel X]'");
    ReferenceEntry e;
    e.key = trim(t.substr(0, eq));
    if (e.key.empty()) fail("empty key");
    std::istringstream rest(t.substr(eq + 1));
    std::vector<std::string> tok;
    for (std::string w; rest >> w;) tok.push_back(w);
    if (tok.empty()) fail(fmt::format("key '{}' has no value", e.key));
    const std::size_t n = tok.size();
    if (n >= 3 && (tok[n - 2] == "abs" || tok[n - 2] == "rel")) {
      double x = 0.0;
      if (!parse_double(tok[n - 1], x) || !(x >= 0.0))
        fail(fmt::format("key '{}': tolerance '{}' is not a number >= 0", e.key, tok[n - 1]));
      e.kind = tok[n - 2] == "abs" ? ToleranceKind::absolute : ToleranceKind::relative;
      e.tolerance = x;
      tok.resize(n - 2);
      if (tok.size() != 1) fail(fmt::format("key '{}': a checked value is one word", e.key));
      double v = 0.0;
      if (!parse_double(tok[0], v)) fail(fmt::format("key '{}': value '{}' is not a number", e.key, tok[0]));
    } else if (n >= 2 && tok[n - 1] == "exact") {
      e.kind = ToleranceKind::exact;
      tok.resize(n - 1);
      if (tok.size() != 1) fail(fmt::format("key '{}': a checked value is one word", e.key));
    }
    std::string v;
    for (std::size_t i = 0; i < tok.size(); ++i) v += (i ? " " : "") + tok[i];
    e.value = v;
    r.entries.push_back(std::move(e));
  }
  return r;
}

Reference read_reference(const std::filesystem::path& path) {
  return parse_reference(io::read_file_bytes(path), path.string());
}

std::string format_reference(const Reference& ref) {
  std::string s;
  for (const auto& c : ref.comments) s += c.empty() ? "#\n" : "# " + c + "\n";
  std::size_t w = 0, wv = 0;
  for (const auto& e : ref.entries) {
    w = std::max(w, e.key.size());
    if (e.kind != ToleranceKind::metadata) wv = std::max(wv, e.value.size());
  }
  for (const auto& e : ref.entries) {
    if (e.kind == ToleranceKind::metadata)
      s += fmt::format("{:<{}} = {}\n", e.key, w, e.value);
    else
      s += fmt::format("{:<{}} = {:<{}}  {}\n", e.key, w, e.value, wv, tolerance_text(e));
  }
  return s;
}

void write_reference(const std::filesystem::path& path, const Reference& ref) {
  io::atomic_write_file(path, format_reference(ref));
}

std::string MeasuredValue::formatted() const {
  if (!found) return "unknown key";
  return is_text ? text : format_number(number);
}

MeasuredValue measured_value(const RunMetrics& m, const std::string& key) {
  MeasuredValue v;
  if (key == "morphology") {
    v.found = v.is_text = true;
    v.text = to_string(m.morphology.label);
    return v;
  }
  for (const auto& f : flat_metrics(m))
    if (f.name == key) {
      v.found = true;
      v.number = f.value;
      return v;
    }
  return v;
}

std::vector<ReferenceEntry> reference_keys(const RunMetrics& m) {
  auto e = [](const char* key, ToleranceKind k, double tol) { return ReferenceEntry{key, "", k, tol}; };
  using K = ToleranceKind;
  const bool single = m.crack_count <= 1;
  std::vector<ReferenceEntry> keys = {e("morphology", K::exact, 0.0),
                                      e("crack.count", K::absolute, single ? 0.0 : 1.0),
                                      e("crack.total_length", K::relative, single ? 0.25 : 0.5)};
  switch (m.morphology.label) {
    case Morphology::oscillatory:
      keys.push_back(e("oscillation.wavelength", K::relative, m.oscillation.side_changes >= 4 ? 0.5 : 1.0));
      keys.push_back(e("oscillation.amplitude", K::relative, 0.5));
      break;
    case Morphology::two_crack_tongue:
    case Morphology::concertina:
      keys.push_back(e("tongue.mean_width", K::relative, 0.35));
      keys.push_back(e("concertina.fold_wavelength", K::relative, 0.5));
      break;
    case Morphology::petals: keys.push_back(e("petals.count", K::absolute, 0.0)); break;
    case Morphology::straight:
    case Morphology::no_crack: break;
  }
  keys.push_back(e("force.peak_push", K::relative, 0.25));
  keys.push_back(e("force.mean_push", K::relative, 0.2));
  keys.push_back(e("toughness.Gamma", K::relative, single ? 0.35 : 0.5));
  return keys;
}

Reference make_reference(const RunMetrics& m, const std::vector<std::pair<std::string, std::string>>& metadata) {
  Reference r;
  r.comments = {"tearlab golden reference: the expected outcome of one quick validation case (docs/validation.md).",
                "Checked by `tearlab validate --quick --check-reference` (ctest label validate); regenerated,",
                "after reviewing the change, by `tearlab validate --quick --update-reference`.",
                "Lines: KEY = VALUE [exact | abs X | rel X]; no tolerance: metadata; VALUE none: undefined."};
  for (const auto& [k, v] : metadata) r.entries.push_back({k, v, ToleranceKind::metadata, 0.0});
  for (auto e : reference_keys(m)) {
    e.value = measured_value(m, e.key).formatted();
    r.entries.push_back(std::move(e));
  }
  return r;
}

std::size_t ReferenceCheck::failures() const {
  return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [](const auto& l) { return !l.ok; }));
}

ReferenceCheck check_reference(const Reference& ref, const RunMetrics& m) {
  ReferenceCheck c;
  for (const auto& e : ref.entries) {
    if (e.kind == ToleranceKind::metadata) continue;
    ReferenceCheckLine l;
    l.key = e.key;
    l.expected = e.value;
    l.tolerance = tolerance_text(e);
    const MeasuredValue mv = measured_value(m, e.key);
    l.measured = mv.formatted();
    if (!mv.found) {
      l.ok = false;
    } else if (mv.is_text) {
      l.ok = mv.text == e.value;
    } else {
      double expected = kNaN;
      if (!parse_double(e.value, expected)) {
        l.ok = false;
      } else if (std::isnan(expected) || std::isnan(mv.number)) {
        l.ok = std::isnan(expected) && std::isnan(mv.number);
      } else {
        const double diff = std::abs(mv.number - expected);
        switch (e.kind) {
          case ToleranceKind::exact: l.ok = mv.number == expected; break;
          case ToleranceKind::absolute: l.ok = diff <= e.tolerance * (1.0 + 1e-12) + 1e-12; break;
          case ToleranceKind::relative: l.ok = diff <= e.tolerance * std::abs(expected) * (1.0 + 1e-12); break;
          case ToleranceKind::metadata: l.ok = true; break;
        }
      }
    }
    c.ok = c.ok && l.ok;
    c.lines.push_back(std::move(l));
  }
  return c;
}

}  // namespace tearlab::validation
