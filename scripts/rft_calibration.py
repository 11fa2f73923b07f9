#!/usr/bin/python3
"""alpha(beta, gamma) of resistive force theory measured by DEM: a thin plate tilted by beta,
buried straight down, then moved along the direction gamma (docs/rft.md).

  rft_calibration.py sweep OUT.toml [--grid 7] [--speed 0.1] [--bury-speed 0.3] [--depth 0.025]
                                    [--travel 0.015] [--pairs B:G,B:G,...] [--seeds 1]
      writes an `intrude sweep` file over examples/rft/plate_cell.toml: one case per (beta,
      gamma) on a grid over [-90, 90] degrees (or the listed pairs), zipped: the plate is pushed
      straight down at bury-speed until its centre is `depth` below the free surface, then moved
      `travel` along gamma at `speed`.
  rft_calibration.py analyze SWEEP_DIR [--out DIR] [--figure PNG]
      reads the finished cases: alpha_z, alpha_x (N/m^3) with their uncertainties, zeta =
      alpha_z(0, 90), the generic shape of Li et al. 2013 scaled by zeta beside them; writes
      alpha.csv and summary.json to DIR (default SWEEP_DIR/rft) and the maps of Li et al.
      Fig. 2 (DEM and generic) to the figure.

Conventions (those of rft.hpp): the plate's downward-facing normal tilts by beta towards +x
(orientation = [0, 1, 0, -beta]); the second segment moves it at `speed` along
(cos gamma, 0, -sin gamma); alpha_z is the vertical force per plate area and centre depth, up
positive; alpha_x the horizontal one along -x. A case's alpha is the least-squares slope of the
force against A |z_c| (z_c the plate centre's depth) over the samples of the second segment
after the first 5 mm of travel with the plate wholly below the surface; its uncertainty is the
standard error of that slope over five blocks of the window.
"""
import argparse
import csv
import json
import math
import os
import pathlib
import sys
import tomllib

import numpy as np

LENGTH, WIDTH, THICKNESS = 0.03, 0.02, 0.002  # the plate of plate_cell.toml, m
START_HEIGHT = 0.0005
SKIP = 0.005  # m of travel in the second segment left out (the turn of the motion)

# Li, Zhang & Goldman, Science 339, 1408 (2013), generic coefficients.
A00, A10, B11, B01, BM11 = 0.206, 0.169, 0.212, 0.358, 0.055
C11, C01, CM11, D10 = -0.124, 0.253, 0.007, 0.088


def li_generic(beta, gamma):
    az = (A00 + A10 * np.cos(2 * beta) + B11 * np.sin(2 * beta + gamma) + B01 * np.sin(gamma) +
          BM11 * np.sin(-2 * beta + gamma))
    ax = (C11 * np.cos(2 * beta + gamma) + C01 * np.cos(gamma) + CM11 * np.cos(-2 * beta + gamma) +
          D10 * np.sin(2 * beta))
    return az, ax


def half_height(beta):
    return 0.5 * LENGTH * abs(math.sin(beta)) + 0.5 * THICKNESS * abs(math.cos(beta))


def fmt(x):
    return f"{x:.6g}"


def write_sweep(a):
    if a.pairs:
        pairs = [tuple(float(v) for v in p.split(":")) for p in a.pairs.split(",")]
    else:
        grid = np.linspace(-90.0, 90.0, a.grid)
        pairs = [(b, g) for b in grid for g in grid]
    orient, segs, seeds = [], [], []
    for seed in range(1, a.seeds + 1):
        for b_deg, g_deg in pairs:
            b, g = math.radians(b_deg), math.radians(g_deg)
            down = a.depth + half_height(b) + START_HEIGHT  # bury the centre at a.depth
            t1 = down / a.bury_speed
            v2 = tuple(0.0 if abs(c) < 1e-12 else c
                       for c in (a.speed * math.cos(g), 0.0, -a.speed * math.sin(g)))
            orient.append(f"[0, 1, 0, {fmt(-b_deg)}]")
            segs.append(f"[{{duration = {fmt(t1)}, velocity = [0, 0, {fmt(-a.bury_speed)}]}}, "
                        f"{{velocity = [{fmt(v2[0])}, 0, {fmt(v2[2])}]}}]")
            seeds.append(str(seed))
    durations = []
    for s in segs:
        t1 = float(s.split("duration = ")[1].split(",")[0])
        durations.append(fmt(t1 + a.travel / a.speed))
    out = pathlib.Path(a.out)
    base = os.path.relpath(pathlib.Path(__file__).resolve().parent.parent / "examples" / "rft" /
                           "plate_cell.toml", out.resolve().parent)
    lines = [
        "# alpha(beta, gamma) by DEM: written by scripts/rft_calibration.py sweep "
        f"(centre buried to {a.depth} m at {a.bury_speed} m/s, then {a.travel} m along gamma at "
        f"{a.speed} m/s)",
        f'base = "{base}"', 'mode = "zip"', "threads_per_case = 1", "[vary]",
        '"intruders[0].orientation" = [' + ", ".join(orient) + "]",
        '"intruders[0].segments" = [' + ", ".join(segs) + "]",
        '"run.duration" = [' + ", ".join(durations) + "]",
        '"bed.seed" = [' + ", ".join(seeds) + "]",
    ]
    out.write_text("\n".join(lines) + "\n")
    print(f"{out}: {len(orient)} cases")


def case_alpha(case):
    cfg = tomllib.loads((case / "config.toml").read_text())
    body = cfg["intruders"][0]
    beta = math.radians(-body["orientation"][3])
    seg = body["segments"]
    t1 = seg[0]["duration"]
    v2 = seg[1]["velocity"]
    speed = math.hypot(v2[0], v2[2])
    gamma = math.atan2(-v2[2], v2[0])
    summary = json.loads((case / "summary.json").read_text())
    surface = summary["bed"]["surface_height_m"]
    rows = list(csv.DictReader(line for line in open(case / "bodies" / "plate.csv")
                               if not line.startswith("#")))
    t = np.array([float(r["time_s"]) for r in rows])
    zc = surface - np.array([float(r["z_m"]) for r in rows])  # centre depth
    fx = np.array([float(r["fx_N"]) for r in rows])
    fz = np.array([float(r["fz_N"]) for r in rows])
    area = LENGTH * WIDTH
    keep = (t >= t1 + SKIP / speed) & (zc > half_height(beta))
    n = int(keep.sum())
    if n < 10:
        return None
    x = area * zc[keep]

    def slope(y):
        s = float(np.dot(x, y) / np.dot(x, x))
        blocks = [b for b in np.array_split(np.arange(n), 5) if len(b) > 1]
        vals = [float(np.dot(x[b], y[b]) / np.dot(x[b], x[b])) for b in blocks]
        err = float(np.std(vals, ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else float("nan")
        return s, err

    az, az_err = slope(fz[keep])
    axm, ax_err = slope(-fx[keep])
    # The sweep file holds six digits: angles to 0.001 degree, speeds to four digits.
    return {"beta_deg": round(math.degrees(beta), 3) + 0.0,
            "gamma_deg": round(math.degrees(gamma), 3) + 0.0,
            "seed": cfg["bed"]["seed"], "speed_m_s": float(f"{speed:.4g}"), "alpha_z_N_m3": az,
            "alpha_z_err_N_m3": az_err, "alpha_x_N_m3": axm, "alpha_x_err_N_m3": ax_err,
            "samples": n, "particle_steps": summary["particles"] * summary["steps"],
            "wall_time_s": summary["wall_time_s"], "centre_depth_min_m": float(zc[keep].min()),
            "centre_depth_max_m": float(zc[keep].max()), "case": case.name}


def analyze(a):
    sweep = pathlib.Path(a.sweep_dir)
    out = pathlib.Path(a.out) if a.out else sweep / "rft"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for case in sorted((sweep / "cases").iterdir()):
        if (case / "summary.json").exists():
            r = case_alpha(case)
            if r:
                rows.append(r)
    if not rows:
        sys.exit(f"{sweep}: no finished case")
    # Seeds of one (beta, gamma): their mean, and their spread beside the window's error.
    cells = {}
    for r in rows:
        cells.setdefault((r["beta_deg"], r["gamma_deg"], r["speed_m_s"]), []).append(r)
    table = []
    for (b, g, v), rs in sorted(cells.items()):
        az = np.array([r["alpha_z_N_m3"] for r in rs])
        ax = np.array([r["alpha_x_N_m3"] for r in rs])
        ez = math.sqrt(sum(r["alpha_z_err_N_m3"] ** 2 for r in rs)) / len(rs)
        ex = math.sqrt(sum(r["alpha_x_err_N_m3"] ** 2 for r in rs)) / len(rs)
        if len(rs) > 1:  # bed-to-bed spread of the mean, in quadrature
            ez = math.hypot(ez, float(np.std(az, ddof=1)) / math.sqrt(len(rs)))
            ex = math.hypot(ex, float(np.std(ax, ddof=1)) / math.sqrt(len(rs)))
        table.append({"beta_deg": b, "gamma_deg": g, "speed_m_s": v, "seeds": len(rs),
                      "alpha_z_N_m3": float(az.mean()), "alpha_z_err_N_m3": ez,
                      "alpha_x_N_m3": float(ax.mean()), "alpha_x_err_N_m3": ex,
                      "samples": sum(r["samples"] for r in rs)})
    ref = [t for t in table if abs(t["beta_deg"]) < 1e-6 and abs(t["gamma_deg"] - 90) < 1e-6]
    result = {"cases": len(rows), "cells": len(table),
              "particle_steps": sum(r["particle_steps"] for r in rows),
              "wall_time_s": sum(r["wall_time_s"] for r in rows)}
    if ref:
        zeta, zeta_err = ref[0]["alpha_z_N_m3"], ref[0]["alpha_z_err_N_m3"]
        result.update({"zeta_N_m3": zeta, "zeta_err_N_m3": zeta_err})
        dz, dx = [], []
        for t in table:
            gz, gx = li_generic(math.radians(t["beta_deg"]), math.radians(t["gamma_deg"]))
            t["alpha_z_generic_N_m3"] = zeta * float(gz)
            t["alpha_x_generic_N_m3"] = zeta * float(gx)
            dz.append((t["alpha_z_N_m3"] - zeta * gz) / zeta)
            dx.append((t["alpha_x_N_m3"] - zeta * gx) / zeta)
        dz, dx = np.array(dz), np.array(dx)
        result.update({
            "rms_dz_over_zeta": float(np.sqrt(np.mean(dz ** 2))),
            "rms_dx_over_zeta": float(np.sqrt(np.mean(dx ** 2))),
            "max_dz_over_zeta": float(np.abs(dz).max()),
            "max_dx_over_zeta": float(np.abs(dx).max()),
            "cells_within_0.1_zeta": int(np.sum((np.abs(dz) <= 0.1) & (np.abs(dx) <= 0.1))),
        })
    keys = list(table[0].keys())
    for t in table:
        for k in t:
            if k not in keys:
                keys.append(k)
    with open(out / "alpha.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for t in table:
            w.writerow(t)
    (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    if a.figure and ref:
        draw(table, result["zeta_N_m3"], a.figure)


def draw(table, zeta, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    bs = sorted({t["beta_deg"] for t in table})
    gs = sorted({t["gamma_deg"] for t in table})
    grid = {(t["beta_deg"], t["gamma_deg"]): t for t in table}
    fig, axes = plt.subplots(2, 2, figsize=(8.5, 7), constrained_layout=True)
    for row, comp in enumerate(("z", "x")):
        dem = np.full((len(gs), len(bs)), np.nan)
        for i, g in enumerate(gs):
            for j, b in enumerate(bs):
                if (b, g) in grid:
                    dem[i, j] = grid[(b, g)][f"alpha_{comp}_N_m3"] / zeta
        bb, gg = np.meshgrid(np.radians(np.linspace(-90, 90, 91)), np.radians(np.linspace(-90, 90, 91)))
        gz, gx = li_generic(bb, gg)
        gen = gz if comp == "z" else gx
        lim = max(np.nanmax(np.abs(dem)), np.abs(gen).max())
        db = (bs[-1] - bs[0]) / max(1, len(bs) - 1)
        dg = (gs[-1] - gs[0]) / max(1, len(gs) - 1)
        cells = [bs[0] - db / 2, bs[-1] + db / 2, gs[0] - dg / 2, gs[-1] + dg / 2]
        for col, (data, title, ext) in enumerate(((dem, "DEM", cells),
                                                  (gen, "generic (Li et al. 2013)",
                                                   [-90, 90, -90, 90]))):
            ax = axes[row, col]
            im = ax.imshow(data, origin="lower", extent=ext, cmap="RdBu_r", vmin=-lim, vmax=lim,
                           aspect="auto", interpolation="nearest" if col == 0 else "bilinear")
            ax.set_title(f"alpha_{comp} / zeta, {title}")
            ax.set_xlabel("beta (deg)")
            ax.set_ylabel("gamma (deg)")
            fig.colorbar(im, ax=ax)
    fig.suptitle(f"zeta = {zeta:.3g} N/m^3")
    fig.savefig(path, dpi=120)
    print(f"figure {path}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sweep")
    s.add_argument("out")
    s.add_argument("--grid", type=int, default=7)
    s.add_argument("--speed", type=float, default=0.1)
    s.add_argument("--bury-speed", type=float, default=0.3)
    s.add_argument("--depth", type=float, default=0.025)
    s.add_argument("--travel", type=float, default=0.015)
    s.add_argument("--pairs", default="")
    s.add_argument("--seeds", type=int, default=1)
    n = sub.add_parser("analyze")
    n.add_argument("sweep_dir")
    n.add_argument("--out", default="")
    n.add_argument("--figure", default="")
    a = p.parse_args()
    write_sweep(a) if a.cmd == "sweep" else analyze(a)


if __name__ == "__main__":
    main()
