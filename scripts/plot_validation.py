#!/usr/bin/python3
"""Figures of a validation report (tearlab validate): crack paths and forces of the morphology
cases, the phase diagram of the cylinder cases, the concertina scaling laws (Fig. 3d, 3e), the
perforation petals, and (with --seeds) each solver's crack fronts over the seeds of a case.

usage: plot_validation.py OUTDIR   (reads OUTDIR/report.json; writes OUTDIR/figures/*.png)
"""
import json
import math
import sys
import textwrap
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

LABEL_COLOURS = {
    "no_crack": "0.7",
    "straight": "tab:green",
    "oscillatory": "tab:blue",
    "two_crack_tongue": "tab:orange",
    "concertina": "tab:red",
    "petals": "tab:purple",
}
SOLVER_MARKERS = {"lattice": "o", "fem": "s"}


def read_csv(path):
    lines = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
    names = [h.split(" [")[0] for h in lines[0].split(",")]
    rows = [list(map(float, l.split(","))) for l in lines[1:]]
    data = np.array(rows).reshape(-1, len(names))
    return {n: data[:, k] for k, n in enumerate(names)}


def scenario(run_dir):
    return tomllib.loads((Path(run_dir) / "scenario.resolved.toml").read_text())


def pushing_force(run_dir):
    h = read_csv(Path(run_dir) / "history.csv")
    d = np.array(scenario(run_dir)["tool"]["direction"], dtype=float)
    d = d / np.linalg.norm(d)
    return h["tool_displacement"], -(h["force_x"] * d[0] + h["force_y"] * d[1] + h["force_z"] * d[2])


def not_run(ax, run):
    text = run["status"] + (": " + run["reason"] if run.get("reason") else "")
    ax.text(0.5, 0.5, textwrap.fill(text, 60), ha="center", va="center", fontsize=7, transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def crack_panel(ax, case, run):
    if run["status"] != "ok":
        not_run(ax, run)
        return
    sc = scenario(run["dir"])
    sh = sc["sheet"]
    L, W = sh["length"], sh["width"]
    ax.plot([0, L, L, 0, 0], [-W / 2, -W / 2, W / 2, W / 2, -W / 2], "k-", lw=0.8)
    cp = Path(run["dir"]) / "crack_path.csv"
    if cp.exists():
        p = read_csv(cp)
        if len(p["x"]):
            ax.scatter(p["x"], p["y"], s=1.5, c=p["tool_displacement"], cmap="viridis", lw=0)
    for line in run.get("fronts", []):
        xy = np.array(line, dtype=float).reshape(-1, 2)
        ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:red", lw=0.8)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(out / "figures" / name, dpi=120)
    plt.close(fig)


def main():
    out = Path(sys.argv[1])
    (out / "figures").mkdir(exist_ok=True)
    rep = json.loads((out / "report.json").read_text())
    solvers = rep["solvers"]
    cases = rep["cases"]
    morph = [c for c in cases if c["morphology_case"]]

    # crack paths of the morphology cases
    if morph:
        fig, axes = plt.subplots(len(morph), len(solvers), figsize=(5.5 * len(solvers), 2.4 * len(morph)),
                                 squeeze=False)
        for i, c in enumerate(morph):
            for j, s in enumerate(solvers):
                run = c["runs"][s]
                crack_panel(axes[i][j], c, run)
                lab = run.get("morphology", run["status"])
                axes[i][j].set_title(f"{c['id']} ({s}): {lab}; paper {c['paper_morphology']}", fontsize=8)
        save(fig, out, "morphologies.png")

        fig, axes = plt.subplots(len(morph), 1, figsize=(8, 2.2 * len(morph)), squeeze=False)
        for i, c in enumerate(morph):
            ax = axes[i][0]
            for s in solvers:
                run = c["runs"][s]
                if run["status"] == "ok":
                    u, f = pushing_force(run["dir"])
                    ax.plot(u, f, "-", lw=0.8, label=s)
            ax.set_title(c["id"], fontsize=8)
            ax.set_ylabel("−F·d [E h²]", fontsize=7)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if ax.has_data():
                ax.legend(fontsize=7)
        axes[-1][0].set_xlabel("tool displacement u [h]")
        save(fig, out, "forces.png")

    # phase diagram: one cell per (D, r) of the cylinder cases, coloured by the label
    fig, axes = plt.subplots(1, len(solvers), figsize=(4.8 * len(solvers), 4.2), squeeze=False)
    for j, s in enumerate(solvers):
        ax = axes[0][j]
        cells = rep["derived"]["solvers"][s].get("phase_diagram", [])
        key = lambda r: math.inf if r == "inf" else r
        Ds = sorted({c["D"] for c in cells})
        rs = sorted({key(c["yield_ratio"]) for c in cells})
        groups = {}
        for c in cells:  # one cell per (D, r); its runs are the seeds
            groups.setdefault((c["D"], key(c["yield_ratio"])), []).append(c)
        for (D, r), runs in groups.items():
            x, y = Ds.index(D), rs.index(r)
            labs = [c["label"] or c["status"] for c in runs]
            top = max(set(labs), key=lambda l: (labs.count(l), -labs.index(l)))
            ax.add_patch(plt.Rectangle((x - 0.48, y - 0.48), 0.96, 0.96, facecolor=LABEL_COLOURS.get(top, "white"),
                                       edgecolor="k", alpha=0.85))
            text = top if len(runs) == 1 else f"{top}\n{labs.count(top)}/{len(runs)} seeds"
            ax.text(x, y + 0.14, text, ha="center", va="center", fontsize=6.5)
            ax.text(x, y - 0.18, "paper: " + runs[0]["paper"], ha="center", va="center", fontsize=5.5, color="0.2")
            if len(runs) > 1:  # one small square per seed, in seed order
                runs = sorted(runs, key=lambda c: c.get("seed", 1))
                wd = 0.8 / len(runs)
                for k, c in enumerate(runs):
                    lab = c["label"] or c["status"]
                    ax.add_patch(plt.Rectangle((x - 0.4 + k * wd, y - 0.44), 0.9 * wd, 0.14,
                                               facecolor=LABEL_COLOURS.get(lab, "white"), edgecolor="k", lw=0.5))
        ax.set_xticks(range(len(Ds)))
        ax.set_xticklabels([f"{d:g}" for d in Ds])
        ax.set_yticks(range(len(rs)))
        ax.set_yticklabels(["brittle" if math.isinf(r) else f"{r:g}" for r in rs])
        ax.set_xlim(-0.6, len(Ds) - 0.4)
        ax.set_ylim(-0.6, len(rs) - 0.4)
        ax.set_xlabel("D / h")
        ax.set_ylabel("(σ_y/E) / γ_s")
        ax.set_title(f"{s}: morphology of the cylinder cases\n(paper: straight for D ≤ 10 h, one crack for "
                     f"σ_y/E ≥ γ_s/2)", fontsize=8)
    handles = [plt.Line2D([], [], marker="s", ls="", color=c, markeredgecolor="k", markersize=9, label=l)
               for l, c in LABEL_COLOURS.items()]
    fig.legend(handles=handles, fontsize=6, loc="lower center", ncol=len(handles))
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(out / "figures" / "phase_diagram.png", dpi=120)
    plt.close(fig)

    # concertina: lambda vs w, w vs x
    fig_l, ax_l = plt.subplots(figsize=(6, 4.5))
    fig_w, ax_w = plt.subplots(figsize=(6, 4.5))
    any_l = any_w = False
    for s in solvers:
        con = rep["derived"]["solvers"][s].get("concertina", {})
        pts = [p for p in con.get("points", []) if p["mean_tongue_width"] and p["fold_wavelength"]]
        if pts:
            any_l = True
            w = np.array([p["mean_tongue_width"] for p in pts])
            lam = np.array([p["fold_wavelength"] for p in pts])
            ax_l.loglog(w, lam, SOLVER_MARKERS.get(s, "o"), label=f"{s}")
            fit = con["lambda_w"]
            if fit["exponent"] is not None:
                ww = np.linspace(w.min(), w.max(), 20)
                ax_l.loglog(ww, fit["prefactor"] * ww ** fit["exponent"], "-", lw=0.8,
                            label=f"{s} fit: exponent {fit['exponent']:.2f}")
        wx = con.get("w_x", {})
        if wx.get("x"):
            any_w = True
            x = np.array(wx["x"])
            w = np.array(wx["w"])
            ax_w.loglog(x, w, SOLVER_MARKERS.get(s, "o"), ms=3, label=f"{s} (tongue width)")
            if wx["exponent"] is not None:
                xx = np.linspace(x.min(), x.max(), 20)
                ax_w.loglog(xx, wx["prefactor"] * xx ** wx["exponent"], "-", lw=0.8,
                            label=f"{s} fit: exponent {wx['exponent']:.2f}")
    ww = np.logspace(0.5, 2.5, 20)
    ax_l.loglog(ww, 2.1 * ww ** (2.0 / 3.0), "k--", lw=0.8, label="paper: λ = 2.1 w^{2/3} h^{1/3}")
    xx = np.logspace(0.5, 2.5, 20)
    ax_w.loglog(xx, 2.4 * xx ** 0.75, "k--", lw=0.8, label="paper: w = 2.4 h^{1/4} x^{3/4}")
    for ax, any_data, what in ((ax_l, any_l, "blade cases with a fold period and a tongue"),
                               (ax_w, any_w, "tongue between two cracks")):
        if not any_data:
            ax.text(0.5, 0.5, f"no {what}", ha="center", va="center", transform=ax.transAxes, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    ax_l.set_xlabel("mean tongue width w [h]")
    ax_l.set_ylabel("fold wavelength λ [h]")
    ax_l.set_title("concertina folds (Fig. 3d)", fontsize=9)
    ax_w.set_xlabel("tongue length x [h]")
    ax_w.set_ylabel("tongue width w [h]")
    ax_w.set_title("tongue width (Fig. 3e)", fontsize=9)
    save(fig_l, out, "concertina_lambda_w.png")
    save(fig_w, out, "concertina_w_x.png")

    # perforation
    cones = [c for c in cases if c["kind"] == "cone"]
    if cones:
        fig, axes = plt.subplots(len(cones), len(solvers), figsize=(4.2 * len(solvers), 4.0 * len(cones)),
                                 squeeze=False)
        for i, c in enumerate(cones):
            for j, s in enumerate(solvers):
                ax = axes[i][j]
                run = c["runs"][s]
                if run["status"] != "ok":
                    not_run(ax, run)
                    continue
                crack_panel(ax, c, run)
                sc = scenario(run["dir"])
                x0, y0 = sc["tool"]["start"][0], sc["tool"]["start"][1]
                R = 0.5 * min(sc["sheet"]["length"], sc["sheet"]["width"])
                for a in run.get("petal_angles_deg", []):
                    t = math.radians(a)
                    ax.plot([x0, x0 + R * math.cos(t)], [y0, y0 + R * math.sin(t)], ":", color="tab:purple", lw=0.8)
                ax.set_title(f"{c['id']} ({s}): {run['petals']} petals", fontsize=8)
        save(fig, out, "perforation.png")
    # each solver's crack fronts over the seeds of a case (report.json "ensembles")
    ens = rep.get("ensembles", [])
    if ens:
        by_id = {c["id"]: c for c in cases}
        fig, axes = plt.subplots(len(ens), len(solvers), figsize=(5.5 * len(solvers), 2.4 * len(ens)),
                                 squeeze=False)
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for i, e in enumerate(ens):
            for j, s in enumerate(solvers):
                ax = axes[i][j]
                se = e["solvers"].get(s, {})
                seeds = se.get("seeds", [])
                if not seeds:
                    ax.text(0.5, 0.5, "no finished run", ha="center", va="center", fontsize=7, transform=ax.transAxes)
                    ax.set_xticks([])
                    ax.set_yticks([])
                    continue
                drawn_sheet = False
                for k, (seed, case_id) in enumerate(zip(seeds, se.get("cases", []))):
                    case = by_id.get(case_id)
                    run = case["runs"][s] if case else None
                    if not run or run["status"] != "ok":
                        continue
                    if not drawn_sheet:
                        sh = scenario(run["dir"])["sheet"]
                        L, W = sh["length"], sh["width"]
                        ax.plot([0, L, L, 0, 0], [-W / 2, -W / 2, W / 2, W / 2, -W / 2], "k-", lw=0.8)
                        drawn_sheet = True
                    col = colours[k % len(colours)]
                    for n, line in enumerate(run.get("fronts", [])):
                        xy = np.array(line, dtype=float).reshape(-1, 2)
                        ax.plot(xy[:, 0], xy[:, 1], "-", color=col, lw=0.9,
                                label=f"seed {seed}: {run.get('morphology', '')}" if n == 0 else None)
                pairs = [d for d in se.get("path_pairs", []) if d is not None]
                spread = f"; seed to seed {np.mean(pairs):.2f} h" if pairs else ""
                ax.set_title(f"{e['case']} ({s}){spread}", fontsize=8)
                ax.set_aspect("equal")
                ax.tick_params(labelsize=7)
                if ax.has_data():
                    ax.legend(fontsize=6, loc="upper left")
        save(fig, out, "seed_ensembles.png")
    print(f"wrote the figures in {out / 'figures'}")


if __name__ == "__main__":
    main()
