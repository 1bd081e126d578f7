// `tearlab render` as a user runs it on a machine without a display (ctest runs without DISPLAY,
// so every render here goes through the re-execution under xvfb-run): pictures of a lattice and
// of a FEM run directory, a frame sequence, and one clear line with exit code 2 for bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "io/json_summary.hpp"
#include "tests/app/cli_harness.hpp"
#include "io/vtk_writer.hpp"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

namespace fs = std::filesystem;

namespace {

using tearlab::test::slurp;
using Result = tearlab::test::CliResult;

// Runs `ENV tearlab ARGS` (ENV: by default without a display, as on a headless machine).
Result run_cli(const std::string& args, const fs::path& scratch, const std::string& env = "env -u DISPLAY") {
  return tearlab::test::run_cli(args, scratch, env);
}

fs::path scratch_dir(const std::string& name) { return tearlab::test::scratch_dir("render", name); }

// The tiny tearing geometry of the resume tests: a 60h x 24h sheet, D = 8h, 10 h of travel.
std::string tiny_run(const std::string& solver, const fs::path& out) {
  return "run " + std::string(TEARLAB_SOURCE_DIR) + "/scenarios/brittle_cylinder_small.toml --set solver.kind=" +
         solver +
         " --set sheet.length=60 --set sheet.width=24 --set sheet.notch_length=10 --set tool.diameter=8"
         " --set tool.start=[-4.5,0,0] --set tool.travel=10 --set output.frame_interval=5"
         " --set solver.fem.mesh_size=3 --set solver.fem.band_size=1.5 --threads 1 --quiet --out " +
         out.string();
}

struct Picture {
  int width = 0, height = 0;
  double non_background = 0;  // fraction of pixels that are not the white background
  std::size_t colours = 0;    // distinct colours (quantised to 4 bits a channel)
  double reddish = 0;         // fraction of pixels with red well above blue (high energy)
  double bluish = 0;          // fraction with blue well above red (low energy)
};

Picture read_png(const fs::path& file) {
  Picture p;
  vtkNew<vtkPNGReader> r;
  if (!r->CanReadFile(file.c_str())) return p;
  r->SetFileName(file.c_str());
  r->Update();
  vtkImageData* img = r->GetOutput();
  int dim[3];
  img->GetDimensions(dim);
  p.width = dim[0];
  p.height = dim[1];
  auto* px = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetScalars());
  if (!px) return p;
  const int nc = px->GetNumberOfComponents();
  const vtkIdType n = px->GetNumberOfTuples();
  std::set<int> colours;
  vtkIdType fg = 0, red = 0, blue = 0;
  for (vtkIdType k = 0; k < n; ++k) {
    const int R = px->GetValue(k * nc), G = px->GetValue(k * nc + 1), B = px->GetValue(k * nc + 2);
    if (R < 250 || G < 250 || B < 250) ++fg;
    if (R > B + 60) ++red;
    if (B > R + 60) ++blue;
    colours.insert((R >> 4) << 8 | (G >> 4) << 4 | (B >> 4));
  }
  p.non_background = static_cast<double>(fg) / static_cast<double>(n);
  p.reddish = static_cast<double>(red) / static_cast<double>(n);
  p.bluish = static_cast<double>(blue) / static_cast<double>(n);
  p.colours = colours.size();
  return p;
}

}  // namespace

// A lattice run: the last frame as a PNG of the requested size showing the coloured sheet (blue
// where the energy is low, red near the tool), and the faces drawn are exactly the triangles of
// the lattice (Euler: F = E - V + 1 for the simply connected notched sheet).
TEST(Render, LatticeRunGivesAPictureOfTheTornSheet) {
  const fs::path scratch = scratch_dir("lattice"), run = scratch / "run";
  Result r = run_cli(tiny_run("lattice", run), scratch, "env");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = tearlab::io::read_json_file(run / "summary.json");
  const long sites = summary["sites"], bonds = summary["bonds"];

  const fs::path png = scratch / "last.png";
  r = run_cli("render " + run.string() + " --frame last --size 640x400 -o " + png.string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("render: lattice of " + std::to_string(sites) + " sites and " + std::to_string(bonds) +
                       " bonds: " + std::to_string(bonds - sites + 1) + " faces"),
            std::string::npos)
      << r.out;
  const Picture p = read_png(png);
  EXPECT_EQ(p.width, 640);
  EXPECT_EQ(p.height, 400);
  EXPECT_GT(p.non_background, 0.10) << "the sheet and the tool cover a good part of the image";
  EXPECT_LT(p.non_background, 0.90) << "the background shows around the scene";
  EXPECT_GT(p.bluish, 0.02) << "the low-energy sheet far from the tool";
  EXPECT_GT(p.reddish, 0.001) << "the high-energy region at the tool";
  EXPECT_GT(p.colours, 50u);
  // nothing else left beside the picture
  EXPECT_FALSE(fs::exists(run / "render")) << "-o names the only file written";
}

// A FEM run directory (triangles, deleted elements) renders the same way; the default output
// lies under OUTDIR/render/ and is named after the frame.
TEST(Render, FemRunGivesAPictureOfTheSheet) {
  const fs::path scratch = scratch_dir("fem"), run = scratch / "run";
  Result r = run_cli(tiny_run("fem", run), scratch, "env");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto entries = tearlab::io::read_pvd(run / "series.pvd");
  ASSERT_FALSE(entries.empty());
  r = run_cli("render " + run.string() + " --view top --size 480x320", scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path png = run / "render" / (fs::path(entries.back().file).stem().string() + ".png");
  const Picture p = read_png(png);
  EXPECT_EQ(p.width, 480);
  EXPECT_EQ(p.height, 320);
  EXPECT_GT(p.non_background, 0.10);
  EXPECT_GT(p.bluish, 0.02);
  EXPECT_GT(p.colours, 50u);
}

// --frame all: one picture per frame of the series, in a directory, and the frame N chosen
// alone; the colours of a field the user names (a vector, by magnitude).
TEST(Render, EveryFrameOfASeriesAndAChosenField) {
  const fs::path scratch = scratch_dir("all"), run = scratch / "run";
  Result r = run_cli(tiny_run("lattice", run), scratch, "env");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto entries = tearlab::io::read_pvd(run / "series.pvd");
  ASSERT_GE(entries.size(), 3u);
  const fs::path dir = scratch / "frames";
  r = run_cli("render " + run.string() + " --frame all --size 320x200 -o " + dir.string(), scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& e : entries) {
    const Picture p = read_png(dir / (fs::path(e.file).stem().string() + ".png"));
    EXPECT_EQ(p.width, 320) << e.file;
    EXPECT_GT(p.non_background, 0.05) << e.file;
  }
  if (std::system("command -v ffmpeg > /dev/null 2>&1") == 0)
    EXPECT_GT(fs::file_size(dir / "series.mp4"), 1000u) << "the movie of the frames, where ffmpeg is installed";
  else
    std::printf("ffmpeg not installed: no movie to check\n");
  // frame 1 coloured by the displacement (a vector: its magnitude) and by the default field:
  // two different pictures of the same frame and view
  for (const char* field : {"displacement", "stretching_energy_density"}) {
    r = run_cli("render " + run.string() + " --frame 1 --field " + field + " --view side --size 320x200 -o " +
                    (scratch / (std::string(field) + ".png")).string(),
                scratch);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_EQ(read_png(scratch / "displacement.png").height, 200);
  // a range below zero for an energy field (log by default): drawn on a linear scale instead
  r = run_cli("render " + run.string() + " --frame 1 --range -5:-1 --size 320x200 -o " + (scratch / "neg.png").string(),
              scratch);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_png(scratch / "neg.png").width, 320);
  EXPECT_NE(slurp(scratch / "displacement.png"), slurp(scratch / "stretching_energy_density.png"));
}

// Bad input: one line naming the option or the file, exit code 2, no picture written.
TEST(Render, BadInputGivesOneLineAndExitCode2) {
  const fs::path scratch = scratch_dir("bad"), run = scratch / "run";
  Result r = run_cli("render " + (scratch / "nowhere").string(), scratch);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;

  r = run_cli(tiny_run("lattice", run), scratch, "env");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path png = scratch / "x.png";
  auto expect_bad = [&](const std::string& args, const std::string& names, const std::string& env = "env -u DISPLAY") {
    const Result b = run_cli("render " + run.string() + " " + args + " -o " + png.string(), scratch, env);
    EXPECT_EQ(b.code, 2) << args << ": " << b.err;
    EXPECT_NE(b.err.find(names), std::string::npos) << args << ": " << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << args << ": " << b.err;
    EXPECT_FALSE(fs::exists(png)) << args;
  };
  expect_bad("--frame 99", "--frame");
  expect_bad("--frame first", "--frame");
  expect_bad("--size 10x10", "--size");
  expect_bad("--range 3:1", "--range");
  expect_bad("--scale log --range -5:-1", "--range");  // a log scale needs HI > 0
  expect_bad("--field no_such_field", "stretching_energy_density");  // lists the arrays there are
  // no display and no xvfb-run on PATH: says what to install
  expect_bad("", "xvfb", "env -u DISPLAY PATH=/nonexistent");
  const Result b = run_cli("render " + run.string() + " -o " + (scratch / "x.jpg").string(), scratch);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find(".png"), std::string::npos) << b.err;
}
