#!/usr/bin/env python3
"""Time to 1 % on the geometrically nonlinear shell benchmarks of Sze, Liu & Lo (Finite Elem. Anal.
Des. 40 (2004) 1551), beside CalculiX 2.20's figures measured on this machine (docs/fem.md).

For each benchmark the shipped scenario is run by `tearlab run` on a ladder of meshes, coarse to
fine (gmsh's Frontal-Delaunay mesh: the rectangle's solver.fem.mesh_size, or the element size lc of
the scenario's .geo file, rewritten into a scratch copy), with each bending discretisation asked
for. The error of a run is the largest relative error over every tabulated load level of every
tabulated quantity; the first mesh whose error is at most the target (1 %) gives the time to 1 %
(wall time of the whole `tearlab run`, one core). A ladder that never reaches the target prints
its best error and time. Where CalculiX is installed (Debian's calculix-ccx), its cantilever and
slit plate are run on this machine too (bench/calculix_reference.py) and printed after.

  bench/shell_time_to_accuracy.py [--tearlab build/apps/tearlab] [--target 0.01]
                                  [--bending shared_gradient,quadratic_patch,midedge_average] [--only cantilever,..]

Reference values (Sze's tables; the hemisphere's displacements at A (pulled) and B (pushed)):
  cantilever:   W and -U at P/P_max = 0.05 .. 1.00;
  slit plate:   W_A (r = 6) and W_B (r = 10) at 0.025, 0.1, 0.2, .., 1.0;
  hemisphere:   u_A and -u_B at 0.05 .. 1.00;
  roll-up:      the tip against the exact circular arc of pure bending (distance / L), every step.
The tables give three decimals: an error is counted beyond the table's own rounding (half a unit
of its last digit, relative: 1.9 % for the cantilever's -U = 0.026 at 0.05 P), as in the ctests.
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CANT_W = [0.663, 1.309, 1.922, 2.493, 3.015, 3.488, 3.912, 4.292, 4.631, 4.933, 5.202, 5.444, 5.660, 5.855,
          6.031, 6.190, 6.335, 6.467, 6.588, 6.698]
CANT_U = [0.026, 0.103, 0.224, 0.381, 0.563, 0.763, 0.971, 1.184, 1.396, 1.604, 1.807, 2.002, 2.190, 2.370,
          2.541, 2.705, 2.861, 3.010, 3.151, 3.286]
SLIT_L = [0.025, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
SLIT_A = [1.305, 4.277, 6.725, 8.340, 9.529, 10.468, 11.257, 11.970, 12.642, 13.282, 13.891]
SLIT_B = [1.789, 5.876, 9.160, 11.213, 12.661, 13.768, 14.674, 15.469, 16.202, 16.886, 17.528]
HEMI_A = [0.855, 1.499, 1.969, 2.321, 2.596, 2.819, 3.002, 3.158, 3.291, 3.406, 3.508, 3.598, 3.678, 3.750,
          3.816, 3.875, 3.929, 3.979, 4.025, 4.067]
HEMI_B = [0.955, 1.840, 2.604, 3.261, 3.833, 4.339, 4.790, 5.196, 5.565, 5.902, 6.212, 6.497, 6.761, 7.006,
          7.234, 7.448, 7.647, 7.835, 8.011, 8.178]

# CalculiX 2.20, time to the accuracy given (its S4, S8R and C3D20R elements), as measured on the
# AVX-512 host of 2026-12-20. Where ccx is installed, the cantilever and the slit plate are also
# measured on this machine (bench/calculix_reference.py) and printed beside these.
CALCULIX = {
    "cantilever": "1 % in 0.19 s (S4 10x1), 0.25 s (S8R 3x2)",
    "slit_plate": "0.16 % in 12.7 s (S8R 3x30)",
    "hemisphere": "0.75 % in 24 s (C3D20R bricks, quarter model)",
    "rollup": "1.07 s (beam elements at the tip)",
}


def read_history(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head = [h.split(" [")[0] for h in rows[0]]
    return [dict(zip(head, map(float, r))) for r in rows[1:]]


def beyond_rounding(value, ref):
    """Relative error of value against a table entry ref beyond the table's rounding (half a unit
    of its third decimal, relative)."""
    return max(0.0, abs(value / ref - 1) - 0.5e-3 / abs(ref))


def table_error(hist, levels, columns, target):
    """Largest relative error beyond the table's rounding over the tabulated levels; the levels
    where the rounding itself exceeds the target (listed)."""
    worst, coarse = 0.0, []
    for row in hist:
        lam = row["load_factor"]
        for k, level in enumerate(levels):
            if abs(lam - level) > 1e-9:
                continue
            for name, (col, sign, ref) in columns.items():
                r = ref[k]
                rounding = 0.5e-3 / abs(r)
                if rounding > target:
                    coarse.append(f"{name} at {level:g}")
                worst = max(worst, beyond_rounding(sign * row[col], r))
    return worst, coarse


def cantilever_error(hist, target):
    levels = [0.05 * (k + 1) for k in range(20)]
    return table_error(hist, levels, {"W": ("probe1_uz", 1, CANT_W), "-U": ("probe1_ux", -1, CANT_U)}, target)


def slit_error(hist, target):
    return table_error(hist, SLIT_L, {"W_A": ("probe1_uz", 1, SLIT_A), "W_B": ("probe2_uz", 1, SLIT_B)}, target)


def hemi_error(hist, target):
    levels = [0.05 * (k + 1) for k in range(20)]
    return table_error(hist, levels, {"A": ("probe1_ux", 1, HEMI_A), "B": ("probe2_uy", -1, HEMI_B)}, target)


def rollup_error(hist, target):
    L, worst = 12.0, 0.0
    for row in hist:
        lam = row["load_factor"]
        if lam <= 0:
            continue
        phi = 2 * math.pi * lam
        u, w = L * (math.sin(phi) / phi - 1), L * (1 - math.cos(phi)) / phi
        worst = max(worst, math.hypot(row["probe1_ux"] - u, row["probe1_uz"] - w) / L)
    return worst, []


# name: (scenario, how the mesh is set, ladder, error function). The rungs are spaced by about
# 2^(-1/4) to 2^(-1/2) near where each benchmark crosses 1 % (a coarser ladder reports the time of
# a finer mesh than the target needs: the roll-up's 0.125 rung took 14.7 s, its 0.21 rung 3.3 s).
BENCHMARKS = {
    "cantilever": ("shell_cantilever_shear.toml", "mesh_size", [0.7, 0.6, 0.5, 0.35, 0.25, 0.125], cantilever_error),
    "slit_plate": ("shell_slit_annular_plate.toml", "geo", [0.7, 0.5, 0.35], slit_error),
    "hemisphere": ("shell_pinched_hemisphere.toml", "geo", [0.7, 0.6, 0.5, 0.45, 0.35, 0.25], hemi_error),
    "rollup": ("shell_cantilever_moment.toml", "mesh_size_frontal", [0.5, 0.35, 0.25, 0.21, 0.177, 0.125], rollup_error),
}


def run_case(tearlab, scenario, how, size, bending, scratch):
    src = os.path.join(ROOT, "scenarios", scenario)
    sets = ["--set", f"solver.fem.bending={bending}"]
    path = src
    if how in ("mesh_size", "mesh_size_frontal"):
        sets += ["--set", f"solver.fem.mesh_size={size}", "--set", f"solver.fem.band_size={size}"]
        if how == "mesh_size_frontal":
            sets += ["--set", 'sheet.mesh_file=""']
    else:
        # a scratch copy of the scenario and its .geo with the element size lc replaced
        text = open(src).read()
        geo_rel = re.search(r'mesh_file\s*=\s*"([^"]+)"', text).group(1)
        geo = open(os.path.join(ROOT, "scenarios", geo_rel)).read()
        geo, n = re.subn(r"^lc = [0-9.eE+-]+;", f"lc = {size};", geo, flags=re.M)
        if n != 1:
            raise RuntimeError(f"{geo_rel}: no single 'lc = ...;' line to set the element size")
        os.makedirs(os.path.join(scratch, os.path.dirname(geo_rel)), exist_ok=True)
        with open(os.path.join(scratch, geo_rel), "w") as f:
            f.write(geo)
        path = os.path.join(scratch, scenario)
        with open(path, "w") as f:
            f.write(text)
    out = os.path.join(scratch, "out")
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.monotonic()
    p = subprocess.run([tearlab, "run", path, "--out", out, "--quiet", "--threads", "1"] + sets, capture_output=True, text=True)
    wall = time.monotonic() - t0
    hist = read_history(os.path.join(out, "history.csv")) if os.path.exists(os.path.join(out, "history.csv")) else []
    return p.returncode, wall, hist, p.stderr.strip().splitlines()[-1:] if p.stderr.strip() else []


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tearlab", default=os.path.join(ROOT, "build", "apps", "tearlab"))
    ap.add_argument("--target", type=float, default=0.01)
    ap.add_argument("--bending", default="shared_gradient,quadratic_patch,midedge_average")
    ap.add_argument("--only", default=",".join(BENCHMARKS))
    a = ap.parse_args()
    if not os.access(a.tearlab, os.X_OK):
        sys.exit(f"shell_time_to_accuracy: no tearlab executable at {a.tearlab} (build first, or --tearlab)")
    print(f"{'benchmark':<11} {'bending':<16} {'size':>7} {'error':>8} {'wall':>8}  note")
    summary = []
    with tempfile.TemporaryDirectory(prefix="tearlab_shell_bench_") as scratch:
        for name in a.only.split(","):
            scenario, how, ladder, err = BENCHMARKS[name]
            for bending in a.bending.split(","):
                reached = None
                best = None
                for size in ladder:
                    rc, wall, hist, tail = run_case(a.tearlab, scenario, how, size, bending, scratch)
                    complete = rc == 0 and hist and abs(hist[-1]["load_factor"] - 1.0) < 1e-9
                    e, skipped = err(hist, a.target) if hist else (float("inf"), [])
                    note = "" if complete else f"stopped at lambda = {hist[-1]['load_factor']:.3g}" if hist else "failed"
                    if skipped:
                        note += (" " if note else "") + "(table rounded beyond the target: " + ", ".join(skipped) + ")"
                    print(f"{name:<11} {bending:<16} {size:>7g} {100 * e:>7.2f}% {wall:>7.1f}s  {note}", flush=True)
                    if complete and (best is None or e < best[0]):
                        best = (e, size, wall)
                    if complete and e <= a.target:
                        reached = (e, size, wall)
                        break
                summary.append((name, bending, reached, best))
    print(f"\ntime to {100 * a.target:g} % (this machine, one core) beside CalculiX 2.20:")
    for name, bending, reached, best in summary:
        if reached:
            mine = f"{100 * reached[0]:.2f} % in {reached[2]:.1f} s (size {reached[1]:g})"
        elif best:
            mine = f"not reached: best {100 * best[0]:.2f} % in {best[2]:.1f} s (size {best[1]:g})"
        else:
            mine = "not reached: no run completed"
        print(f"  {name:<11} {bending:<16} {mine:<48} | CalculiX (another host): {CALCULIX[name]}")
    ccx = shutil.which("ccx")
    if ccx:
        import calculix_reference
        print("\nCalculiX 2.20 on this machine (bench/calculix_reference.py, one thread):")
        for name in [n for n in a.only.split(",") if n in ("cantilever", "slit_plate")]:
            elements, err, wall = calculix_reference.measure(ccx, name)
            print(f"  {name:<11} {elements:<16} {100 * err:.2f} % in {wall:.2f} s")


if __name__ == "__main__":
    main()
