#pragma once
// Declarative specification of a configuration file (the scenario).
//
// Every key is declared once, with its type, default, physical dimension, allowed
// range and a one-line doc. The same table validates an input file, fills defaults,
// prints the resolved file and generates docs/scenario.md, so the three cannot drift.
//
// Keys are dotted paths ("sheet.thickness", "solver.lattice.damping"); the last
// component is the key, the rest names the (sub-)table it lives in.
//
// Arrays of tables ([[shell.load]] in TOML: several entries of one kind, each with its own values)
// are declared as a TableArrayDef: the keys of one entry (names relative to the entry) and which
// of them every entry must set. An entry's key is named path[i].key in messages, i counted from 1.
//
// Errors are reported as a single SpecError carrying file, line (0 when unknown),
// key and reason; `what()` is the full one-line message (control characters of the input, e.g. a
// newline in a key or a string value, are written as C escapes: \n, \r, \t, \xNN).

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace tearlab::io {

/// Numbers: a number or an array of 1 to 3 numbers, read as a list (its shape is checked by the
/// reader, which knows what the entry's kind needs).
enum class ValueType { Bool, Int, Double, String, Enum, Vec3, StringList, Numbers };

/// Physical dimension of a value; decides the unit printed for it (Force: E h^2 / N, LineForce:
/// force per length E h / N/m, BodyForce: force per volume E/h / N/m^3).
enum class Dim { None, Length, Stress, Density, Velocity, Time, Angle, Strain, Stiffness, Ratio, Force, LineForce, BodyForce };

/// Unit string of a dimension in the non-dimensional system (h = 1, E = 1, rho = 1)
/// or in SI. Angles are always in degrees.
std::string unit_of(Dim d, bool si);

using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                           std::vector<std::string>>;

struct KeyDef {
  std::string path;       ///< dotted path, e.g. "sheet.thickness"
  ValueType type;
  Value def;              ///< default value (type matches `type`)
  Dim dim = Dim::None;
  double min = -1e300;    ///< numeric range (Int, Double, each Vec3 component)
  double max = 1e300;
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  ///< Enum values, or allowed StringList items
  std::string doc;
};

class SpecError : public std::runtime_error {
 public:
  SpecError(std::string file, int line, std::string key, std::string reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string reason_;
};

/// A fully resolved configuration: one value per declared key.
class Resolved {
 public:
  bool get_bool(const std::string& path) const;
  std::int64_t get_int(const std::string& path) const;
  double get_double(const std::string& path) const;
  const std::string& get_string(const std::string& path) const;
  const std::vector<double>& get_vec(const std::string& path) const;
  const std::vector<std::string>& get_list(const std::string& path) const;
  /// Line in the source file where the key was set (0: default or command line).
  int line(const std::string& path) const;
  bool from_user(const std::string& path) const;  ///< set in the file or by --set

  std::map<std::string, Value> values;
  std::map<std::string, int> lines;
  std::map<std::string, bool> user;
  /// Arrays of tables: per declared array path, its entries in file order, each resolved over the
  /// entry's keys (relative names); the line of each entry's [[path]] header in `array_lines`.
  std::map<std::string, std::vector<Resolved>> arrays;
  std::map<std::string, std::vector<int>> array_lines;
};

/// An array of tables: `path` (e.g. "shell.load"), the keys of one entry (KeyDef::path is the
/// name within the entry, e.g. "kind"), those every entry must set, and a description.
struct TableArrayDef {
  std::string path;
  std::vector<KeyDef> members;
  std::vector<std::string> required;
  std::string doc;
};

class Spec {
 public:
  explicit Spec(std::vector<KeyDef> keys, std::vector<TableArrayDef> arrays = {});
  const std::vector<KeyDef>& keys() const { return keys_; }
  const std::vector<TableArrayDef>& arrays() const { return arrays_; }
  const KeyDef* find(const std::string& path) const;

  /// Parses TOML text (`file` is used in messages only), applies the overrides
  /// ("section.key=value", value in TOML syntax; bare words are taken as strings),
  /// checks every key against the spec, fills defaults. Throws SpecError.
  Resolved resolve(const std::string& toml_text, const std::string& file,
                   const std::vector<std::string>& overrides) const;

  /// The resolved configuration as a commented TOML document (every key, grouped by table).
  std::string to_toml(const Resolved& r, bool si, const std::string& header) const;
  /// Markdown reference of every key (docs/scenario.md).
  std::string to_markdown(const std::string& title, const std::string& intro) const;

  /// Closest declared path to `path` (Levenshtein distance on the full path and on the
  /// last component), or "" when nothing is close.
  std::string suggest(const std::string& path) const;

 private:
  std::vector<KeyDef> keys_;
  std::vector<TableArrayDef> arrays_;
  std::map<std::string, std::size_t> index_;
};

/// Text of a value as TOML would write it.
std::string value_to_toml(const Value& v);

}  // namespace tearlab::io
