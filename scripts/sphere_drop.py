#!/usr/bin/python3
"""A ball dropped onto a bed from several heights (examples/intruders/sphere_drop.toml).

For each drop height H the ball starts just above the grains with the speed of a fall from H,
sqrt(2 g H); the run gives its final penetration d (of its lowest point below the free
surface). Two fits:
  Uehara et al., PRL 90, 194301 (2003): d = A H_t^(1/3) at fixed ball, H_t = H + d the total
    drop distance; the exponent is fitted freely (log-log least squares) with its standard error.
  Katsuragi & Durian, Nature Phys. 3, 420 (2007): m z'' = m g - m z'^2 / d1 - k z (z the depth
    below the surface, positive down) while the ball moves down in the bed; the grains' force
    F_z = m z'^2 / d1 + k z is linear in (z'^2, z): least squares give d1 and k (with standard
    errors) per height.
Writes OUT/drop.csv, OUT/drop.json and OUT/drop.png.

usage: scripts/sphere_drop.py [--heights 0.02,0.05,...] [--out runs/sphere_drop]
                              [--threads N] [--bin build/apps/intrude/intrude] [--set k=v ...]
Runs already finished (OUT/H*/summary.json) are not run again.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np

G = 9.81


def read_body(path):
    with open(path) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head = rows[0]
    return {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(head)}


def fit_power(x, y):
    """y = A x^b by least squares in logs; returns A, b, standard error of b."""
    lx, ly = np.log(x), np.log(y)
    X = np.vstack([np.ones_like(lx), lx]).T
    coef, res, _, _ = np.linalg.lstsq(X, ly, rcond=None)
    n = len(x)
    resid = ly - X @ coef
    s2 = resid @ resid / max(n - 2, 1)
    cov = s2 * np.linalg.inv(X.T @ X)
    return math.exp(coef[0]), coef[1], math.sqrt(cov[1, 1])


def fit_katsuragi(b, mass):
    """F_z = m v^2 / d1 + k z over the samples with the ball in the bed moving down."""
    z = b["depth_m"]
    v = -b["vz_m_s"]
    sel = (z > 0.0) & (v > 0.0)
    if sel.sum() < 5:
        return None
    X = np.vstack([mass * v[sel] ** 2, z[sel]]).T
    y = b["fz_N"][sel]
    coef, _, _, _ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    s2 = resid @ resid / max(len(y) - 2, 1)
    cov = s2 * np.linalg.inv(X.T @ X)
    inv_d1, k = coef
    se_inv, se_k = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])
    d1 = 1.0 / inv_d1 if inv_d1 > 0 else float("nan")
    return {"d1_m": d1, "d1_se_m": se_inv / inv_d1**2 if inv_d1 > 0 else float("nan"),
            "k_N_per_m": k, "k_se_N_per_m": se_k, "samples": int(sel.sum()),
            "r2": 1.0 - (resid @ resid) / ((y - y.mean()) @ (y - y.mean()))}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--heights", default="0.02,0.05,0.1,0.2,0.4")
    ap.add_argument("--out", default="runs/sphere_drop")
    ap.add_argument("--config", default="examples/intruders/sphere_drop.toml")
    ap.add_argument("--bin", default="build/apps/intrude/intrude")
    ap.add_argument("--threads", default="0")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    heights = [float(h) for h in a.heights.split(",")]
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for h in heights:
        run = os.path.join(a.out, f"H{h:g}")
        summary = os.path.join(run, "summary.json")
        if not os.path.exists(summary):
            v0 = math.sqrt(2 * G * h)
            cmd = [a.bin, "run", a.config, "--out", run, "--quiet",
                   "--set", f"intruders[0].velocity=[0, 0, {-v0!r}]",
                   "--set", f"run.threads={a.threads}"]
            for s in a.set:
                cmd += ["--set", s]
            print(" ".join(cmd), file=sys.stderr)
            subprocess.run(cmd, check=True)
        with open(summary) as f:
            s = json.load(f)
        spec = s["config"]["intruders"][0]
        radius, density = spec["radius"], spec["density"]
        mass = density * 4.0 / 3.0 * math.pi * radius**3
        b = read_body(os.path.join(run, "bodies", "ball.csv"))
        d = float(b["depth_m"][-1])
        # The ball starts above the free surface: count its fall to the surface into H.
        h_total = h - float(b["depth_m"][0]) + d
        rest = bool(abs(b["vz_m_s"][-1]) < 0.05 * math.sqrt(2 * G * h))
        kd = fit_katsuragi(b, mass)
        rows.append({"H_m": h, "H_total_m": h_total, "depth_m": d, "at_rest": rest,
                     "mass_kg": mass, **({} if kd is None else kd)})
    A, b_exp, b_se = fit_power(np.array([r["H_total_m"] for r in rows]),
                               np.array([r["depth_m"] for r in rows]))
    result = {"uehara": {"A": A, "exponent": b_exp, "exponent_se": b_se, "expected": 1 / 3},
              "runs": rows}
    with open(os.path.join(a.out, "drop.json"), "w") as f:
        json.dump(result, f, indent=2)
    with open(os.path.join(a.out, "drop.csv"), "w") as f:
        keys = list(rows[0].keys())
        for r in rows:
            for k in r:
                if k not in keys:
                    keys.append(k)
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    print(f"Uehara: d = {A:.4g} H_t^{b_exp:.3f} (+- {b_se:.3f}; expected 1/3)")
    for r in rows:
        print(f"H = {r['H_m']:g} m: d = {r['depth_m'] * 1e3:.2f} mm, H_t = {r['H_total_m']:.4f} m, "
              f"rest {r['at_rest']}, d1 = {r.get('d1_m', float('nan')) * 1e3:.1f} mm, "
              f"k = {r.get('k_N_per_m', float('nan')):.1f} N/m, R2 = {r.get('r2', float('nan')):.2f}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
        ht = np.array([r["H_total_m"] for r in rows])
        ax[0].loglog(ht, [r["depth_m"] for r in rows], "o", label="intrude")
        xs = np.geomspace(ht.min(), ht.max(), 50)
        ax[0].loglog(xs, A * xs**b_exp, "-", label=f"fit: exponent {b_exp:.2f} ± {b_se:.2f}")
        ax[0].loglog(xs, A * ht[0] ** (b_exp - 1 / 3) * xs ** (1 / 3), "--", label="1/3")
        ax[0].set_xlabel("total drop distance H + d (m)")
        ax[0].set_ylabel("penetration d (m)")
        ax[0].legend(fontsize=8)
        for r, h in zip(rows, heights):
            bb = read_body(os.path.join(a.out, f"H{h:g}", "bodies", "ball.csv"))
            ax[1].plot(bb["depth_m"] * 1e3, bb["fz_N"], lw=0.7, label=f"H = {h:g} m")
        ax[1].set_xlabel("depth of the ball's bottom (mm)")
        ax[1].set_ylabel("F_z of the grains (N)")
        ax[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "drop.png"), dpi=120)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
