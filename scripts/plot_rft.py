#!/usr/bin/python3
"""Force against depth by DEM and by RFT on one figure (docs/rft.md).

  plot_rft.py OUT.png DEM_RUN RFT_RUN [--component z|x|norm]

DEM_RUN: an `intrude run` directory (force.csv of the paper's rods, or bodies/*.csv);
RFT_RUN: the `intrude rft` directory of the same config. Each body is drawn, and for several
bodies their sum against the first one's depth.
"""
import argparse
import csv
import pathlib

import numpy as np


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def curves(run, comp):
    """label -> (depth, force) arrays."""
    run = pathlib.Path(run)
    out = {}
    bodies = sorted((run / "bodies").glob("*.csv")) if (run / "bodies").is_dir() else []
    if bodies:
        total = None
        for p in bodies:
            rows = read_rows(p)
            d = np.array([float(r["depth_m"]) for r in rows])
            fx, fy, fz = (np.array([float(r[k]) for r in rows]) for k in ("fx_N", "fy_N", "fz_N"))
            f = {"z": fz, "x": fx, "norm": np.sqrt(fx**2 + fy**2 + fz**2)}[comp]
            out[p.stem] = (d, f)
            total = (d, f.copy()) if total is None else (total[0], total[1] + f)
        if len(bodies) > 1:
            out["sum"] = total
    else:
        rows = read_rows(run / "force.csv")
        d = np.array([float(r["depth_m"]) for r in rows])
        out["sum"] = (d, np.array([float(r["fz_total_N"]) for r in rows]))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out")
    p.add_argument("dem")
    p.add_argument("rft")
    p.add_argument("--component", default="z", choices=["z", "x", "norm"])
    a = p.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    dem, rft = curves(a.dem, a.component), curves(a.rft, a.component)
    for i, (name, (d, f)) in enumerate(sorted(dem.items())):
        ax.plot(1e3 * d, f, color=f"C{i}", lw=0.8, label=f"DEM {name}")
        if name in rft:
            ax.plot(1e3 * rft[name][0], rft[name][1], color=f"C{i}", ls="--", lw=1.5,
                    label=f"RFT {name}")
    ax.set_xlabel("depth (mm)")
    ax.set_ylabel({"z": "F_z (N)", "x": "F_x (N)", "norm": "|F| (N)"}[a.component])
    ax.set_xlim(left=0)
    ax.legend(fontsize=8)
    fig.savefig(a.out, dpi=120)
    print(f"figure {a.out}")


if __name__ == "__main__":
    main()
