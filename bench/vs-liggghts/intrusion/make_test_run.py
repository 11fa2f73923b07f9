#!/usr/bin/python3
"""Fabricate a small intrude-style RUN_DIR so run_liggghts.py / compare.py can be tried
without intrude: a LIGGGHTS-poured bed (pour_liggghts.py, or --bed an existing bed.csv),
a hand-made summary.json with the keys run_liggghts.py reads, and a header-only force.csv.
summary.json says "fabricated": true and has no intrude work or timing.

  /usr/bin/python3 bench/vs-liggghts/intrusion/make_test_run.py /tmp/fake_run \\
      [--n 2000 --d 0.006 --box 0.10 0.08] [--bed EXISTING/bed.csv] [--shape square|cylinder]
"""
import argparse
import math
import shutil
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import lig  # noqa: E402
import pour_liggghts  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--bed", help="use this bed.csv instead of pouring a new one")
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--d", type=float, default=0.006)
    ap.add_argument("--box", type=float, nargs=2, default=[0.10, 0.08])
    ap.add_argument("--shape", choices=["square", "cylinder"], default="square")
    ap.add_argument("--width", type=float, default=0.005, help="rod width D (0.005)")
    ap.add_argument("--length", type=float, default=0.05, help="rod length L (0.05)")
    ap.add_argument("--gap", type=float, default=None, help="edge-to-edge gap s (default 2 d)")
    ap.add_argument("--depth", type=float, default=0.02, help="final depth (0.02)")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--dt", type=float, default=5e-6)
    ap.add_argument("--start-above", type=float, default=0.001,
                    help="rod bottom starts this far above the surface (0.001)")
    ap.add_argument("--np", type=int, default=1)
    args = ap.parse_args(argv)

    run = Path(args.run_dir)
    run.mkdir(parents=True, exist_ok=True)
    Lx, Ly = args.box
    if args.bed:
        shutil.copy(args.bed, run / "bed.csv")
    else:
        pour_liggghts.main(["--n", str(args.n), "--d", str(args.d), "--box", str(Lx), str(Ly),
                            "--dt", str(args.dt), "--np", str(args.np), "--out", str(run)])
    bed = lig.read_bed(run / "bed.csv")
    hs = lig.surface_height(bed["x"], bed["y"], bed["z"], bed["radius"], Lx, Ly)
    d = 2 * float(np.mean(bed["radius"]))
    gap = 2 * d if args.gap is None else args.gap
    # start clear of every grain under the rods (the mean surface has grains sticking out)
    D = args.width
    yc = [Ly / 2 - (gap / 2 + D / 2), Ly / 2 + (gap / 2 + D / 2)]
    under = (np.abs(bed["x"] - Lx / 2) < args.length / 2 + d) & \
        ((np.abs(bed["y"] - yc[0]) < D / 2 + d) | (np.abs(bed["y"] - yc[1]) < D / 2 + d))
    highest = float((bed["z"] + bed["radius"])[under].max())
    z0 = max(hs + args.start_above, highest + 1e-4)
    steps = int(round((args.depth + z0 - hs) / (args.speed * args.dt)))
    p = lig.PAPER
    cfg = dict(
        particles=dict(diameter=d, density=p["density"], youngs_modulus=p["youngs_modulus"],
                       poisson_ratio=p["poisson_ratio"], restitution=p["restitution"],
                       friction=p["friction"]),
        walls=dict(restitution=p["restitution"], friction=p["friction"]),
        intruders=dict(shape=args.shape, width=args.width, length=args.length, speed=args.speed,
                       depth=args.depth, gap=gap, restitution=p["restitution"],
                       friction=p["friction"]),
        container=dict(size=[Lx, Ly, float(math.ceil(hs * 100 + 2) / 100)]),
        run=dict(timestep=args.dt))
    summary = dict(fabricated=True, note="hand-made by make_test_run.py; not an intrude run",
                   surface_height_m=hs, rod_start_bottom_z_m=z0, particles=len(bed["id"]),
                   steps=steps, work_J=None, config=cfg)
    lig.save_json(run / "summary.json", summary)
    (run / "force.csv").write_text(
        "time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N\n")
    print(f"fabricated {run}: {len(bed['id'])} particles, surface {hs * 100:.2f} cm, "
          f"{args.shape} rods, gap {gap * 1000:.1f} mm, {steps} intrusion steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
