#!/usr/bin/python3
"""Packing fraction (three measures) and coordination number of the settled bed of a run.

Usage: bed_structure.py RUN_DIR [RUN_DIR ...] [--csv OUT.csv]
       bed_structure.py RUN_DIR --stats CACHE_DIR/KEY.json   (a case still running: the bed's
                                 entry in the bed cache instead of summary.json)

Reads RUN_DIR/bed.csv (every grain of the bed the rods went into, exact positions) and
RUN_DIR/summary.json (the resolved config and intrude's bed measurement) and prints one JSON
object per run (and with --csv one row per run):

  phi_bulk          intrude's measure (summary.json bed.packing_fraction): horizontal slabs over
                    the grains at least bed.wall_margin_over_d from the side walls, averaged from
                    that margin above the floor to that margin below the free surface.
  phi_total_surface every grain's volume / (container area x h), h = intrude's free-surface height
                    (where the horizontally averaged profile falls to half its bulk value).
  phi_total_columns the same with h = the mean over columns (2 d x 2 d) of the highest grain top
                    in each: the height one reads off the bed's top layer.
  phi_total_top     the same with h = the highest grain top anywhere (the loosest reading).
  z_mean            contacts per grain, counted over the grains whose centres lie at least the
                    margin from the side walls and the floor and below the surface (the same
                    region as phi_bulk, so no wall contacts): a contact is a pair that overlaps
                    (centre distance < r_i + r_j), the definition of a force-carrying contact of
                    the Hertz model at rest. Rattlers included.
  z_no_rattlers     the same without the rattlers, the grains with fewer than 2 contacts.
  rattler_fraction  the share of those grains in the region.
"""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree


def measure(run_dir, stats=None):
    run_dir = Path(run_dir)
    if stats:
        entry = json.loads(Path(stats).read_text())
        summary = {"config": entry["key"], "bed": entry["bed"]}
    else:
        summary = json.loads((run_dir / "summary.json").read_text())
    cfg = summary["config"]
    lx, ly = cfg["container"]["size"]
    bed = np.genfromtxt(run_dir / "bed.csv", delimiter=",", names=True)
    x = np.column_stack([bed["x"], bed["y"], bed["z"]])
    r = np.asarray(bed["radius"])
    d = 2.0 * r.mean()
    margin = cfg["bed"].get("wall_margin_over_d", 3.0) * d
    volume = (4.0 / 3.0 * math.pi * r**3).sum()
    area = lx * ly
    h_surface = summary["bed"]["surface_height_m"]
    top = x[:, 2] + r
    h_top = top.max()
    cell = 2.0 * d
    nx, ny = max(1, int(lx // cell)), max(1, int(ly // cell))
    ix = np.clip((x[:, 0] / (lx / nx)).astype(int), 0, nx - 1)
    iy = np.clip((x[:, 1] / (ly / ny)).astype(int), 0, ny - 1)
    column_top = np.full(nx * ny, np.nan)
    np.fmax.at(column_top, ix * ny + iy, top)
    h_columns = np.nanmean(column_top)

    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
    dist = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    touching = pairs[dist < r[pairs[:, 0]] + r[pairs[:, 1]]]
    contacts = np.bincount(touching.ravel(), minlength=len(r))
    inside = ((x[:, 0] >= margin) & (x[:, 0] <= lx - margin) & (x[:, 1] >= margin)
              & (x[:, 1] <= ly - margin) & (x[:, 2] >= margin) & (x[:, 2] <= h_surface - margin))
    z_in = contacts[inside]
    stable = z_in >= 2
    return {
        "run": str(run_dir),
        "particles": int(len(r)),
        "phi_bulk": summary["bed"]["packing_fraction"],
        "surface_height_m": h_surface,
        "columns_height_m": float(h_columns),
        "top_height_m": float(h_top),
        "phi_total_surface": volume / (area * h_surface),
        "phi_total_columns": volume / (area * h_columns),
        "phi_total_top": volume / (area * h_top),
        "z_mean": float(z_in.mean()),
        "z_no_rattlers": float(z_in[stable].mean()),
        "rattler_fraction": float(1.0 - stable.mean()),
        "region_grains": int(inside.sum()),
    }


def main(argv):
    out_csv = stats = None
    if "--stats" in argv:
        k = argv.index("--stats")
        stats = argv[k + 1]
        argv = argv[:k] + argv[k + 2:]
    if "--csv" in argv:
        k = argv.index("--csv")
        out_csv = argv[k + 1]
        argv = argv[:k] + argv[k + 2:]
    if not argv:
        sys.exit(__doc__)
    rows = [measure(a, stats) for a in argv]
    for row in rows:
        print(json.dumps(row))
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main(sys.argv[1:])
