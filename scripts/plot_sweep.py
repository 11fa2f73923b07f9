#!/usr/bin/python3
"""Figures of a sweep directory (the output of `intrude sweep`), as in Pravin et al. 2021:

  work.{png,pdf}        W vs s/d, one curve per parameter set, error bars = bed-to-bed std (Figs. 10-12)
  normalized.{png,pdf}  W/W* vs s/d (Fig. 2c)
  per_area.{png,pdf}    W/A vs s/d with A_s = 2RL, A_c = pi R L / 2, inset W vs s/d (Fig. 3)
  peak.{png,pdf}        (s/d)_peak with its uncertainty vs the one parameter that differs
                        between curves (Fig. 4), when there is one

Usage: /usr/bin/python3 scripts/plot_sweep.py SWEEP_DIR [--out DIR]
Needs Debian's python3-matplotlib (installed by scripts/setup.sh).
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
    "particles.diameter": ("d", "mm", 1e3),
    "intruders.width": ("D", "mm", 1e3),
    "particles.friction": ("$\\mu$", "", 1.0),
    "intruders.shape": ("shape", "", None),
    "intruders.friction": ("$\\mu_\\mathrm{rod}$", "", 1.0),
}


def curve_label(name):
    if name in ("", "all"):
        return "all cases"
    parts = []
    for item in name.split(","):
        key, _, value = item.partition("=")
        sym, unit, scale = LABELS.get(key, (key.split(".")[-1], "", None))
        if scale is not None:
            try:
                value = f"{float(value) * scale:g}"
            except ValueError:
                pass
        parts.append(f"{sym} = {value}{(' ' + unit) if unit else ''}")
    return ", ".join(parts)


def save(fig, out, stem):
    for ext in ("png", "pdf"):
        path = os.path.join(out, f"{stem}.{ext}")
        tmp = path + ".tmp." + ext
        fig.savefig(tmp, dpi=150, bbox_inches="tight")
        os.replace(tmp, path)  # atomic
    plt.close(fig)
    print(os.path.join(out, stem + ".png"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("--out", help="where to write the figures (default: SWEEP_DIR/figures)")
    a = ap.parse_args()
    with open(os.path.join(a.sweep_dir, "sweep.json")) as f:
        sweep = json.load(f)
    out = a.out or os.path.join(a.sweep_dir, "figures")
    os.makedirs(out, exist_ok=True)
    curves = sweep["curves"]
    if not curves:
        sys.exit("no finished cases in " + a.sweep_dir)

    def series(c, key):
        pts = sorted(c["points"], key=lambda p: p["gap_over_d"])
        return [p["gap_over_d"] for p in pts], [p[key] for p in pts], [p["work_std_J"] for p in pts]

    fig, ax = plt.subplots(figsize=(5, 3.6))
    for name, c in curves.items():
        x, y, e = series(c, "work_J")
        ax.errorbar(x, y, yerr=e, marker="o", capsize=2, label=curve_label(name))
    ax.set_xlabel("gap $s/d$")
    ax.set_ylabel("total work $W$ (J)")
    ax.legend(fontsize=7)
    save(fig, out, "work")

    fig, ax = plt.subplots(figsize=(5, 3.6))
    for name, c in curves.items():
        x, y, _ = series(c, "W_over_Wstar")
        ax.plot(x, y, marker="o", label=f"{curve_label(name)} ($W^*$ = {c['W_star_J']:.3g} J)")
    ax.axhline(1.0, color="0.7", lw=0.8)
    ax.set_xlabel("gap $s/d$")
    ax.set_ylabel("$W/W^*$")
    ax.legend(fontsize=7)
    save(fig, out, "normalized")

    fig, ax = plt.subplots(figsize=(5, 3.6))
    # Upper right: W(s/d) falls towards large gaps, so that corner of the main axes is empty.
    inset = ax.inset_axes([0.60, 0.60, 0.37, 0.36])
    for name, c in curves.items():
        x, y, _ = series(c, "W_over_A_J_per_m2")
        ax.plot(x, [v / 1e3 for v in y], marker="o", label=curve_label(name))
        x, y, _ = series(c, "work_J")
        inset.plot(x, y, marker=".", lw=0.8)
    ax.set_xlabel("gap $s/d$")
    ax.set_ylabel("$W/A$ (kJ m$^{-2}$)")
    inset.set_xlabel("$s/d$", fontsize=7)
    inset.set_ylabel("$W$ (J)", fontsize=7)
    inset.tick_params(labelsize=6)
    ax.legend(fontsize=7, loc="upper left")
    save(fig, out, "per_area")

    # Peak vs the single parameter that distinguishes the curves, if there is one.
    keys = {}
    for name in curves:
        for item in name.split(","):
            k, _, v = item.partition("=")
            if k:
                keys.setdefault(k, set()).add(v)
    varying = [k for k, vs in keys.items() if len(vs) > 1]
    if len(varying) == 1:
        key = varying[0]
        sym, unit, scale = LABELS.get(key, (key.split(".")[-1], "", 1.0))
        xs, ys, es = [], [], []
        for name, c in curves.items():
            v = dict(item.partition("=")[::2] for item in name.split(","))[key]
            try:
                xs.append(float(v) * (scale or 1.0))
            except ValueError:
                xs.append(v)
            ys.append(c["peak_gap_over_d"])
            es.append(c["peak_gap_over_d_uncertainty"])
        fig, ax = plt.subplots(figsize=(4.5, 3.4))
        ax.errorbar(xs, ys, yerr=es, marker="s", capsize=3, ls="none")
        ax.set_xlabel(f"{sym}{(' (' + unit + ')') if unit else ''}")
        ax.set_ylabel("$(s/d)_\\mathrm{peak}$")
        save(fig, out, "peak")


if __name__ == "__main__":
    main()
