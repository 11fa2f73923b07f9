#!/usr/bin/python3
"""Contact network of settled beds at rest: forces, stress and its anisotropy, by depth.

Usage:
  /usr/bin/python3 bench/vs-liggghts/bed_stress.py RUN_DIR [RUN_DIR ...]

RUN_DIR is an `intrude run` output directory (bed.csv and config.toml). At rest the damping
forces vanish, so the normal force of a contact is the Hertz elastic force of its overlap,
f = 4/3 Y* sqrt(R*) delta^(3/2) (docs/physics.md, Eq. A1); the tangential forces are left out.
Per bed it prints:
  - contacts, mean normal force <f_n>, and the fractions above 2 and 6 <f_n> (the paper's
    "very strong forces" are > 6 <f_n>);
  - per depth band (fractions of the bed top): the contact stress
    sigma_ab = (1/V) sum_c f_a l_b over contacts with their midpoint in the band and 3 d away
    from the side walls, the ratio K = (sigma_xx + sigma_yy) / (2 sigma_zz) of horizontal to
    vertical stress, and the coefficient of variation of f_n / <f_n in the band> (the width of
    the local force distribution, without the increase of the forces with depth);
  - the ratio of the mean force of near-vertical contacts (|n_z| > 0.8) to near-horizontal ones
    (|n_z| < 0.3) in the lower half.
Used to compare preparations (docs/performance.md, "Bed preparation vs LIGGGHTS"; the tables in
bench/results/2026-12-17-performance-history.md, "Why the force networks differ").
"""
import sys
import tomllib
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

BANDS = ((0.05, 0.3), (0.3, 0.55), (0.55, 0.8))


def config_of(run_dir):
    cfg = tomllib.loads((run_dir / "config.toml").read_text())
    lx, ly = cfg["container"]["size"]
    p = cfg.get("particles", {})
    return lx, ly, p.get("youngs_modulus", 5e6), p.get("poisson_ratio", 0.3)


def analyze(run_dir):
    lx, ly, youngs, poisson = config_of(run_dir)
    y_star = youngs / (2.0 * (1.0 - poisson * poisson))  # same material on both sides
    a = np.genfromtxt(run_dir / "bed.csv", delimiter=",", names=True)
    x = np.stack([a["x"], a["y"], a["z"]], axis=1)
    r = a["radius"]
    d = 2.0 * r.mean()
    pairs = cKDTree(x).query_pairs(2.0 * r.max(), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    branch = x[i] - x[j]
    dist = np.linalg.norm(branch, axis=1)
    overlap = r[i] + r[j] - dist
    touch = overlap > 0
    i, j, branch, dist, overlap = i[touch], j[touch], branch[touch], dist[touch], overlap[touch]
    r_star = r[i] * r[j] / (r[i] + r[j])
    f = 4.0 / 3.0 * y_star * np.sqrt(r_star) * overlap ** 1.5
    normal = branch / dist[:, None]
    mid = 0.5 * (x[i] + x[j])
    top = float((x[:, 2] + r).max())
    zr = mid[:, 2] / top
    mean = float(f.mean())
    print(f"{run_dir}: {len(x)} grains, {len(f)} contacts, <f_n> {mean:.5f} N, "
          f"> 2<f_n> {100 * np.mean(f > 2 * mean):.2f} %, > 6<f_n> {100 * np.mean(f > 6 * mean):.3f} %")
    inner = ((mid[:, 0] > 3 * d) & (mid[:, 0] < lx - 3 * d) &
             (mid[:, 1] > 3 * d) & (mid[:, 1] < ly - 3 * d))
    print("  band (z/top)   sigma_xx   sigma_yy   sigma_zz (Pa)     K   cv(f/<f>band)")
    for z0, z1 in BANDS:
        band = (zr > z0) & (zr < z1)
        sel = band & inner
        volume = (lx - 6 * d) * (ly - 6 * d) * (z1 - z0) * top
        s = np.einsum("ka,kb->ab", f[sel, None] * normal[sel], branch[sel]) / volume
        k = 0.5 * (s[0, 0] + s[1, 1]) / s[2, 2]
        g = f[band] / f[band].mean()
        print(f"  {z0:.2f}-{z1:.2f}    {s[0, 0]:9.1f}  {s[1, 1]:9.1f}  {s[2, 2]:9.1f}       "
              f"{k:5.2f}   {g.std():.3f}")
    low = zr < 0.5
    nz = np.abs(normal[:, 2])
    ratio = f[low & (nz > 0.8)].mean() / f[low & (nz < 0.3)].mean()
    print(f"  lower half: <f_n> of vertical / horizontal contacts {ratio:.2f}")


def main(argv):
    if not argv:
        print(__doc__)
        return 2
    for arg in argv:
        analyze(Path(arg))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
