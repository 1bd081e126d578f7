#!/usr/bin/env python3
"""CalculiX 2.20 (Debian's calculix-ccx, /usr/bin/ccx) on two of Sze, Liu & Lo's nonlinear shell
benchmarks (Finite Elem. Anal. Des. 40 (2004) 1551), timed on this machine, so that
bench/shell_time_to_accuracy.py can set tearlab's time to 1 % beside a reference measured in the
same place:

  cantilever:  L = 10, b = 1, h = 0.1, E = 1.2e6, nu = 0, clamped at x = 0, end shear P = 4 along z
               split over the end nodes; S4 elements 10 x 1; W and -U at the free end.
  slit plate:  annulus R_i = 6, R_o = 10, slit along theta = 0, h = 0.03, E = 21e6, nu = 0, clamped on
               the edge theta = 0, a line force q = 0.8 along z on the edge theta = 2 pi (consistent
               nodal forces of the quadratic edges); S8R elements 3 (radial) x 30 (around);
               W_A (r = 6) and W_B (r = 10) on the loaded edge.

Both run geometrically nonlinear (NLGEOM), one thread (OMP_NUM_THREADS = 1): the cantilever in 20
fixed increments of 0.05 P (*STATIC, DIRECT), the slit plate with CalculiX's automatic increments
(first 0.025, at most 0.1; fixed increments of 0.025 diverge at the first) and its output at the
tabulated levels (*TIME POINTS). The error
is the largest relative error over every tabulated level beyond the table's rounding, as in
shell_time_to_accuracy.py. The wall time is that of the whole ccx run.

  bench/calculix_reference.py [--ccx /usr/bin/ccx] [--only cantilever,slit_plate]

Prints one line per benchmark: name, elements, error, wall time; exits 2 if ccx is missing.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from shell_time_to_accuracy import CANT_U, CANT_W, SLIT_A, SLIT_B, SLIT_L, beyond_rounding  # noqa: E402


def cantilever_deck(nx=10, ny=1):
    L, b, h, P = 10.0, 1.0, 0.1, 4.0
    lines = ["*HEADING", "Sze cantilever, end shear", "*NODE"]
    nid = lambda i, j: 1 + i + (nx + 1) * j
    for j in range(ny + 1):
        for i in range(nx + 1):
            lines.append(f"{nid(i, j)}, {L * i / nx:.12g}, {b * (j / ny - 0.5):.12g}, 0")
    lines.append("*ELEMENT, TYPE=S4, ELSET=EALL")
    e = 1
    for j in range(ny):
        for i in range(nx):
            lines.append(f"{e}, {nid(i, j)}, {nid(i + 1, j)}, {nid(i + 1, j + 1)}, {nid(i, j + 1)}")
            e += 1
    lines += ["*NSET, NSET=ROOT"] + [str(nid(0, j)) for j in range(ny + 1)]
    tip = [nid(nx, j) for j in range(ny + 1)]
    lines += ["*NSET, NSET=TIP"] + [str(n) for n in tip]
    lines += ["*MATERIAL, NAME=M", "*ELASTIC", "1.2e6, 0.0", "*SHELL SECTION, ELSET=EALL, MATERIAL=M", f"{h}",
              "*BOUNDARY", "ROOT, 1, 6", "*STEP, NLGEOM, INC=1000", "*STATIC, DIRECT", "0.05, 1.0", "*CLOAD"]
    # the end shear as consistent nodal forces of the bilinear end edge
    w = [0.5 if j in (0, ny) else 1.0 for j in range(ny + 1)]
    lines += [f"{n}, 3, {P * wj / ny:.12g}" for n, wj in zip(tip, w)]
    lines += ["*NODE PRINT, NSET=TIP", "U", "*END STEP"]
    return "\n".join(lines) + "\n", tip


def slit_deck(nr=3, nt=30):
    Ri, Ro, h, q = 6.0, 10.0, 0.03, 0.8
    # 8-node serendipity quads on a (2 nr + 1) x (2 nt + 1) grid of (radius, angle) without cell centres
    NR, NT = 2 * nr + 1, 2 * nt + 1
    nid = {}
    lines = ["*HEADING", "Sze slit annular plate", "*NODE"]
    k = 1
    for jt in range(NT):
        for ir in range(NR):
            if ir % 2 == 1 and jt % 2 == 1:
                continue
            r = Ri + (Ro - Ri) * ir / (NR - 1)
            t = 2 * math.pi * jt / (NT - 1)
            nid[(ir, jt)] = k
            lines.append(f"{k}, {r * math.cos(t):.12g}, {r * math.sin(t):.12g}, 0")
            k += 1
    lines.append("*ELEMENT, TYPE=S8R, ELSET=EALL")
    e = 1
    for ct in range(nt):
        for cr in range(nr):
            i0, j0 = 2 * cr, 2 * ct
            c = [nid[(i0, j0)], nid[(i0 + 2, j0)], nid[(i0 + 2, j0 + 2)], nid[(i0, j0 + 2)],
                 nid[(i0 + 1, j0)], nid[(i0 + 2, j0 + 1)], nid[(i0 + 1, j0 + 2)], nid[(i0, j0 + 1)]]
            lines.append(f"{e}, " + ", ".join(map(str, c)))
            e += 1
    lines += ["*NSET, NSET=CLAMP"] + [str(nid[(ir, 0)]) for ir in range(NR)]
    loaded = [nid[(ir, NT - 1)] for ir in range(NR)]
    lines += ["*NSET, NSET=EDGE"] + [str(n) for n in loaded]
    lines += ["*MATERIAL, NAME=M", "*ELASTIC", "21e6, 0.0", "*SHELL SECTION, ELSET=EALL, MATERIAL=M", f"{h}",
              "*BOUNDARY", "CLAMP, 1, 6", "*TIME POINTS, NAME=TABLE",
              # at most 8 values to a data line (the input format's rule)
              ", ".join(f"{x:g}" for x in SLIT_L[:8]), ", ".join(f"{x:g}" for x in SLIT_L[8:]),
              "*STEP, NLGEOM, INC=1000", "*STATIC", "0.025, 1.0, 1e-6, 0.1", "*CLOAD"]
    # consistent nodal forces of a uniform line load on quadratic edges: 1/6, 4/6, 1/6 of q l_e
    le = (Ro - Ri) / nr
    f = [0.0] * NR
    for cr in range(nr):
        f[2 * cr] += q * le / 6
        f[2 * cr + 1] += 4 * q * le / 6
        f[2 * cr + 2] += q * le / 6
    lines += [f"{n}, 3, {fi:.12g}" for n, fi in zip(loaded, f)]
    lines += ["*NODE PRINT, NSET=EDGE, TIME POINTS=TABLE", "U", "*END STEP"]
    return "\n".join(lines) + "\n", loaded[0], loaded[-1]


def read_dat(path):
    """{time: {node: (u1, u2, u3)}} from ccx's .dat (*NODE PRINT blocks)."""
    out, t = {}, None
    for line in open(path):
        m = re.search(r"displacements \(vx,vy,vz\).*time\s+([0-9.Ee+-]+)", line)
        if m:
            t = float(m.group(1))
            out[t] = {}
            continue
        parts = line.split()
        if t is not None and len(parts) == 4:
            try:
                out[t][int(parts[0])] = tuple(map(float, parts[1:]))
            except ValueError:
                pass
    return out


def run(ccx, name, deck, scratch):
    job = os.path.join(scratch, name)
    with open(job + ".inp", "w") as f:
        f.write(deck)
    env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_EQUATION_SOLVER="1")
    t0 = time.monotonic()
    p = subprocess.run([ccx, "-i", job], cwd=scratch, env=env, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0 or not os.path.exists(job + ".dat"):
        raise RuntimeError(f"ccx failed on {name}: {p.stdout[-400:]} {p.stderr[-400:]}")
    return read_dat(job + ".dat"), wall


def measure(ccx, name):
    """(elements, error, wall time [s]) of CalculiX on one benchmark, on this machine."""
    with tempfile.TemporaryDirectory(prefix="tearlab_ccx_") as scratch:
        if name == "cantilever":
            deck, tip = cantilever_deck()
            res, wall = run(ccx, name, deck, scratch)
            worst = 0.0
            for k in range(20):
                lam = 0.05 * (k + 1)
                t = min(res, key=lambda x: abs(x - lam))
                if abs(t - lam) > 1e-6:
                    raise RuntimeError(f"cantilever: no output at load factor {lam}")
                u = [sum(res[t][n][c] for n in tip) / len(tip) for c in (0, 2)]
                worst = max(worst, beyond_rounding(u[1], CANT_W[k]), beyond_rounding(-u[0], CANT_U[k]))
            return "S4 10x1", worst, wall
        if name == "slit_plate":
            deck, A, B = slit_deck()
            res, wall = run(ccx, name, deck, scratch)
            worst = 0.0
            for k, lam in enumerate(SLIT_L):
                t = min(res, key=lambda x: abs(x - lam))
                if abs(t - lam) > 1e-6:
                    raise RuntimeError(f"slit plate: no output at load factor {lam}")
                worst = max(worst, beyond_rounding(res[t][A][2], SLIT_A[k]),
                            beyond_rounding(res[t][B][2], SLIT_B[k]))
            return "S8R 3x30", worst, wall
    raise ValueError(f"calculix_reference: no deck for {name}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ccx", default=shutil.which("ccx") or "/usr/bin/ccx")
    ap.add_argument("--only", default="cantilever,slit_plate")
    a = ap.parse_args()
    if not os.access(a.ccx, os.X_OK):
        print(f"calculix_reference: no ccx at {a.ccx} (apt install calculix-ccx)", file=sys.stderr)
        sys.exit(2)
    for name in a.only.split(","):
        elements, err, wall = measure(a.ccx, name)
        print(f"{name:<11} {elements:<10} {100 * err:6.2f} %  {wall:6.2f} s", flush=True)


if __name__ == "__main__":
    main()
