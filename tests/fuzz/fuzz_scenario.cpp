// libFuzzer target of the scenario parser, io::parse_scenario (io/scenario.cpp, io/spec.cpp).
//
// Input: the text of a scenario file; lines after a line "#--set" (a TOML comment, so every
// scenario file is a valid input) are taken as --set overrides, one per line.
//
// The contract checked (io/scenario.hpp, io/spec.hpp):
//   * every input either gives a Scenario or throws io::SpecError, whose what() is one line;
//     any other exception escapes and aborts (libFuzzer reports it as a crash), as do crashes,
//     leaks and undefined behaviour (ASan/UBSan, -fno-sanitize-recover);
//   * an accepted scenario's resolved TOML (resolved_toml, the file every run writes) reads back
//     to the same values.
// Run by scripts/fuzz.sh (build-fuzz/, seeds from scenarios/ and tests/data/bad/, dictionary
// tests/fuzz/toml.dict plus the spec's keys printed by fuzz_dict).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "io/scenario.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  const std::string mark = "\n#--set\n";
  if (const std::size_t at = text.find(mark); at != std::string::npos) {
    std::size_t pos = at + mark.size();
    while (pos <= text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      if (end > pos) overrides.push_back(text.substr(pos, end - pos));
      pos = end + 1;
    }
    text.resize(at + 1);
  }
  tearlab::io::Scenario s;
  try {
    s = tearlab::io::parse_scenario(text, "fuzz.toml", overrides);
  } catch (const tearlab::io::SpecError& e) {
    const std::string msg = e.what();
    if (msg.find('\n') != std::string::npos || msg.find('\r') != std::string::npos)
      fail("SpecError message is not one line", msg);
    return 0;
  }
  const std::string resolved = tearlab::io::resolved_toml(s);
  try {
    const tearlab::io::Scenario again = tearlab::io::parse_scenario(resolved, "fuzz.toml");
    if (again.resolved.values != s.resolved.values) fail("resolved TOML reads back to other values", resolved);
  } catch (const tearlab::io::SpecError& e) {
    fail("resolved TOML of an accepted scenario is refused", std::string(e.what()) + "\n" + resolved);
  }
  return 0;
}
