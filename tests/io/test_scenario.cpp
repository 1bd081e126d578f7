// Scenario spec: defaults, shipped scenarios, overrides, the bad-input corpus, docs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/scenario.hpp"

namespace fs = std::filesystem;
using tearlab::io::load_scenario;
using tearlab::io::parse_scenario;
using tearlab::io::SpecError;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Scenario, EmptyFileIsThePapersBrittleCylinder) {
  const auto s = parse_scenario("", "empty.toml");
  EXPECT_DOUBLE_EQ(s.sheet.length, 1280);
  EXPECT_DOUBLE_EQ(s.sheet.width, 320);
  EXPECT_DOUBLE_EQ(s.sheet.thickness, 1);
  EXPECT_EQ(s.tool.shape, "cylinder");
  EXPECT_DOUBLE_EQ(s.tool.diameter, 100);
  EXPECT_DOUBLE_EQ(s.tool.friction, 0.25);
  EXPECT_DOUBLE_EQ(s.material.fracture_strain, 0.4);
  EXPECT_TRUE(std::isinf(s.material.yield_strain));
  EXPECT_EQ(s.sheet.clamped, (std::vector<std::string>{"y0", "y1"}));
  EXPECT_EQ(s.solver_kind, "lattice");
  EXPECT_EQ(s.output.directory, "out/empty");
  EXPECT_FALSE(s.resolved.from_user("sheet.length"));
}

TEST(Scenario, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(TEARLAB_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_scenario(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST(Scenario, UnknownSubTableRejected) {
  try {
    parse_scenario("[sheet.x]\n", "a.toml");
    FAIL();
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "sheet.x");
    EXPECT_EQ(e.line(), 1);
  }
}

TEST(Scenario, IntegersAcceptedForFloatsAndLinesRecorded) {
  const auto s = parse_scenario("[sheet]\nlength = 500\n\nwidth = 400.0\n", "a.toml");
  EXPECT_DOUBLE_EQ(s.sheet.length, 500);
  EXPECT_EQ(s.resolved.line("sheet.length"), 2);
  EXPECT_EQ(s.resolved.line("sheet.width"), 4);
  EXPECT_TRUE(s.resolved.from_user("sheet.width"));
}

TEST(Scenario, OverridesFromTheCommandLine) {
  const auto s = parse_scenario("[sheet]\nlength = 500.0\n", "a.toml",
                                {"sheet.length=700", "solver.kind=fem", "tool.start=[-60.0, 0.0, 0.0]",
                                 "sheet.clamped=[\"x1\"]", "material.yield_strain = 0.1"});
  EXPECT_DOUBLE_EQ(s.sheet.length, 700);
  EXPECT_EQ(s.solver_kind, "fem");
  EXPECT_DOUBLE_EQ(s.tool.start[0], -60);
  EXPECT_EQ(s.sheet.clamped, (std::vector<std::string>{"x1"}));
  EXPECT_DOUBLE_EQ(s.material.yield_strain, 0.1);
}

TEST(Scenario, BadOverrides) {
  auto key_of = [](std::vector<std::string> o) {
    try {
      parse_scenario("", "a.toml", o);
    } catch (const SpecError& e) {
      return e.key() + "|" + e.what();
    }
    return std::string("no error");
  };
  EXPECT_NE(key_of({"sheet.lenght=3"}).find("did you mean 'sheet.length'"), std::string::npos);
  EXPECT_EQ(key_of({"sheet.length=abc"}).rfind("sheet.length|", 0), 0u);
  EXPECT_EQ(key_of({"sheet.length=-3"}).rfind("sheet.length|", 0), 0u);
  EXPECT_EQ(key_of({"novalue"}).rfind("novalue|", 0), 0u);
  EXPECT_EQ(key_of({"solver.kind=spectral"}).rfind("solver.kind|", 0), 0u);
}

TEST(Scenario, DidYouMean) {
  try {
    parse_scenario("[sheet]\nthikness = 1.0\n", "f.toml");
    FAIL();
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "sheet.thikness");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("did you mean 'sheet.thickness'"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("f.toml:2: key 'sheet.thikness'", 0), 0u) << e.what();
  }
}

// Every file of the corpus names the key its error must name in a first-line comment
// "# expect-key: KEY" ("-" for errors of the file as a whole, e.g. TOML syntax).
TEST(Scenario, BadInputCorpus) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(TEARLAB_TEST_DATA) / "bad")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    SCOPED_TRACE(e.path().filename().string());
    const std::string text = slurp(e.path());
    const std::string tag = "# expect-key: ";
    ASSERT_EQ(text.rfind(tag, 0), 0u) << "corpus file lacks its expect-key line";
    const std::string expect = text.substr(tag.size(), text.find('\n') - tag.size());
    try {
      load_scenario(e.path().string());
      ADD_FAILURE() << "accepted a bad scenario";
    } catch (const SpecError& err) {
      const std::string msg = err.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
      EXPECT_NE(msg.find(e.path().string()), std::string::npos) << msg;
      if (expect != "-") {
        EXPECT_EQ(err.key(), expect) << msg;
        EXPECT_GT(err.line(), 0) << msg;
      } else {
        EXPECT_FALSE(err.reason().empty());
      }
    }
  }
  EXPECT_GE(n, 50);
}

TEST(Scenario, MissingFile) {
  try {
    load_scenario("/nonexistent/dir/x.toml");
    FAIL();
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.toml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

TEST(Scenario, ResolvedTomlReadsBackToTheSameScenario) {
  const auto a = load_scenario(std::string(TEARLAB_SOURCE_DIR) + "/scenarios/concertina_blade_small.toml",
                               {"material.E=2.5", "sheet.seed=7"});
  const std::string text = tearlab::io::resolved_toml(a);
  const auto b = parse_scenario(text, a.source_file);
  EXPECT_EQ(a.resolved.values, b.resolved.values);
  EXPECT_NE(text.find("# [E]"), std::string::npos);  // units column
}

// [[shell.support]] and [[shell.load]]: one entry per support and load, each with its group and
// value, read in file order; the resolved file writes them back.
TEST(Scenario, ShellSupportAndLoadArraysReadAndReadBack) {
  const auto a = load_scenario(std::string(TEARLAB_SOURCE_DIR) + "/scenarios/shell_pinched_hemisphere.toml");
  ASSERT_EQ(a.shell.supports.size(), 3u);
  ASSERT_EQ(a.shell.loads.size(), 2u);
  EXPECT_EQ(a.shell.supports[0].kind, "symmetry_y");
  EXPECT_EQ(a.shell.supports[0].group, "sym_y");
  EXPECT_EQ(a.shell.supports[2].kind, "fix");
  EXPECT_EQ(a.shell.supports[2].components, std::vector<std::string>{"z"});
  EXPECT_EQ(a.shell.loads[0].group, "A");
  EXPECT_EQ(a.shell.loads[0].value, (std::vector<double>{200.0, 0.0, 0.0}));
  EXPECT_EQ(a.shell.loads[1].group, "B");
  EXPECT_EQ(a.shell.loads[1].value, (std::vector<double>{0.0, -200.0, 0.0}));
  EXPECT_EQ(a.shell.loads[1].name, "shell.load[2]");
  EXPECT_GT(a.shell.loads[1].line, a.shell.loads[0].line);
  const auto b = parse_scenario(tearlab::io::resolved_toml(a), a.source_file);
  ASSERT_EQ(b.shell.loads.size(), 2u);
  ASSERT_EQ(b.shell.supports.size(), 3u);
  for (const char* which : {"shell.support", "shell.load"}) {
    const auto& ea = a.resolved.arrays.at(which);
    const auto& eb = b.resolved.arrays.at(which);
    ASSERT_EQ(ea.size(), eb.size()) << which;
    for (std::size_t i = 0; i < ea.size(); ++i) EXPECT_EQ(ea[i].values, eb[i].values) << which << " " << i;
  }
}

TEST(Scenario, DocsAreUpToDate) {
  const fs::path doc = fs::path(TEARLAB_SOURCE_DIR) / "docs" / "scenario.md";
  ASSERT_TRUE(fs::exists(doc)) << "run: tearlab spec --markdown > docs/scenario.md";
  EXPECT_EQ(slurp(doc), tearlab::io::scenario_markdown())
      << "docs/scenario.md is stale; regenerate with: build/apps/tearlab spec --markdown > docs/scenario.md";
}

TEST(Scenario, SpecIsComplete) {
  for (const auto& k : tearlab::io::scenario_spec().keys()) {
    SCOPED_TRACE(k.path);
    EXPECT_FALSE(k.doc.empty());
    EXPECT_NE(k.path.find('.'), std::string::npos);
  }
}

// A SpecError is one line whatever the input holds (control characters are escaped).
TEST(Scenario, MessagesStayOnOneLine) {
  for (const char* text : {"[sheet]\n\"len\\ngth\" = 1.0\n", "[sheet]\nclamped = [\"y0\\n\"]\n",
                           "[tool]\nshape = \"cyl\\r\\u0001inder\"\n", "[sheet]\nclamped = [\"\\ty0\"]\n"}) {
    SCOPED_TRACE(text);
    try {
      parse_scenario(text, "f.toml");
      ADD_FAILURE() << "accepted";
    } catch (const SpecError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find_first_of("\n\r\x01"), std::string::npos) << msg;
      EXPECT_EQ(msg.rfind("f.toml:2: key '", 0), 0u) << msg;
    }
  }
}

// The TOML parser (toml++ 3.3.0) is given ASCII only (io/spec.cpp): non-ASCII text keeps its
// value in every kind of string, is ignored in comments and refused, with its line, elsewhere.
TEST(Scenario, NonAsciiTextInStringsAndComments) {
  const std::string e_acute = "\xC3\xA9", gamma = "\xCE\xB3", cjk = "\xE3\x80\x81", emoji = "\xF0\x9F\x98\x80";
  const std::string text = "\xEF\xBB\xBF# \xCE\xB3 = fracture strain, \xC2\xA7 3\n"
                           "[output]\n"
                           "directory = \"r" + e_acute + "sultats/" + gamma + cjk + emoji + "\"\n"
                           "[solver.fem]\n"
                           "petsc_options = '''\n-a " + e_acute + "\\ 'x' ''\n" + gamma + "'''  # " + gamma + "\n"
                           "[sheet]\n"
                           "mesh_file = ''\n";
  const auto s = parse_scenario(text, "u.toml");
  EXPECT_EQ(s.output.directory, "r" + e_acute + "sultats/" + gamma + cjk + emoji);
  EXPECT_EQ(s.fem.petsc_options, "-a " + e_acute + "\\ 'x' ''\n" + gamma);
  EXPECT_EQ(s.resolved.line("solver.fem.petsc_options"), 5);
  // a literal string, and the line-ending backslash of a multi-line basic string (toml++ #190)
  EXPECT_EQ(parse_scenario("[output]\ndirectory = 'C:\\" + e_acute + "t\"e'\n", "u.toml").output.directory,
            "C:\\" + e_acute + "t\"e");
  EXPECT_EQ(parse_scenario("[output]\ndirectory = \"\"\"\\\n   \xC2\xA7x\"\"\"\n", "u.toml").output.directory, "\xC2\xA7x");
  // the round trip through the resolved file
  EXPECT_EQ(parse_scenario(tearlab::io::resolved_toml(s), "u.toml").resolved.values, s.resolved.values);
  // refused: outside strings, invalid UTF-8, an escape of a non-ASCII character
  const std::vector<std::pair<std::string, int>> bad = {
      {"[sheet]\nlength = " + e_acute + "\n", 2},
      {"[sheet]\n" + e_acute + " = 1\n", 2},
      {"[outp\xEF\xBB\xB6]\n", 1},
      {"\n\n[output]\ndirectory = \"a\xC3\"\n", 4},
      {"# \xED\xA0\x80 (a surrogate)\n", 1},
      {"[output]\ndirectory = \"\"\"\\" + e_acute + "\"\"\"\n", 2},
  };
  for (const auto& [t, line] : bad) {
    SCOPED_TRACE(t);
    try {
      parse_scenario(t, "u.toml");
      ADD_FAILURE() << "accepted";
    } catch (const SpecError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  // --set: a non-ASCII bare word is a string
  EXPECT_EQ(parse_scenario("", "u.toml", {"output.directory=" + e_acute}).output.directory, e_acute);
}

