#pragma once
// `tearlab render OUTDIR`: pictures of a run (lattice or FEM) as PNG files, without a display.
//
//   tearlab render OUTDIR [--frame last|all|N] [--field NAME] [--view auto|iso|top|side|below]
//                         [-o FILE|DIR] [--size WxH] [--scale auto|log|linear] [--range LO:HI]
//
// What is drawn, from OUTDIR/series.pvd (the frames listed there are complete: io/vtk_writer.hpp)
// and OUTDIR/scenario.resolved.toml:
//   * the sheet in its current (deformed) configuration as a lit surface:
//       - FEM frames: the triangles that are not deleted (cell array `deleted` = 0);
//       - lattice frames: the triangles of the lattice (the Delaunay faces the bonds were made of,
//         meshing/random_lattice.hpp), found once per run from the bond graph in the reference
//         configuration: for every bond the common neighbour of its two sites of smallest
//         triangle area on each side (a 3-cycle that encloses sites is not a face); a face is
//         drawn while its three bonds are intact (cell array `broken` = 0), so the sheet opens
//         where bonds broke;
//   * coloured by a field (default `stretching_energy_density`, log scale over [max/1e4, max],
//     values below clamped to the lowest colour, as in the paper's figures); vectors by their
//     magnitude; a lattice bond (cell) field coloured per face as the mean of its three bonds;
//     colour map ParaView's "Cool to Warm" (Moreland's diverging map, light enough at both ends
//     for the shading of folds to stay visible); a colour bar;
//   * the crack marked: the sites at the ends of broken bonds (dark points), the edges of deleted
//     elements (dark lines);
//   * the tool at its position at the frame's time: the zero level set of its signed distance
//     (contact/sdf.hpp) sampled on a grid and contoured (VTK flying edges), so every tool shape
//     is drawn by the same code; the substrate, where the scenario has one, as a grey plane;
//   * the run's name, solver, time, tool travel, frame number and crack count as text.
// Camera: focal point at the centre of the scene; direction from the focal point to the camera
// iso (0.5, -1, 0.8), top (0, 0, 1), side (0, -1, 0), below (0.5, -1, -0.8: the petals of a
// perforation hang there); the default, auto, is below for a cone and iso otherwise; view-up +z
// (+y for top); fitted to the sheet and the tool. scripts/paraview_view.py sets up the same view
// in ParaView.
//
// Output: one PNG per frame, written atomically (a file is complete or absent). Default
// OUTDIR/render/<frame stem>.png (e.g. render/series_000051.png); `-o FILE.png` for one frame,
// `-o DIR` for `--frame all`, which also encodes DIR/series.mp4 with ffmpeg where it is installed
// (frames in a sequence share the colour range of the last frame unless --range is given).
//
// Display: VTK's OpenGL renderer on Debian 12 needs an X server (it has neither OSMesa nor EGL:
// docs, shared notes). Without DISPLAY, `render` runs itself again under `xvfb-run -a` (package
// xvfb, installed by scripts/install_deps.sh); with DISPLAY set it renders off-screen on that
// display. Exit codes as everywhere: 0 ok, 1 runtime failure, 2 bad input (one line naming the
// file or option).

#include <CLI/CLI.hpp>

#include <string>

namespace tearlab::app {

struct RenderOptions {
  std::string outdir;
  std::string frame = "last";  ///< last | all | N (0-based position in series.pvd)
  std::string field;           ///< empty: stretching_energy_density where written
  std::string view = "auto";   ///< auto (below for a cone, else iso) | iso | top | side | below
  std::string output;          ///< FILE.png (one frame) or DIR (all); empty: OUTDIR/render/
  std::string size = "1280x720";
  std::string scale = "auto";  ///< auto (log for energy fields) | log | linear
  std::string range;           ///< "LO:HI" or empty (from the data)
  bool quiet = false;
};

CLI::App* add_render_command(CLI::App& app, RenderOptions& o);

/// Runs the command. `argv` is main's (for the re-execution under xvfb-run).
int cmd_render(const RenderOptions& o, char** argv);

}  // namespace tearlab::app
