#!/usr/bin/python3
"""Figures of `intrude analyze` output (Pravin et al. 2021 Figs. 5-9, 13-15).

  /usr/bin/python3 scripts/plot_analysis.py RUN_DIR      -> RUN_DIR/analysis/figures/
      profiles_vy, profiles_vz   V_y/U0 and V_z/U0 vs y/d below the rods, one curve per depth
      strain_rate                |eps| map over (y/d, z/d) at z ~ 4 cm, averaged along x
      force_pdf                  P(f_n/<f_n>) at rest and during intrusion (log axis)
      force_chains               contacts with f_n > <f_n> under the rods, width ~ f_n
  /usr/bin/python3 scripts/plot_analysis.py SWEEP_DIR    -> SWEEP_DIR/figures/strong_forces
      number of very strong forces (f_n > 6 <f_n>) at z ~ 4 cm beside W, vs s/d (Fig. 8b)
Each as PNG and PDF (Debian's python3-matplotlib).
"""
import csv
import json
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def save(fig, out, stem):
    os.makedirs(out, exist_ok=True)
    for ext in ("png", "pdf"):
        path = os.path.join(out, f"{stem}.{ext}")
        fig.savefig(path + ".tmp." + ext, dpi=150, bbox_inches="tight")
        os.replace(path + ".tmp." + ext, path)
    plt.close(fig)
    print(os.path.join(out, stem + ".png"))


def run_figures(run):
    a = os.path.join(run, "analysis")
    out = os.path.join(a, "figures")
    prof = defaultdict(list)
    for r in rows(os.path.join(a, "velocity_profiles.csv")):
        prof[r["label"]].append((float(r["y_over_d"]), float(r["vy_over_U0"]), float(r["vz_over_U0"])))
    for comp, idx in (("vy", 1), ("vz", 2)):
        fig, ax = plt.subplots(figsize=(5.5, 3.5))
        for label, pts in prof.items():
            pts.sort()
            ax.plot([p[0] for p in pts], [p[idx] for p in pts], lw=1, label=label.replace("z", "z = "))
        ax.axhline(0, color="0.7", lw=0.6)
        ax.set_xlabel("$y/d$")
        ax.set_ylabel(f"$V_{comp[1]}/U_0$")
        ax.legend(fontsize=6, ncol=2)
        save(fig, out, f"profiles_{comp}")
    sr = os.path.join(a, "strain_rate.csv")
    if os.path.exists(sr):
        data = rows(sr)
        ys = sorted({float(r["y_over_d"]) for r in data})
        zs = sorted({float(r["z_over_d"]) for r in data})
        iy = {v: i for i, v in enumerate(ys)}
        iz = {v: i for i, v in enumerate(zs)}
        grid = [[0.0] * len(ys) for _ in zs]
        for r in data:
            grid[iz[float(r["z_over_d"])]][iy[float(r["y_over_d"])]] = float(r["strain_rate_per_s"])
        fig, ax = plt.subplots(figsize=(5.5, 3.8))
        im = ax.imshow(grid, origin="lower", extent=[ys[0], ys[-1], zs[0], zs[-1]], aspect="equal", cmap="magma")
        fig.colorbar(im, ax=ax, label="$|\\bar\\epsilon|$ (s$^{-1}$)")
        ax.set_xlabel("$y/d$")
        ax.set_ylabel("$z/d$ (from the rods' bottom)")
        ax.set_title(data[0]["label"].replace("z", "z = "), fontsize=8)
        save(fig, out, "strain_rate")
    pdf = defaultdict(list)
    for r in rows(os.path.join(a, "force_pdf.csv")):
        pdf[r["label"]].append((float(r["fn_over_mean"]), float(r["probability_density"])))
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, pts in pdf.items():
        if label not in ("rest", "z4.00cm") and len(pdf) > 2:
            continue
        pts = [p for p in pts if p[1] > 0]
        ax.semilogy([p[0] for p in pts], [p[1] for p in pts], marker=".", lw=0.8,
                    label="at rest" if label == "rest" else label.replace("z", "z = "))
    ax.axvline(6, color="0.6", ls="--", lw=0.8)
    ax.set_xlabel("$f_n/\\langle f_n\\rangle$")
    ax.set_ylabel("probability density")
    ax.legend(fontsize=7)
    save(fig, out, "force_pdf")
    fc = os.path.join(a, "force_chains.csv")
    if os.path.exists(fc):
        data = rows(fc)
        segs = [((float(r["y0_over_d"]), float(r["z0_over_d"])), (float(r["y1_over_d"]), float(r["z1_over_d"])))
                for r in data]
        widths = [0.3 + 0.4 * float(r["fn_over_mean"]) for r in data]
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.add_collection(LineCollection(segs, linewidths=widths, colors="k"))
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_xlabel("$y/d$")
        ax.set_ylabel("$z/d$ (from the rods' bottom)")
        ax.set_title("contacts with $f_n > \\langle f_n\\rangle$" + (f", {data[0]['label']}" if data else ""), fontsize=8)
        save(fig, out, "force_chains")


def sweep_figure(sweep):
    pts = []
    for case in sorted(os.listdir(os.path.join(sweep, "cases"))):
        d = os.path.join(sweep, "cases", case)
        counts = os.path.join(d, "analysis", "force_counts.csv")
        if not os.path.exists(counts):
            continue
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        c = s["config"]
        dd = c["particles"].get("diameter") or 0.5 * (c["particles"]["diameter_min"] + c["particles"]["diameter_max"])
        best = min(rows(counts), key=lambda r: abs(float(r["depth_m"]) - 0.04) if r["label"] != "rest" else 1e9)
        pts.append((c["intruders"]["gap"] / dd, s["work_J"], int(best["very_strong"])))
    if not pts:
        sys.exit("no analysed cases: run `intrude analyze SWEEP_DIR` first")
    pts.sort()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color="C0")
    ax.set_xlabel("gap $s/d$")
    ax.set_ylabel("total work $W$ (J)", color="C0")
    ax2 = ax.twinx()
    ax2.plot([p[0] for p in pts], [p[2] for p in pts], "s--", color="C3")
    ax2.set_ylabel("very strong forces ($f_n > 6\\langle f_n\\rangle$)", color="C3")
    save(fig, os.path.join(sweep, "figures"), "strong_forces")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    target = sys.argv[1]
    if os.path.exists(os.path.join(target, "cases")):
        sweep_figure(target)
    else:
        run_figures(target)
