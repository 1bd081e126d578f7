#include "io/spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <toml++/toml.h>

namespace tearlab::io {

std::string unit_of(Dim d, bool si) {
  switch (d) {
    case Dim::None: return "-";
    case Dim::Length: return si ? "m" : "h";
    case Dim::Stress: return si ? "Pa" : "E";
    case Dim::Density: return si ? "kg/m^3" : "rho";
    case Dim::Velocity: return si ? "m/s" : "c";
    case Dim::Time: return si ? "s" : "h/c";
    case Dim::Angle: return "deg";
    case Dim::Strain: return "1";
    case Dim::Stiffness: return si ? "Pa" : "E";
    case Dim::Ratio: return "1";
    case Dim::Force: return si ? "N" : "E h^2";
    case Dim::LineForce: return si ? "N/m" : "E h";
    case Dim::BodyForce: return si ? "N/m^3" : "E/h";
  }
  return "-";
}

namespace {
// The message of a SpecError is one line: control characters that come from the input (a key
// or a string value with a newline in it, a file name) are written as C escapes.
std::string one_line(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') o += "\\n";
    else if (ch == '\r') o += "\\r";
    else if (ch == '\t') o += "\\t";
    else if (u < 0x20 || u == 0x7f) o += fmt::format("\\x{:02x}", u);
    else o += ch;
  }
  return o;
}
}  // namespace

SpecError::SpecError(std::string file, int line, std::string key, std::string reason)
    : std::runtime_error([&] {
        std::string loc = file;
        if (line > 0) loc += fmt::format(":{}", line);
        if (key.empty()) return one_line(fmt::format("{}: {}", loc, reason));
        return one_line(fmt::format("{}: key '{}': {}", loc, key, reason));
      }()),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

// ------------------------------------------------------------------ Resolved
namespace {
template <class T>
const T& get_as(const std::map<std::string, Value>& m, const std::string& p) {
  auto it = m.find(p);
  if (it == m.end()) throw std::logic_error("scenario key not declared: " + p);
  const T* v = std::get_if<T>(&it->second);
  if (!v) throw std::logic_error("scenario key has another type: " + p);
  return *v;
}
}  // namespace

bool Resolved::get_bool(const std::string& p) const { return get_as<bool>(values, p); }
std::int64_t Resolved::get_int(const std::string& p) const { return get_as<std::int64_t>(values, p); }
double Resolved::get_double(const std::string& p) const { return get_as<double>(values, p); }
const std::string& Resolved::get_string(const std::string& p) const {
  return get_as<std::string>(values, p);
}
const std::vector<double>& Resolved::get_vec(const std::string& p) const {
  return get_as<std::vector<double>>(values, p);
}
const std::vector<std::string>& Resolved::get_list(const std::string& p) const {
  return get_as<std::vector<std::string>>(values, p);
}
int Resolved::line(const std::string& p) const {
  auto it = lines.find(p);
  return it == lines.end() ? 0 : it->second;
}
bool Resolved::from_user(const std::string& p) const {
  auto it = user.find(p);
  return it != user.end() && it->second;
}

// ------------------------------------------------------------------ helpers
namespace {

std::size_t levenshtein(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string last_component(const std::string& p) {
  auto k = p.rfind('.');
  return k == std::string::npos ? p : p.substr(k + 1);
}

std::string type_name(ValueType t) {
  switch (t) {
    case ValueType::Bool: return "a boolean";
    case ValueType::Int: return "an integer";
    case ValueType::Double: return "a number";
    case ValueType::String: return "a string";
    case ValueType::Enum: return "a string";
    case ValueType::Vec3: return "an array of 3 numbers";
    case ValueType::StringList: return "an array of strings";
    case ValueType::Numbers: return "a number or an array of numbers";
  }
  return "?";
}

std::string node_kind(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string fmt_num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:g}", v);
}

std::string range_text(const KeyDef& k) {
  const bool lo = k.min > -1e299, hi = k.max < 1e299;
  if (!lo && !hi) return "";
  std::string s;
  if (lo && hi)
    s = fmt::format("{}{}, {}{}", k.min_exclusive ? "(" : "[", fmt_num(k.min), fmt_num(k.max),
                    k.max_exclusive ? ")" : "]");
  else if (lo)
    s = fmt::format("{} {}", k.min_exclusive ? ">" : ">=", fmt_num(k.min));
  else
    s = fmt::format("{} {}", k.max_exclusive ? "<" : "<=", fmt_num(k.max));
  return s;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// Checks one number against the key's range; returns "" or the reason.
std::string check_range(const KeyDef& k, double v) {
  if (std::isnan(v)) return "must be a number, got nan";
  const bool below = k.min_exclusive ? !(v > k.min) : !(v >= k.min);
  const bool above = k.max_exclusive ? !(v < k.max) : !(v <= k.max);
  if (below || above)
    return fmt::format("value {} is out of range: must be {}", fmt_num(v), range_text(k));
  return "";
}

// Converts a TOML node to the key's type; throws SpecError.
Value convert(const KeyDef& k, const toml::node& n, const std::string& file, int line) {
  auto fail = [&](const std::string& why) -> SpecError { return SpecError(file, line, k.path, why); };
  auto wrong = [&]() {
    return fail(fmt::format("expected {}, got {}", type_name(k.type), node_kind(n)));
  };
  auto number = [&](const toml::node& x, double& out) {
    if (x.is_integer()) { out = static_cast<double>(*x.value<std::int64_t>()); return true; }
    if (x.is_floating_point()) { out = *x.value<double>(); return true; }
    return false;
  };
  switch (k.type) {
    case ValueType::Bool:
      if (!n.is_boolean()) throw wrong();
      return *n.value<bool>();
    case ValueType::Int: {
      if (!n.is_integer()) throw wrong();
      std::int64_t v = *n.value<std::int64_t>();
      if (auto r = check_range(k, static_cast<double>(v)); !r.empty()) throw fail(r);
      return v;
    }
    case ValueType::Double: {
      double v;
      if (!number(n, v)) throw wrong();
      if (auto r = check_range(k, v); !r.empty()) throw fail(r);
      return v;
    }
    case ValueType::String:
      if (!n.is_string()) throw wrong();
      return *n.value<std::string>();
    case ValueType::Enum: {
      if (!n.is_string()) throw wrong();
      std::string v = *n.value<std::string>();
      if (std::find(k.choices.begin(), k.choices.end(), v) == k.choices.end())
        throw fail(fmt::format("'{}' is not one of: {}", v, join(k.choices, ", ")));
      return v;
    }
    case ValueType::Vec3: {
      const toml::array* a = n.as_array();
      if (!a || a->size() != 3) throw wrong();
      std::vector<double> v(3);
      for (std::size_t i = 0; i < 3; ++i) {
        if (!number(*a->get(i), v[i])) throw wrong();
        if (auto r = check_range(k, v[i]); !r.empty()) throw fail(r);
      }
      return v;
    }
    case ValueType::StringList: {
      const toml::array* a = n.as_array();
      if (!a) throw wrong();
      std::vector<std::string> v;
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node* e = a->get(i);
        if (!e->is_string()) throw wrong();
        std::string s = *e->value<std::string>();
        if (!k.choices.empty() &&
            std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end())
          throw fail(fmt::format("'{}' is not one of: {}", s, join(k.choices, ", ")));
        if (std::find(v.begin(), v.end(), s) != v.end())
          throw fail(fmt::format("'{}' is listed twice", s));
        v.push_back(std::move(s));
      }
      return v;
    }
    case ValueType::Numbers: {
      std::vector<double> v(1);
      if (number(n, v[0])) {
        if (auto r = check_range(k, v[0]); !r.empty()) throw fail(r);
        return v;
      }
      const toml::array* a = n.as_array();
      if (!a || a->size() < 1 || a->size() > 3) throw wrong();
      v.resize(a->size());
      for (std::size_t i = 0; i < a->size(); ++i) {
        if (!number(*a->get(i), v[i])) throw wrong();
        if (auto r = check_range(k, v[i]); !r.empty()) throw fail(r);
      }
      return v;
    }
  }
  throw wrong();
}

}  // namespace

std::string value_to_toml(const Value& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      std::string s = fmt::format("{}", d);  // shortest round-trip
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(const std::string& s) const {
      std::ostringstream o;
      o << toml::value<std::string>(s);
      return o.str();
    }
    std::string operator()(const std::vector<double>& a) const {
      std::string s = "[";
      for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + (*this)(a[i]);
      return s + "]";
    }
    std::string operator()(const std::vector<std::string>& a) const {
      std::string s = "[";
      for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + (*this)(a[i]);
      return s + "]";
    }
  };
  return std::visit(V{}, v);
}

// ------------------------------------------------------------------ ASCII view of the TOML text
namespace {

// toml++ 3.3.0 (Debian 12) has undefined behaviour on some non-ASCII code points: its
// is_non_ascii_horizontal_whitespace() reaches __builtin_unreachable() for e.g. U+00A1-U+0499,
// U+2E0E-U+3207 and U+FB06-U+FEFE wherever the parser asks whether the character is whitespace
// (after '=', in table headers, after a line-ending backslash of a multi-line string, ...;
// upstream marzer/tomlplusplus#190, #295). The parser is therefore only ever given ASCII: this
// pass rewrites the text into an equivalent ASCII TOML document, line for line, so that the line
// numbers of messages are unchanged:
//   * in basic strings ("..." and """...""") every non-ASCII character becomes its escape
//     \uXXXX or \UXXXXXXXX (same value);
//   * a literal string ('...' or '''...''') that holds non-ASCII characters becomes the basic
//     string of the same value (\ and " escaped, the others as above);
//   * in comments non-ASCII characters become '?' (comments carry no value);
//   * a leading byte-order mark is dropped;
//   * anywhere else (bare keys, values) a non-ASCII character is an error, as it is in TOML, and
//     so are invalid UTF-8 and a backslash followed by a non-ASCII character.
// Throws SpecError naming the line.
class AsciiToml {
 public:
  AsciiToml(const std::string& text, const std::string& file) : t_(text), file_(file) {}

  std::string run() {
    out_.reserve(t_.size() + 16);
    if (t_.compare(0, 3, "\xEF\xBB\xBF") == 0) p_ = 3;
    while (p_ < t_.size()) {
      const char ch = t_[p_];
      if (ch == '#') {
        comment();
      } else if (ch == '"') {
        basic(starts("\"\"\""));
      } else if (ch == '\'') {
        literal(starts("'''"));
      } else if (static_cast<unsigned char>(ch) >= 0x80) {
        const std::uint32_t c = decode();
        throw error(fmt::format("TOML syntax error: character U+{:04X} outside a string or comment (keys and values "
                                "are ASCII; quote them)",
                                c));
      } else {
        put(ch);
      }
    }
    return out_;
  }

 private:
  bool starts(const char* s) const { return t_.compare(p_, std::char_traits<char>::length(s), s) == 0; }
  void put(char ch) {
    if (ch == '\n') ++line_;
    out_ += ch;
    ++p_;
  }
  SpecError error(const std::string& why) const { return SpecError(file_, line_, "", why); }

  // Decodes the UTF-8 sequence at p_ (strict: no overlong forms, surrogates or values above
  // U+10FFFF) and advances past it.
  std::uint32_t decode() {
    const auto b = [&](std::size_t i) { return p_ + i < t_.size() ? static_cast<unsigned char>(t_[p_ + i]) : 0u; };
    const unsigned b0 = b(0);
    int n = 0;
    std::uint32_t c = 0;
    unsigned lo = 0x80, hi = 0xBF;
    if (b0 >= 0xC2 && b0 <= 0xDF) {
      n = 1;
      c = b0 & 0x1F;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
      n = 2;
      c = b0 & 0x0F;
      if (b0 == 0xE0) lo = 0xA0;
      if (b0 == 0xED) hi = 0x9F;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
      n = 3;
      c = b0 & 0x07;
      if (b0 == 0xF0) lo = 0x90;
      if (b0 == 0xF4) hi = 0x8F;
    } else {
      throw error(fmt::format("invalid UTF-8 (byte 0x{:02X})", b0));
    }
    for (int i = 1; i <= n; ++i) {
      const unsigned bi = b(static_cast<std::size_t>(i));
      if (bi < (i == 1 ? lo : 0x80u) || bi > (i == 1 ? hi : 0xBFu))
        throw error(fmt::format("invalid UTF-8 (byte 0x{:02X} after 0x{:02X})", bi, b0));
      c = (c << 6) | (bi & 0x3F);
    }
    p_ += static_cast<std::size_t>(n) + 1;
    return c;
  }
  static std::string escape(std::uint32_t c) {
    return c <= 0xFFFF ? fmt::format("\\u{:04X}", c) : fmt::format("\\U{:08X}", c);
  }

  void comment() {
    while (p_ < t_.size() && t_[p_] != '\n') {
      if (static_cast<unsigned char>(t_[p_]) >= 0x80) {
        decode();
        out_ += '?';
      } else {
        put(t_[p_]);
      }
    }
  }

  // "..." or """...""" (p_ at the opening quote).
  void basic(bool multi) {
    out_.append(multi ? "\"\"\"" : "\"");
    p_ += multi ? 3 : 1;
    while (p_ < t_.size()) {
      const char ch = t_[p_];
      if (ch == '\\') {
        put(ch);
        if (p_ < t_.size()) {
          if (static_cast<unsigned char>(t_[p_]) >= 0x80)
            throw error("TOML syntax error: a backslash followed by a non-ASCII character is no escape sequence");
          put(t_[p_]);
        }
      } else if (ch == '"') {
        if (!multi) {
          put(ch);
          return;
        }
        std::size_t n = 0;
        while (p_ + n < t_.size() && t_[p_ + n] == '"') ++n;
        for (std::size_t i = 0; i < n; ++i) put('"');
        if (n >= 3) return;  // the closing delimiter (up to two quotes before it belong to the string)
      } else if (ch == '\n' && !multi) {
        return;  // unterminated: the TOML parser reports it
      } else if (static_cast<unsigned char>(ch) >= 0x80) {
        out_ += escape(decode());
      } else {
        put(ch);
      }
    }
  }

  // '...' or '''...''' (p_ at the opening quote): copied as it is when ASCII, else rewritten as
  // the basic string of the same value.
  void literal(bool multi) {
    const std::size_t open = multi ? 3 : 1;
    std::size_t q = p_ + open, end = std::string::npos, close = 0;
    while (q < t_.size()) {
      if (t_[q] == '\'') {
        if (!multi) {
          end = q;
          close = 1;
          break;
        }
        std::size_t n = 0;
        while (q + n < t_.size() && t_[q + n] == '\'') ++n;
        if (n >= 3) {
          end = q + n - 3;  // up to two quotes before the closing delimiter belong to the string
          close = 3;
          break;
        }
        q += n;
        continue;
      }
      if (t_[q] == '\n' && !multi) break;
      ++q;
    }
    if (end == std::string::npos) end = q;  // unterminated: copied for the TOML parser to report
    bool ascii = true;
    for (std::size_t i = p_ + open; i < end && ascii; ++i) ascii = static_cast<unsigned char>(t_[i]) < 0x80;
    if (ascii) {
      while (p_ < end + close) put(t_[p_]);
      return;
    }
    out_.append(multi ? "\"\"\"" : "\"");
    p_ += open;
    while (p_ < end) {
      const char ch = t_[p_];
      if (ch == '\\' || ch == '"') {
        out_ += '\\';
        put(ch);
      } else if (static_cast<unsigned char>(ch) >= 0x80) {
        out_ += escape(decode());
      } else {
        put(ch);
      }
    }
    if (close > 0) out_.append(multi ? "\"\"\"" : "\"");
    p_ = end + close;
  }

  const std::string& t_;
  const std::string& file_;
  std::string out_;
  std::size_t p_ = 0;
  int line_ = 1;
};

}  // namespace

// ------------------------------------------------------------------ Spec
Spec::Spec(std::vector<KeyDef> keys, std::vector<TableArrayDef> arrays)
    : keys_(std::move(keys)), arrays_(std::move(arrays)) {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (!index_.emplace(keys_[i].path, i).second)
      throw std::logic_error("scenario spec declares a key twice: " + keys_[i].path);
  }
  for (const auto& a : arrays_)
    if (index_.count(a.path)) throw std::logic_error("scenario spec declares a key and an array: " + a.path);
}

const KeyDef* Spec::find(const std::string& path) const {
  auto it = index_.find(path);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

std::string Spec::suggest(const std::string& path) const {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  const std::string last = last_component(path);
  for (const auto& k : keys_) {
    std::size_t d = std::min(levenshtein(path, k.path), levenshtein(last, last_component(k.path)) + 1);
    if (d < best_d) { best_d = d; best = k.path; }
  }
  const std::size_t tol = std::max<std::size_t>(2, last.size() / 3);
  return best_d <= tol ? best : std::string();
}

Resolved Spec::resolve(const std::string& toml_text, const std::string& file,
                       const std::vector<std::string>& overrides) const {
  toml::table root;
  const std::string ascii = AsciiToml(toml_text, file).run();
  try {
    root = toml::parse(std::string_view(ascii), std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw SpecError(file, static_cast<int>(e.source().begin.line), "",
                    fmt::format("TOML syntax error: {}", e.description()));
  }

  // Table paths that may legitimately appear: every proper prefix of a key path.
  std::set<std::string> tables;
  for (const auto& k : keys_) {
    for (std::size_t p = k.path.find('.'); p != std::string::npos; p = k.path.find('.', p + 1))
      tables.insert(k.path.substr(0, p));
  }

  for (const auto& a : arrays_)
    for (std::size_t p = a.path.find('.'); p != std::string::npos; p = a.path.find('.', p + 1))
      tables.insert(a.path.substr(0, p));

  Resolved r;
  for (const auto& k : keys_) {
    r.values[k.path] = k.def;
    r.lines[k.path] = 0;
    r.user[k.path] = false;
  }

  auto unknown = [&](const std::string& path, int line, bool is_table) {
    std::string hint;
    if (is_table) {
      std::size_t best = 3;
      for (const auto& t : tables)
        if (std::size_t d = levenshtein(path, t); d < best) { best = d; hint = t; }
    } else {
      hint = suggest(path);
    }
    std::string why = is_table ? "unknown table" : "unknown key";
    if (!hint.empty()) why += fmt::format(" (did you mean '{}'?)", hint);
    return SpecError(file, line, path, why);
  };

  for (const auto& a : arrays_) {
    r.arrays[a.path];
    r.array_lines[a.path];
  }
  // One [[path]] array: every element a table of the declared keys, the required ones set.
  auto read_array = [&](const TableArrayDef& a, const toml::node& node, int line) {
    const toml::array* arr = node.as_array();
    if (!arr || !arr->is_array_of_tables())
      throw SpecError(file, line, a.path, "must be an array of tables ([[" + a.path + "]] entries)");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *arr->get(i)->as_table();
      const std::string name = fmt::format("{}[{}]", a.path, i + 1);
      const int eline = static_cast<int>(t.source().begin.line);
      Resolved e;
      for (const auto& k : a.members) {
        e.values[k.path] = k.def;
        e.lines[k.path] = 0;
        e.user[k.path] = false;
      }
      for (auto&& [key, v] : t) {
        const std::string kname(key.str());
        const int kline = static_cast<int>(v.source().begin.line);
        const KeyDef* def = nullptr;
        for (const auto& k : a.members)
          if (k.path == kname) def = &k;
        if (!def) {
          std::string hint;
          std::size_t best = 3;
          for (const auto& k : a.members)
            if (std::size_t d = levenshtein(kname, k.path); d < best) {
              best = d;
              hint = k.path;
            }
          std::vector<std::string> names;
          for (const auto& k : a.members) names.push_back(k.path);
          throw SpecError(file, kline, name + "." + kname,
                          hint.empty() ? fmt::format("unknown key (an entry has: {})", join(names, ", "))
                                       : fmt::format("unknown key (did you mean '{}'?)", hint));
        }
        KeyDef named = *def;
        named.path = name + "." + kname;
        e.values[kname] = convert(named, v, file, kline);
        e.lines[kname] = kline;
        e.user[kname] = true;
      }
      for (const auto& req : a.required)
        if (!e.user[req]) throw SpecError(file, eline, name + "." + req, "missing: every entry sets it");
      r.arrays[a.path].push_back(std::move(e));
      r.array_lines[a.path].push_back(eline);
    }
  };

  // Walk the document; the first problem wins (one clear message).
  std::function<void(const toml::table&, const std::string&)> walk =
      [&](const toml::table& t, const std::string& prefix) {
        for (auto&& [key, node] : t) {
          const std::string path = prefix.empty() ? std::string(key.str())
                                                  : prefix + "." + std::string(key.str());
          const int line = static_cast<int>(node.source().begin.line);
          const KeyDef* def = find(path);
          const TableArrayDef* arr = nullptr;
          for (const auto& a : arrays_)
            if (a.path == path) arr = &a;
          if (arr) {
            read_array(*arr, node, line);
            continue;
          }
          if (node.is_table()) {
            if (def) throw SpecError(file, line, path, fmt::format("expected {}, got a table", type_name(def->type)));
            if (!tables.count(path)) throw unknown(path, line, true);
            walk(*node.as_table(), path);
            continue;
          }
          if (!def) {
            if (tables.count(path))
              throw SpecError(file, line, path, "must be a table ([" + path + "])");
            throw unknown(path, line, false);
          }
          r.values[path] = convert(*def, node, file, line);
          r.lines[path] = line;
          r.user[path] = true;
        }
      };
  walk(root, "");

  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SpecError("--set", 0, o, "expected section.key=value");
    std::string path = o.substr(0, eq), text = o.substr(eq + 1);
    path.erase(0, path.find_first_not_of(" \t"));
    path.erase(path.find_last_not_of(" \t") + 1);
    const KeyDef* def = find(path);
    if (!def) {
      std::string hint = suggest(path);
      throw SpecError("--set", 0, path,
                      "unknown key" + (hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
    toml::table t;
    bool parsed = true;
    try {
      t = toml::parse(std::string_view(AsciiToml("v = " + text, "--set").run()), std::string_view("--set"));
    } catch (const toml::parse_error&) {
      parsed = false;
    } catch (const SpecError&) {
      parsed = false;  // not ASCII TOML: a bare word
    }
    if (!parsed) {
      if (def->type == ValueType::String || def->type == ValueType::Enum)
        t = toml::table{{"v", text}};
      else
        throw SpecError("--set", 0, path,
                        fmt::format("cannot read '{}' as {}", text, type_name(def->type)));
    }
    r.values[path] = convert(*def, *t.get("v"), "--set", 0);
    r.lines[path] = 0;
    r.user[path] = true;
  }
  return r;
}

std::string Spec::to_toml(const Resolved& r, bool si, const std::string& header) const {
  std::ostringstream o;
  o << header;
  // Group keys by table, in declaration order of first appearance.
  std::vector<std::string> order;
  std::map<std::string, std::vector<const KeyDef*>> by_table;
  for (const auto& k : keys_) {
    auto p = k.path.rfind('.');
    std::string table = p == std::string::npos ? "" : k.path.substr(0, p);
    if (!by_table.count(table)) order.push_back(table);
    by_table[table].push_back(&k);
  }
  for (const auto& t : order) {
    if (!t.empty()) o << "\n[" << t << "]\n";
    for (const KeyDef* k : by_table[t]) {
      std::string unit = unit_of(k->dim, si);
      o << fmt::format("{} = {}", last_component(k->path), value_to_toml(r.values.at(k->path)));
      o << fmt::format("  # [{}]{} {}\n", unit, r.from_user(k->path) ? "" : " (default)", k->doc);
    }
  }
  // arrays of tables: the keys each entry set (the others take their defaults when read again)
  for (const auto& a : arrays_) {
    const auto it = r.arrays.find(a.path);
    if (it == r.arrays.end()) continue;
    for (const Resolved& e : it->second) {
      o << "\n[[" << a.path << "]]\n";
      for (const auto& k : a.members)
        if (e.from_user(k.path)) o << fmt::format("{} = {}\n", k.path, value_to_toml(e.values.at(k.path)));
    }
  }
  return o.str();
}

std::string Spec::to_markdown(const std::string& title, const std::string& intro) const {
  std::ostringstream o;
  o << "# " << title << "\n\n" << intro << "\n";
  std::string current;
  for (const auto& k : keys_) {
    auto p = k.path.rfind('.');
    std::string table = p == std::string::npos ? "" : k.path.substr(0, p);
    if (table != current) {
      current = table;
      o << "\n## [" << table << "]\n\n";
      o << "| key | type | default | unit (non-dim / SI) | allowed | description |\n";
      o << "|---|---|---|---|---|---|\n";
    }
    std::string allowed = range_text(k);
    if (!k.choices.empty()) allowed = join(k.choices, " \\| ");
    std::string type;
    switch (k.type) {
      case ValueType::Bool: type = "bool"; break;
      case ValueType::Int: type = "integer"; break;
      case ValueType::Double: type = "float"; break;
      case ValueType::String: type = "string"; break;
      case ValueType::Enum: type = "enum"; break;
      case ValueType::Vec3: type = "[x, y, z]"; break;
      case ValueType::StringList: type = "list of strings"; break;
      case ValueType::Numbers: type = "number or [numbers]"; break;
    }
    std::string def = value_to_toml(k.def);
    std::string unit = unit_of(k.dim, false) + " / " + unit_of(k.dim, true);
    o << fmt::format("| `{}` | {} | `{}` | {} | {} | {} |\n", last_component(k.path), type, def,
                     unit, allowed, k.doc);
  }
  for (const auto& a : arrays_) {
    o << "\n## [[" << a.path << "]]\n\n" << a.doc << "\n\n";
    o << "| key | type | default | unit (non-dim / SI) | allowed | description |\n";
    o << "|---|---|---|---|---|---|\n";
    for (const auto& k : a.members) {
      std::string allowed = range_text(k);
      if (!k.choices.empty()) allowed = join(k.choices, " \\| ");
      std::string type = k.type == ValueType::Enum         ? "enum"
                         : k.type == ValueType::String     ? "string"
                         : k.type == ValueType::Vec3       ? "[x, y, z]"
                         : k.type == ValueType::StringList ? "list of strings"
                         : k.type == ValueType::Numbers    ? "number or [numbers]"
                                                           : "number";
      const bool req = std::find(a.required.begin(), a.required.end(), k.path) != a.required.end();
      o << fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.path, type,
                       req ? "required" : "`" + value_to_toml(k.def) + "`",
                       unit_of(k.dim, false) + " / " + unit_of(k.dim, true), allowed, k.doc);
    }
  }
  return o.str();
}

}  // namespace tearlab::io
