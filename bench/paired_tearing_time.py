#!/usr/bin/env python3
"""Wall time of the two solvers on the same tearing scenario, side by side in one run.

Runs `tearlab run SCENARIO` once with solver.kind = "lattice" and once with solver.kind = "fem",
one after the other on the same machine (each with the threads asked for), and prints each run's
wall time (summary.json's wall_time_s), the travel it reached and how it ended, the FEM's load
steps, Newton iterations and its split into assembly and linear solves, and the FEM/lattice ratio.

  bench/paired_tearing_time.py [--scenario scenarios/brittle_cylinder_small.toml] [--travel H]
                               [--threads 2] [--set key=value ...] [--tearlab build/apps/tearlab]

--travel shortens both runs to the same tool travel (in h) for a quick leg; without it both run
to the scenario's end (the FEM takes hours on the default scenario: docs/fem.md). --set is passed
to both runs. The run directories are left in a scratch folder whose path is printed.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(tearlab, scenario, kind, travel, threads, sets, out):
    cmd = [tearlab, "run", scenario, "--out", out, "--quiet", "--threads", str(threads),
           "--set", f"solver.kind={kind}"]
    if travel is not None:
        cmd += ["--set", f"tool.travel={travel}"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    summary = os.path.join(out, "summary.json")
    if p.returncode != 0 and not os.path.exists(summary):
        sys.stderr.write(f"{kind}: tearlab run failed (exit {p.returncode}):\n{p.stderr}")
        return None
    with open(summary) as f:
        s = json.load(f)
    s["_process_wall"] = wall
    s["_exit"] = p.returncode
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=os.path.join(ROOT, "scenarios", "brittle_cylinder_small.toml"))
    ap.add_argument("--travel", type=float, default=None)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--tearlab", default=os.path.join(ROOT, "build", "apps", "tearlab"))
    a = ap.parse_args()
    scratch = tempfile.mkdtemp(prefix="tearlab_paired_")
    print(f"scenario {os.path.relpath(a.scenario, ROOT)}, travel {a.travel if a.travel is not None else 'full'} h, "
          f"{a.threads} thread(s); run directories under {scratch}")
    res = {}
    for kind in ("lattice", "fem"):
        res[kind] = run(a.tearlab, a.scenario, kind, a.travel, a.threads, a.set, os.path.join(scratch, kind))
        if res[kind] is None:
            return 1
    print(f"{'solver':8} {'wall':>10} {'travel':>10}  ended")
    for kind, s in res.items():
        ended = "completed" if s["_exit"] == 0 else f"exit {s['_exit']} ({s.get('exit_status', '?')})"
        print(f"{kind:8} {s['wall_time_s']:9.1f}s {s.get('tool_travel', float('nan')):9.2f}h  {ended}")
    f = res["fem"]
    print(f"fem: {f.get('nodes')} nodes, {f.get('elements')} triangles, {f.get('steps')} load steps, "
          f"{f.get('newton_iterations')} Newton iterations, assembly {f.get('assembly_s', 0):.1f} s, "
          f"linear solves {f.get('linear_solve_s', 0):.1f} s, {f.get('deleted_elements')} elements deleted")
    print(f"FEM / lattice wall time: {f['wall_time_s'] / res['lattice']['wall_time_s']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
