#!/usr/bin/python3
"""Plots a run's crack path (crack_path.csv) in the reference configuration, with the sheet
outline, the notch and the tool's path, coloured by the time each bond broke.

usage: plot_crack_path.py OUTDIR [PNG]   (default PNG: OUTDIR/crack_path.png)
"""
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read_csv(path):
    lines = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
    names = [h.split(" [")[0] for h in lines[0].split(",")]
    rows = [list(map(float, l.split(","))) for l in lines[1:]]
    data = np.array(rows).reshape(-1, len(names))
    return {n: data[:, k] for k, n in enumerate(names)}


def main():
    out = Path(sys.argv[1])
    png = Path(sys.argv[2]) if len(sys.argv) > 2 else out / "crack_path.png"
    sc = tomllib.loads((out / "scenario.resolved.toml").read_text())
    sh, tool = sc["sheet"], sc["tool"]
    L, W = sh["length"], sh["width"]
    c = read_csv(out / "crack_path.csv")
    fig, ax = plt.subplots(figsize=(10, 10 * W / L + 1.2))
    ax.plot([0, L, L, 0, 0], [-W / 2, -W / 2, W / 2, W / 2, -W / 2], "k-", lw=1)
    if sh["notch_length"] > 0:
        nl, nw, ny = sh["notch_length"], sh["notch_width"], sh["notch_y"]
        ax.fill([0, nl, nl, 0], [ny - nw / 2, ny - nw / 2, ny + nw / 2, ny + nw / 2], color="0.85")
    s0 = np.array(tool["start"])
    d = np.array(tool["direction"])
    d = d / np.linalg.norm(d)
    s1 = s0 + d * tool["travel"]
    ax.plot([s0[0], s1[0]], [s0[1], s1[1]], "b--", lw=0.8, label="tool axis path")
    if len(c["x"]):
        tension = c["mode"] == 1
        sc1 = ax.scatter(c["x"][tension], c["y"][tension], c=c["tool_displacement"][tension], s=3,
                         cmap="viridis", marker="o", label="broken in tension")
        ax.scatter(c["x"][~tension], c["y"][~tension], c=c["tool_displacement"][~tension], s=6,
                   cmap="viridis", marker="x", label="broken in shear")
        fig.colorbar(sc1, ax=ax, label="tool displacement when broken [h]", shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [h]")
    ax.set_ylabel("y [h]")
    ax.set_title(f"{out.name}: {len(c['x'])} broken bonds (reference configuration)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
