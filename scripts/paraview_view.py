"""tearlab's view of a run in ParaView: the camera directions, zoom, colour map and log range of
`tearlab render` (the camera is fitted to the frame's bounds, without the tool, and under
--frame all each frame takes its own colour range, where `tearlab render` keeps the last frame's).

Batch (headless, writes PNGs), through the wrapper that sets PYTHONPATH and Xvfb:

    scripts/paraview.sh OUTDIR [--frame last|all|N] [--view auto|iso|top|side|below] [--field NAME]
                               [-o FILE.png] [--size WxH] [--preset NAME]

ParaView GUI: `scripts/paraview.sh --gui OUTDIR [options]`, or start the GUI with
PYTHONPATH=/opt/tearlab-paraview/usr/lib/python3/dist-packages (Debian's GUI has no Python module
of its own: scripts/install_paraview.sh) and use View -> Python Shell -> "Run Script" on this file
(or paste it). It then only builds the pipeline and the view (play the time series as usual); it
writes a screenshot only when given -o. The run directory comes from, in this order: the
arguments (pvbatch), the environment variable TEARLAB_PARAVIEW_ARGS (the options as one shell
string, "OUTDIR --view top"; set by `scripts/paraview.sh --gui`), a variable TEARLAB_ARGS (a list
of strings) set in the Python shell before running, or the active source when it is a series.pvd
reader. Running it again replaces its pipeline objects (named tearlab:*).

What it shows (OUTDIR/series.pvd, the solver from the frame's field data "solver" or from
OUTDIR/scenario.resolved.toml, [solver] kind):
  lattice: the intact bonds (Threshold broken = 0, VTK_LINE cells) coloured by the point field
           (default stretching_energy_density), and the ends of the broken bonds (broken >= 1) as
           black points of size 3;
  fem:     the live elements (Threshold deleted = 0) as a surface coloured by the cell field
           (default stretching_energy_density), the deleted ones as black wireframe.
Colour: preset "Cool to Warm" (--preset NAME: another ParaView preset); energy fields
(name contains "energy") in log scale over [max/1e4, max], max the field's maximum in the frame
shown (linear over the data range when max <= 0); other fields linear over the data range; vectors
by magnitude; colour bar titled with the field name. Camera: white background, perspective, focal point at the centre of the data
bounds, view-up +z (+y for top), camera direction from the focal point iso (0.5, -1, 0.8)
normalised, top (0, 0, 1), side (0, -1, 0), below (0.5, -1, -0.8) (auto, the default: below for a
cone, else iso), then reset to fit and zoomed by 1.3. Upper left:
"t = {time:.4g}   frame {k}/{n}   {solver}", k the frame's index in series.pvd (0 = first, the
NNNNNN of frames/series_NNNNNN.vtu for a run that was not resumed), n the last index.

Output: --frame last|N writes one PNG (default OUTDIR/paraview/frame_NNNNNN.png, NNNNNN = k);
--frame all writes PREFIX_NNNNNN.png for every frame, PREFIX = FILE without ".png" for -o FILE.png,
else OUTDIR/paraview/frame. --frame N: 0-based index, negative counts from the end (-1 = last).

Uses ParaView's own modules only (paraview.simple); runs under pvbatch or the ParaView GUI.
"""

import argparse
import math
import os
import re
import shlex
import sys


def _paraview_vtk_first():
    """Put the directory holding ParaView's Python module first on sys.path.

    pvbatch prepends a dist-packages found next to its executable; started as /bin/pvbatch
    (usrmerge) that is //lib/python3/dist-packages, where python3-vtk9's vtkmodules live, and
    importing ParaView against those segfaults. ParaView's own vtkmodules sit beside its module.
    """
    if "paraview.simple" in sys.modules:  # the GUI, or already imported: nothing to do
        return
    import importlib.util
    spec = importlib.util.find_spec("paraview")
    if spec is None or not spec.submodule_search_locations:
        return
    home = os.path.dirname(os.path.realpath(list(spec.submodule_search_locations)[0]))
    rest = [p for p in sys.path if os.path.realpath(p or ".") != home]
    sys.path[:] = [home] + rest


_paraview_vtk_first()

from paraview import servermanager  # noqa: E402
from paraview.simple import (ColorBy, GetActiveSource, GetActiveViewOrCreate, GetTimeKeeper,  # noqa: E402
                             GetColorTransferFunction, GetScalarBar, GetSources, Hide, PVDReader,
                             Render, SaveScreenshot, SetActiveSource, Show, Text, Threshold)
import paraview.simple  # noqa: E402

# our camera, not the one ParaView sets on a view's first render
paraview.simple._DisableFirstRenderCameraReset()

PRESET = "Cool to Warm"
LOG_DECADES = 1e4
DIRECTIONS = {"iso": (0.5, -1.0, 0.8), "top": (0.0, 0.0, 1.0), "side": (0.0, -1.0, 0.0), "below": (0.5, -1.0, -0.8)}
VIEW_UP = {"iso": (0.0, 0.0, 1.0), "top": (0.0, 1.0, 0.0), "side": (0.0, 0.0, 1.0), "below": (0.0, 0.0, 1.0)}
ZOOM = 1.3  # after fitting the scene, as `tearlab render`
DEFAULT_FIELD = "stretching_energy_density"
DEFAULT_SIZE = (1280, 720)
NAME = "tearlab"  # prefix of the registration names of this script's pipeline objects


class UsageError(Exception):
    pass


def parse_size(s):
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", s)
    if not m or int(m.group(1)) < 16 or int(m.group(2)) < 16:
        raise argparse.ArgumentTypeError("--size must be WxH with W, H >= 16, e.g. 1280x720 (got %r)" % s)
    return int(m.group(1)), int(m.group(2))


def parse_frame(s):
    if s in ("last", "all"):
        return s
    try:
        return int(s)
    except ValueError:
        raise argparse.ArgumentTypeError("--frame must be last, all or an integer index (got %r)" % s)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # no sys.exit inside the ParaView GUI
        raise UsageError("%s\n%s" % (message, self.format_usage().strip()))


def make_parser():
    p = _Parser(prog="scripts/paraview.sh", add_help=False,
                description="Render a tearlab run (OUTDIR/series.pvd) with ParaView, "
                            "with the view and colours of `tearlab render`.")
    p.add_argument("outdir", help="run directory holding series.pvd")
    p.add_argument("--frame", type=parse_frame, default="last", help="last (default), all, or an index")
    p.add_argument("--view", choices=sorted(DIRECTIONS) + ["auto"], default="auto",
                   help="camera (default auto: below for a cone, else iso)")
    p.add_argument("--field", default=DEFAULT_FIELD, help="array to colour by (default %s)" % DEFAULT_FIELD)
    p.add_argument("-o", "--output", help="PNG file (with --frame all: prefix PREFIX.png -> PREFIX_NNNNNN.png)")
    p.add_argument("--size", type=parse_size, default=DEFAULT_SIZE, help="WxH in pixels (default 1280x720)")
    p.add_argument("--preset", default=PRESET, help="ParaView colour map preset (default %r)" % PRESET)
    p.add_argument("-h", "--help", action="store_true", help="show this help")
    return p


# --- where we run --------------------------------------------------------------------------------

def is_batch():
    pm = servermanager.vtkProcessModule
    return pm.GetProcessType() == pm.PROCESS_BATCH


def gui_argv():
    env = os.environ.get("TEARLAB_PARAVIEW_ARGS")
    if env:
        return shlex.split(env)
    g = globals().get("TEARLAB_ARGS")
    if g is None:
        import __main__
        g = getattr(__main__, "TEARLAB_ARGS", None)
    if g:
        return list(g)
    src = GetActiveSource()
    fn = getattr(src, "FileName", None) if src is not None else None
    if isinstance(fn, str) and fn.endswith(".pvd"):
        return [os.path.dirname(os.path.abspath(fn))]
    raise UsageError("no run directory: set TEARLAB_ARGS = ['OUTDIR', '--view', 'iso'] in the Python shell "
                     "(or open OUTDIR/series.pvd and select it) and run the script again")


# --- data ----------------------------------------------------------------------------------------

def timesteps(reader):
    reader.UpdatePipelineInformation()
    t = reader.TimestepValues
    if t is None:
        return [0.0]
    try:
        return [float(x) for x in t]
    except TypeError:
        return [float(t)]


def solver_from_field_data(reader):
    # The frame's string field data "solver"; the data object is local in pvbatch and the built-in
    # GUI session (not through a remote pvserver, then the toml decides).
    try:
        obj = reader.GetClientSideObject().GetOutputDataObject(0)
        arr = obj.GetFieldData().GetAbstractArray("solver") if obj is not None else None
        if arr is not None and arr.GetNumberOfValues() > 0:
            v = str(arr.GetVariantValue(0).ToString()).strip()
            if v in ("lattice", "fem"):
                return v
    except Exception:
        pass
    return None


def toml_value(outdir, table, key):
    """The string value of `key` in [table] of OUTDIR/scenario.resolved.toml (or table.key at the top), else None."""
    path = os.path.join(outdir, "scenario.resolved.toml")
    try:
        with open(path, encoding="utf-8") as f:
            section = None
            for line in f:
                s = line.split("#", 1)[0].strip()
                m = re.fullmatch(r"\[\s*([^\]]+?)\s*\]", s)
                if m:
                    section = m.group(1)
                    continue
                m = re.fullmatch(key + r'\s*=\s*["\']([a-z_]+)["\']', s)
                if section == table and m:
                    return m.group(1)
                m = re.fullmatch(table + r"\." + key + r'\s*=\s*["\']([a-z_]+)["\']', s)
                if section is None and m:
                    return m.group(1)
    except OSError:
        pass
    return None


def solver_from_toml(outdir):
    return toml_value(outdir, "solver", "kind")


def resolve_view(view, outdir):
    """auto: from below for a cone (its petals hang under the sheet), else iso, as `tearlab render`."""
    if view != "auto":
        return view
    return "below" if toml_value(outdir, "tool", "shape") == "cone" else "iso"


def detect_solver(reader, outdir):
    s = solver_from_field_data(reader) or solver_from_toml(outdir)
    if s in ("lattice", "fem"):
        return s
    # last resort: the arrays
    if "deleted" in reader.CellData.keys():
        return "fem"
    if "broken" in reader.CellData.keys():
        return "lattice"
    raise UsageError("cannot tell the solver of %s: no field data 'solver', no [solver] kind in "
                     "scenario.resolved.toml, no 'broken'/'deleted' cell array" % outdir)


def find_field(reader, name, solver):
    pts, cells = list(reader.PointData.keys()), list(reader.CellData.keys())
    order = [("POINTS", pts), ("CELLS", cells)] if solver == "lattice" else [("CELLS", cells), ("POINTS", pts)]
    for assoc, names in order:
        if name in names:
            return assoc
    raise UsageError("no array '%s' in the frame; point arrays: %s; cell arrays: %s"
                     % (name, ", ".join(pts) or "none", ", ".join(cells) or "none"))


def field_info(reader, assoc, name):
    data = reader.PointData if assoc == "POINTS" else reader.CellData
    a = data[name]
    ncomp = a.GetNumberOfComponents()
    lo, hi = a.GetRange(-1 if ncomp > 1 else 0)  # -1: magnitude
    return ncomp, float(lo), float(hi)


def color_range(name, lo, hi):
    """(use_log, lo, hi) as `tearlab render` does."""
    if "energy" in name and hi > 0:
        return True, hi / LOG_DECADES, hi
    if not (hi > lo):
        pad = abs(lo) * 1e-6 if lo != 0 else 1e-12
        return False, lo - pad, lo + pad
    return False, lo, hi


# --- pipeline ------------------------------------------------------------------------------------

def delete_previous(view):
    """Re-running in the GUI replaces this script's objects instead of piling them up."""
    from paraview.simple import Delete
    mine = [(k, v) for k, v in GetSources().items() if k[0].startswith(NAME + ":")]
    # children (thresholds, text) before the reader
    for (name, _), proxy in sorted(mine, key=lambda kv: kv[0][0].endswith(":series")):
        try:
            Hide(proxy, view)
            Delete(proxy)
        except Exception:
            pass


def threshold(reader, array, lo, hi, method, tag):
    t = Threshold(registrationName="%s:%s" % (NAME, tag), Input=reader)
    t.Scalars = ["CELLS", array]
    t.LowerThreshold = lo
    t.UpperThreshold = hi
    t.ThresholdMethod = method
    return t


def black(disp, rep, point_size=None):
    disp.ColorArrayName = ["POINTS", ""]
    disp.SetRepresentationType(rep)
    disp.AmbientColor = [0.0, 0.0, 0.0]
    disp.DiffuseColor = [0.0, 0.0, 0.0]
    if point_size is not None:
        disp.PointSize = point_size


class Scene:
    def __init__(self, outdir, field, size, preset=PRESET):
        self.outdir = outdir
        self.field = field
        self.preset = preset
        self.view = GetActiveViewOrCreate("RenderView")
        delete_previous(self.view)
        pvd = os.path.join(outdir, "series.pvd")
        if not os.path.isfile(pvd):
            raise UsageError("%s not found (OUTDIR must be a run directory: tearlab run ... --out OUTDIR)" % pvd)
        self.reader = PVDReader(registrationName=NAME + ":series", FileName=pvd)
        self.times = timesteps(self.reader)
        self.reader.UpdatePipeline(self.times[-1])
        self.solver = detect_solver(self.reader, outdir)
        self.assoc = find_field(self.reader, field, self.solver)
        self.ncomp = field_info(self.reader, self.assoc, field)[0]

        v = self.view
        v.ViewSize = list(size)
        if hasattr(v, "UseColorPaletteForBackground"):
            v.UseColorPaletteForBackground = 0
        if hasattr(v, "BackgroundColorMode"):
            v.BackgroundColorMode = "Single Color"
        v.Background = [1.0, 1.0, 1.0]
        v.OrientationAxesVisibility = 0
        v.CameraParallelProjection = 0

        flag = "broken" if self.solver == "lattice" else "deleted"
        has_flag = flag in self.reader.CellData.keys()
        Hide(self.reader, v)
        if has_flag:
            shown = threshold(self.reader, flag, 0, 0, "Between", "intact" if self.solver == "lattice" else "alive")
            gone = threshold(self.reader, flag, 1, 1, "Above Upper Threshold",
                             "broken" if self.solver == "lattice" else "deleted")
        else:  # a run written without the flag field: show everything
            shown, gone = self.reader, None
        self.shown = shown
        d = Show(shown, v)
        d.SetRepresentationType("Surface")
        if self.ncomp > 1:
            ColorBy(d, (self.assoc, field, "Magnitude"))
        else:
            ColorBy(d, (self.assoc, field))
        self.display = d
        self.lut = GetColorTransferFunction(field)
        if not servermanager.vtkSMTransferFunctionPresets.GetInstance().HasPreset(preset):
            raise UsageError("no colour map preset %r in this ParaView (e.g. %r, 'Cool to Warm')" % (preset, PRESET))
        self.lut.UseLogScale = 0
        self.lut.ApplyPreset(preset, True)
        self.lut.AutomaticRescaleRangeMode = "Never"
        if self.ncomp > 1:
            self.lut.VectorMode = "Magnitude"
        d.SetScalarBarVisibility(v, True)
        bar = GetScalarBar(self.lut, v)
        bar.Title = field
        bar.ComponentTitle = ""
        bar.TitleColor = [0.0, 0.0, 0.0]
        bar.LabelColor = [0.0, 0.0, 0.0]
        bar.Visibility = 1
        if gone is not None:
            g = Show(gone, v)
            if self.solver == "lattice":
                black(g, "Points", point_size=3)
            else:
                black(g, "Wireframe")
        self.text = Text(registrationName=NAME + ":label")
        td = Show(self.text, v)
        td.WindowLocation = "Upper Left Corner"
        td.Color = [0.0, 0.0, 0.0]
        td.FontSize = 18
        SetActiveSource(self.reader)

    def go_to(self, k, view_name):
        t = self.times[k]
        v = self.view
        v.ViewTime = t
        if not is_batch():  # the GUI's time (VCR controls, time display) follows
            try:
                GetTimeKeeper().Time = t
            except Exception:
                pass
        self.reader.UpdatePipeline(t)
        _, lo, hi = field_info(self.reader, self.assoc, self.field)
        use_log, a, b = color_range(self.field, lo, hi)
        # Deterministic whatever the map's earlier state (a GUI re-run reuses the map): set the
        # range and the scale, then lay the preset out over [a, b] in that scale (in log scale its
        # colours spread evenly over the decades, like a log10 lookup table in `tearlab render`).
        self.lut.UseLogScale = 0
        self.lut.RescaleTransferFunction(a, b)
        self.lut.UseLogScale = 1 if use_log else 0
        self.lut.ApplyPreset(self.preset, True)
        self.lut.RescaleTransferFunction(a, b)
        self.text.Text = "t = {:.4g}   frame {}/{}   {}".format(t, k, len(self.times) - 1, self.solver)

        x0, x1, y0, y1, z0, z1 = self.reader.GetDataInformation().GetBounds()
        c = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2]
        dx, dy, dz = DIRECTIONS[view_name]
        n = math.sqrt(dx * dx + dy * dy + dz * dz)
        diag = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2) or 1.0
        v.CameraFocalPoint = c
        v.CameraPosition = [c[0] + diag * dx / n, c[1] + diag * dy / n, c[2] + diag * dz / n]
        v.CameraViewUp = list(VIEW_UP[view_name])
        v.CameraParallelProjection = 0
        # fitted as `tearlab render` does (VTK's ResetCamera, then Zoom): the camera at r / sin 15
        # degrees from the focal point, r half the diagonal of the bounds, view angle 30 / ZOOM
        dist = 0.5 * diag / math.sin(math.radians(15.0))
        v.CameraPosition = [c[0] + dist * dx / n, c[1] + dist * dy / n, c[2] + dist * dz / n]
        v.CameraViewAngle = 30.0 / ZOOM
        Render(v)

    def screenshot(self, path, size):
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        SaveScreenshot(path, self.view, ImageResolution=list(size), TransparentBackground=0)
        if not os.path.isfile(path) or os.path.getsize(path) == 0:
            raise RuntimeError("SaveScreenshot wrote no %s" % path)


def frame_indices(frame, n):
    if frame == "all":
        return list(range(n))
    if frame == "last":
        return [n - 1]
    k = frame + n if frame < 0 else frame
    if not 0 <= k < n:
        raise UsageError("--frame %d: the series has %d frame(s) (0 .. %d)" % (frame, n, n - 1))
    return [k]


def output_path(args, k, many):
    if args.output:
        if many:
            base = args.output[:-4] if args.output.lower().endswith(".png") else args.output
            return "%s_%06d.png" % (base, k)
        return args.output
    return os.path.join(args.outdir, "paraview", "frame_%06d.png" % k)


def main(argv):
    batch = is_batch()
    parser = make_parser()
    if not argv and not batch:
        argv = gui_argv()
    args = parser.parse_args(argv)
    if args.help:
        print(parser.format_help())
        return 0
    args.outdir = os.path.abspath(args.outdir)
    scene = Scene(args.outdir, args.field, args.size, args.preset)
    ks = frame_indices(args.frame, len(scene.times))
    write = batch or bool(args.output)
    if not write:  # GUI: set the view on the chosen frame (the last for "all") and stop
        scene.go_to(ks[-1], resolve_view(args.view, args.outdir))
        print("tearlab: %s (%s, %d frames) shown at frame %d; no -o, so no screenshot"
              % (args.outdir, scene.solver, len(scene.times), ks[-1]))
        return 0
    for k in ks:
        scene.go_to(k, resolve_view(args.view, args.outdir))
        path = output_path(args, k, args.frame == "all")
        scene.screenshot(path, args.size)
        print("tearlab: wrote %s (frame %d/%d, t = %.4g, %s)"
              % (path, k, len(scene.times) - 1, scene.times[k], scene.solver))
    return 0


def _run():
    # pvbatch / pvpython pass the script's arguments in sys.argv; the GUI's sys.argv is its own
    argv = sys.argv[1:] if sys.argv and os.path.basename(sys.argv[0]) == "paraview_view.py" else []
    try:
        rc = main(argv)
    except UsageError as e:
        print("paraview_view.py: error: %s" % e, file=sys.stderr)
        rc = 2
    except Exception as e:  # one clear line, then the traceback for the curious
        import traceback
        traceback.print_exc()
        print("paraview_view.py: error: %s: %s" % (type(e).__name__, e), file=sys.stderr)
        rc = 1
    if is_batch():
        sys.stdout.flush()
        sys.stderr.flush()
        if rc:
            sys.exit(rc)
    return rc


if __name__ != "paraview_view":  # not when imported as a module
    _run()
