#!/usr/bin/python3
"""DEM beside RFT for the paper's rods: W(s/d) of a DEM sweep, the RFT prediction of each case
with the zeta measured in the same bed, and twice the DEM work of one rod alone (docs/rft.md).

  rft_vs_dem.py SWEEP_DIR ONE_ROD_RUN --zeta Z [--zeta-err E] [--bin build/apps/intrude/intrude]
                [--model li2013|agarwal2023] [--out DIR] [--figure PNG]

For every finished case of SWEEP_DIR it runs `intrude rft` on the case's resolved config with
rft.zeta = Z (into DIR/rft/<case>), then writes DIR/rft_vs_dem_MODEL.csv: gap_over_d, W_dem_J,
W_rft_J (with its uncertainty from that of zeta), W_two_single_J = 2 W(one rod), and the
fractions W_rft / W_dem (what RFT, a sum of local stresses, accounts for) and
(W_dem - 2 W_one) / W_dem (what the rods' interaction adds).
"""
import argparse
import csv
import json
import pathlib
import subprocess
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("sweep_dir")
    p.add_argument("one_rod_run")
    p.add_argument("--zeta", type=float, required=True)
    p.add_argument("--zeta-err", type=float, default=0.0)
    p.add_argument("--bin", default="build/apps/intrude/intrude")
    p.add_argument("--model", default="li2013")
    p.add_argument("--out", default="")
    p.add_argument("--figure", default="")
    a = p.parse_args()
    sweep = pathlib.Path(a.sweep_dir)
    out = pathlib.Path(a.out) if a.out else sweep / "rft"
    out.mkdir(parents=True, exist_ok=True)
    one = json.loads((pathlib.Path(a.one_rod_run) / "summary.json").read_text())
    w_one = sum(b["work_J"] for b in one["bodies"])
    rows = []
    for case in sorted((sweep / "cases").iterdir()):
        if not (case / "summary.json").exists():
            continue
        dem = json.loads((case / "summary.json").read_text())
        cfg = case / "config.toml"
        gap = dem["config"]["intruders"]["gap_over_d"] if "config" in dem else None
        rft_dir = out / a.model / case.name
        surface = dem["surface_height_m"]
        subprocess.run([a.bin, "rft", str(cfg), "--set", f"rft.zeta={a.zeta}", "--set",
                        f"rft.model={a.model}", "--set", f"rft.surface_height={surface!r}",
                        "--out", str(rft_dir), "--quiet"], check=True)
        rft = json.loads((rft_dir / "summary.json").read_text())
        w_dem, w_rft = dem["work_J"], rft["total_work_J"]
        rows.append({"gap_over_d": gap, "W_dem_J": w_dem, "W_rft_J": w_rft,
                     "W_rft_err_J": w_rft * a.zeta_err / a.zeta, "W_two_single_J": 2 * w_one,
                     "rft_over_dem": w_rft / w_dem,
                     "interaction_over_dem": (w_dem - 2 * w_one) / w_dem})
    if not rows:
        sys.exit(f"{sweep}: no finished case")
    rows.sort(key=lambda r: r["gap_over_d"])
    with open(out / f"rft_vs_dem_{a.model}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    for r in rows:
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in r.items()))
    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        g = [r["gap_over_d"] for r in rows]
        fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        ax.plot(g, [r["W_dem_J"] for r in rows], "o-", label="DEM, two rods")
        ax.axhline(2 * w_one, color="k", ls="--", label="DEM, 2 x one rod alone")
        ax.errorbar(g, [r["W_rft_J"] for r in rows], yerr=[r["W_rft_err_J"] for r in rows],
                    fmt="s-", label=f"RFT {a.model} (zeta = {a.zeta:.3g} N/m^3, same bed)")
        ax.set_xlabel("s/d")
        ax.set_ylabel("W (J)")
        ax.set_ylim(bottom=0)
        ax.legend()
        fig.savefig(a.figure, dpi=120)
        print(f"figure {a.figure}")


if __name__ == "__main__":
    main()
