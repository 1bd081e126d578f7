#!/usr/bin/python3
"""Figures of a comparison of two runs (tearlab compare): the crack paths overlaid in the reference
configuration, the pushing force against tool displacement, and the energies side by side.

usage: plot_compare.py OUTDIR   (reads OUTDIR/comparison.json; writes OUTDIR/crack_paths.png,
                                 OUTDIR/force_displacement.png, OUTDIR/energies.png)
"""
import json
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

COLOURS = ("tab:blue", "tab:red")


def read_csv(path):
    lines = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
    names = [h.split(" [")[0] for h in lines[0].split(",")]
    rows = [list(map(float, l.split(","))) for l in lines[1:]]
    data = np.array(rows).reshape(-1, len(names))
    return {n: data[:, k] for k, n in enumerate(names)}


def scenario(run_dir):
    return tomllib.loads((Path(run_dir) / "scenario.resolved.toml").read_text())


def sheet_outline(ax, sc):
    sh = sc["sheet"]
    L, W = sh["length"], sh["width"]
    ax.plot([0, L, L, 0, 0], [-W / 2, -W / 2, W / 2, W / 2, -W / 2], "k-", lw=1)
    if sh["notch_length"] > 0:
        nl, nw, ny = sh["notch_length"], sh["notch_width"], sh["notch_y"]
        ax.fill([0, nl, nl, 0], [ny - nw / 2, ny - nw / 2, ny + nw / 2, ny + nw / 2], color="0.85")
    return L, W


def pushing_force(run_dir):
    h = read_csv(Path(run_dir) / "history.csv")
    d = np.array(scenario(run_dir)["tool"]["direction"], dtype=float)
    d = d / np.linalg.norm(d)
    f = -(h["force_x"] * d[0] + h["force_y"] * d[1] + h["force_z"] * d[2])
    return h["tool_displacement"], f


def main():
    out = Path(sys.argv[1])
    c = json.loads((out / "comparison.json").read_text())
    sides = [c["a"], c["b"]]
    sc = scenario(sides[0]["dir"])
    L, W = sc["sheet"]["length"], sc["sheet"]["width"]

    # crack paths
    fig, ax = plt.subplots(figsize=(10, 10 * W / L + 1.6))
    sheet_outline(ax, sc)
    for k, s in enumerate(sides):
        cp = Path(s["dir"]) / "crack_path.csv"
        if cp.exists():
            p = read_csv(cp)
            ax.scatter(p["x"], p["y"], s=2, color=COLOURS[k], alpha=0.35, lw=0)
        for j, line in enumerate(s["trace"]):
            xy = np.array([q for q in line if q[0] is not None], dtype=float).reshape(-1, 2)
            ax.plot(xy[:, 0], xy[:, 1], "-", color=COLOURS[k], lw=1.6,
                    label=f"{s['label']}: {s['morphology']}, {s['crack_count']} crack(s)" if j == 0 else None)
    pd = c["path_distance"]
    fmt = lambda v: "—" if v is None else f"{v:.2f}"
    ax.set_title(f"{c['scenario']}: crack paths (dots: broken bonds / elements, lines: crack fronts)\n"
                 f"mean distance {fmt(pd['mean'])} h, Hausdorff {fmt(pd['hausdorff'])} h", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x [h]")
    ax.set_ylabel("y [h]")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "crack_paths.png", dpi=130)
    plt.close(fig)

    # force - displacement
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, s in enumerate(sides):
        u, f = pushing_force(s["dir"])
        ax.plot(u, f, "-", color=COLOURS[k], lw=0.9, label=s["label"])
    ax.set_xlabel("tool displacement u [h]")
    ax.set_ylabel("pushing force −F·d [E h²]")
    r = c["peak_force_ratio"], c["mean_force_ratio"]
    ax.set_title(f"{c['scenario']}: peak force ratio {fmt(r[0])}, mean force ratio {fmt(r[1])} (B/A)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "force_displacement.png", dpi=130)
    plt.close(fig)

    # energies
    names = [e["name"] for e in c["energies"] if not e["name"].startswith("balance_error")]
    vals = [[(e["a"] or 0.0, e["b"] or 0.0) for e in c["energies"] if e["name"] == n][0] for n in names]
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(names) + 2), 4.5))
    x = np.arange(len(names))
    for k in range(2):
        ax.bar(x + (k - 0.5) * 0.38, [v[k] for v in vals], 0.38, color=COLOURS[k], label=sides[k]["label"])
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=30, ha="right")
    ax.set_ylabel("energy at the end of the run [E h³]")
    ax.set_title(f"{c['scenario']}: energies (summary.json); dissipated ratio {fmt(c['dissipated_ratio'])} (B/A)",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "energies.png", dpi=130)
    plt.close(fig)
    print(f"wrote {out / 'crack_paths.png'}, {out / 'force_displacement.png'}, {out / 'energies.png'}")


if __name__ == "__main__":
    main()
