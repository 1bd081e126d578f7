// Prints the libFuzzer dictionary entries of the scenario spec (io/scenario.cpp): every table
// header, key (full path and last component) and enum or list choice, one "..." entry a line.
// scripts/fuzz.sh appends them to tests/fuzz/toml.dict (TOML syntax), so that the dictionary
// follows the spec without being edited.
#include <cstdio>
#include <set>
#include <string>

#include "io/scenario.hpp"

namespace {
void entry(std::set<std::string>& seen, const std::string& s) {
  if (!seen.insert(s).second) return;
  std::string e = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') e += '\\';
    e += c;
  }
  std::printf("%s\"\n", e.c_str());
}
}  // namespace

int main() {
  std::set<std::string> seen;
  for (const auto& k : tearlab::io::scenario_spec().keys()) {
    for (std::size_t p = k.path.find('.'); p != std::string::npos; p = k.path.find('.', p + 1))
      entry(seen, "[" + k.path.substr(0, p) + "]");
    entry(seen, k.path);
    entry(seen, k.path.substr(k.path.rfind('.') + 1));
    for (const auto& c : k.choices) entry(seen, "\"" + c + "\"");
  }
  return 0;
}
