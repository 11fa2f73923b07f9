#!/usr/bin/python3
"""Run an intrude intrusion again in LIGGGHTS (run_liggghts.py) and print both side by side:
work W, force at a few depths, wall time and throughput.

  /usr/bin/python3 bench/vs-liggghts/intrusion/compare.py RUN_DIR [--np N] [--out DIR]
        [--reuse] [--relax STEPS] [--skin F] [--every N] [--facets N] [--xsegs N]
        [--pour POUR_DIR]

intrude's numbers come from RUN_DIR/summary.json and RUN_DIR/force.csv; LIGGGHTS's are
written to OUT (default RUN_DIR/liggghts). --reuse skips the LIGGGHTS run when
OUT/summary.json exists. W is shown both as each code reports it and recomputed from each
force.csv with the same trapezoid rule (depth 0 to final depth).
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import lig  # noqa: E402
import run_liggghts  # noqa: E402


def load_force(path):
    p = Path(path)
    if not p.exists():
        return None
    lines = [l for l in p.read_text().splitlines()[1:] if l.strip()]
    if not lines:
        return None
    with open(p) as f:
        cols = f.readline().strip().split(",")
    a = np.array([[float(v) for v in l.split(",")] for l in lines])
    return {c: a[:, i] for i, c in enumerate(cols)}


def first(d, *keys):
    for k in keys:
        v = lig.get(d, k)
        if v is not None:
            return v
    return None


def fmt(v, spec):
    return "n/a" if v is None else format(v, spec)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out")
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--reuse", action="store_true", help="reuse OUT/summary.json if present")
    ap.add_argument("--relax", type=int)
    ap.add_argument("--skin", type=float)
    ap.add_argument("--every", type=int)
    ap.add_argument("--facets", type=int)
    ap.add_argument("--xsegs", type=int)
    ap.add_argument("--liggghts")
    ap.add_argument("--pour", metavar="POUR_DIR",
                    help="also compare bed preparation with a pour_liggghts.py output directory")
    ap.add_argument("--bin", type=float, default=None, help="depth bin for the force table, m (default: 1 grain diameter)")
    args = ap.parse_args(argv)

    run_dir = Path(args.run_dir)
    out = Path(args.out) if args.out else run_dir / "liggghts"
    if not (args.reuse and (out / "summary.json").exists()):
        fwd = [str(run_dir), "--out", str(out), "--np", str(args.np)]
        for k in ("relax", "skin", "every", "facets", "xsegs", "liggghts"):
            v = getattr(args, k)
            if v is not None:
                fwd += [f"--{k}", str(v)]
        rc = run_liggghts.main(fwd)
        if rc:
            return rc
    mine = json.loads((run_dir / "summary.json").read_text())
    lig_s = json.loads((out / "summary.json").read_text())
    fi, fl = load_force(run_dir / "force.csv"), load_force(out / "force.csv")

    w_i = mine.get("work_J")
    w_i2 = lig.work(fi["depth_m"], fi["fz_total_N"]) if fi else None
    w_l, w_l2 = lig_s["work_J"], lig.work(fl["depth_m"], fl["fz_total_N"])
    wall_i = first(mine, "wall_time_s", "intrusion.wall_time_s", "timing.intrusion_s",
                   "timing.wall_time_s", "intrusion_wall_time_s")
    steps_i = first(mine, "intrusion_steps", "intrusion.steps", "steps")
    n_i = mine.get("particles")
    pps_i = first(mine, "particle_steps_per_second", "intrusion.particle_steps_per_second")
    if pps_i is None and wall_i and steps_i and n_i:
        pps_i = n_i * steps_i / wall_i

    print(f"\nrun: {run_dir}" + ("   (fabricated, not an intrude run)" if mine.get("fabricated") else ""))
    print(f"{'':34}{'intrude':>16}{'LIGGGHTS':>16}")
    row = lambda name, a, b, spec: print(f"{name:34}{fmt(a, spec):>16}{fmt(b, spec):>16}")
    row("particles", n_i, lig_s["particles"], "d")
    row("intrusion steps", steps_i, lig_s["steps"], "d")
    row("W reported (J)", w_i, w_l, ".6g")
    row("W from force.csv, trapezoid (J)", w_i2, w_l2, ".6g")
    row("final depth (m)", float(fi["depth_m"][-1]) if fi else None, lig_s["final_depth_m"], ".6g")
    row("wall time of intrusion (s)", wall_i, lig_s["wall_time_s"], ".4g")
    row("particle-steps / s", pps_i, lig_s["particle_steps_per_second"], ".4g")
    row("MPI ranks / threads", first(mine, "threads", "config.run.threads"), lig_s["mpi_ranks"], "d")
    if w_i and w_l:
        print(f"W ratio intrude / LIGGGHTS = {w_i / w_l:.4f}")
    if pps_i and lig_s["particle_steps_per_second"]:
        print(f"speed ratio intrude / LIGGGHTS = {pps_i / lig_s['particle_steps_per_second']:.3f}")
    print(f"LIGGGHTS relaxation: {lig_s['relax_steps']} steps, grains moved "
          f"{lig_s['relax_mean_displacement_m'] * 1e6:.2f} um mean / {lig_s['relax_max_displacement_m'] * 1e6:.1f} um max")

    if args.pour:
        ps = json.loads((Path(args.pour) / "pour_summary.json").read_text())
        bed = mine.get("bed", {})
        print(f"\nbed preparation (different beds: intrude's pour vs pour_liggghts.py)")
        print(f"{'':34}{'intrude':>16}{'LIGGGHTS':>16}")
        row("particles", bed.get("particles"), ps["particles"], "d")
        row("steps", bed.get("steps"), ps["steps"], "d")
        row("simulated time (s)", bed.get("simulated_time_s"), ps["settle_time_s"], ".4g")
        row("wall time (s)", bed.get("wall_time_s"), ps["wall_time_s"], ".4g")
        row("particle-steps / s", bed.get("particle_steps_per_second"), ps["particle_steps_per_second"], ".4g")
        row("packing fraction", bed.get("packing_fraction"), ps["mean_packing_fraction"], ".4f")

    # mean total force in depth bins
    dbin = args.bin or 2 * float(np.mean(lig.read_bed(run_dir / "bed.csv")["radius"]))
    dmax = float(fl["depth_m"].max())
    edges = np.arange(0.0, dmax, dbin)
    edges = np.append(edges, dmax + 1e-12)
    print(f"\nmean fz_total (N) in depth bins of {dbin * 1000:.2g} mm")
    print(f"{'depth (mm)':>16}{'intrude':>12}{'LIGGGHTS':>12}")
    for lo, hi in zip(edges[:-1], edges[1:]):
        def mean(F):
            if F is None:
                return None
            m = (F["depth_m"] >= lo) & (F["depth_m"] < hi)
            return float(F["fz_total_N"][m].mean()) if m.any() else None
        print(f"{lo * 1000:7.1f} - {hi * 1000:6.1f}{fmt(mean(fi), '.4g'):>12}{fmt(mean(fl), '.4g'):>12}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
