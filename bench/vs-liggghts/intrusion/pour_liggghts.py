#!/usr/bin/python3
"""Pour and settle a granular bed in LIGGGHTS; write OUT/bed.csv (id,x,y,z,radius,density).

The particles start on a loose jittered lattice (spacing 1.2 d_max) above the floor of an
open box x in [0, Lx], y in [0, Ly], z >= 0 (primitive walls) with small random velocities,
fall under gravity and settle until their rms speed drops below --vstop (checked every
--check steps) or --max-time is reached. The lattice, not `fix insert/pack`, keeps the
initial state reproducible from --seed and independent of LIGGGHTS's random streams.

OUT/pour_summary.json records the settle time and LIGGGHTS's wall time ("Loop time of",
summed over the settle runs) and particle-steps/s, for the bed-preparation speed comparison.

  /usr/bin/python3 bench/vs-liggghts/intrusion/pour_liggghts.py --n 2000 --d 0.006 \\
      --box 0.10 0.08 --out /tmp/pour [--np 2]
  /usr/bin/python3 bench/vs-liggghts/intrusion/pour_liggghts.py --like RUN_DIR --out /tmp/pour

Walls use the grain E and nu (the grain-wall restitution/friction can differ). The bed is not
the same as intrude's (different insertion and no densification), only the same particles.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lig  # noqa: E402


def lattice(n, dmax, Lx, Ly, rng, z0):
    a = 1.2 * dmax
    nx, ny = int((Lx - a) // a) + 1, int((Ly - a) // a) + 1
    if nx < 1 or ny < 1:
        raise SystemExit("box too small for the particle size")
    pts = []
    k = 0
    while len(pts) < n:
        for j in range(ny):
            for i in range(nx):
                if len(pts) == n:
                    break
                pts.append((a * (i + 0.5) + 0.5 * (Lx - nx * a),
                            a * (j + 0.5) + 0.5 * (Ly - ny * a),
                            z0 + a * (k + 0.5)))
        k += 1
    pos = np.array(pts)
    pos += rng.uniform(-0.09 * dmax, 0.09 * dmax, pos.shape)
    return pos


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=2000, help="number of particles (2000)")
    ap.add_argument("--d", type=float, default=0.006, help="mean diameter, m (0.006)")
    ap.add_argument("--spread", type=float, default=0.0,
                    help="diameters uniform in d*(1 +- spread) (0 = monodisperse)")
    ap.add_argument("--box", type=float, nargs=2, default=[0.10, 0.08], metavar=("LX", "LY"))
    ap.add_argument("--density", type=float, default=lig.PAPER["density"])
    ap.add_argument("--E", type=float, default=lig.PAPER["youngs_modulus"])
    ap.add_argument("--nu", type=float, default=lig.PAPER["poisson_ratio"])
    ap.add_argument("--e", type=float, default=lig.PAPER["restitution"])
    ap.add_argument("--mu", type=float, default=lig.PAPER["friction"])
    ap.add_argument("--wall-e", type=float, default=None, help="grain-wall restitution (default --e)")
    ap.add_argument("--wall-mu", type=float, default=None, help="grain-wall friction (default --mu)")
    ap.add_argument("--dt", type=float, default=5e-6)
    ap.add_argument("--skin", type=float, default=0.25, help="neighbor skin in mean diameters (0.25)")
    ap.add_argument("--vstop", type=float, default=1e-3, help="stop when rms speed < this, m/s")
    ap.add_argument("--check", type=int, default=2000, help="steps between settle checks")
    ap.add_argument("--max-time", type=float, default=2.0, help="max settle time, s")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun) (1)")
    ap.add_argument("--liggghts", default="liggghts")
    ap.add_argument("--like", metavar="RUN_DIR",
                    help="take the particle count, diameter(s), box, dt and materials from an "
                         "intrude RUN_DIR/summary.json (for a like-for-like bed-preparation timing)")
    ap.add_argument("--contacts", action="store_true",
                    help="after settling, dump the normal force of every grain-grain contact to "
                         "liggghts_pour/contacts.dump (compute pair/gran/local force_normal)")
    ap.add_argument("--out", required=True, help="output directory")
    args = ap.parse_args(argv)
    if args.like:
        import json
        sm = json.loads((Path(args.like) / "summary.json").read_text())
        cfg = sm["config"]
        args.n = int(sm["particles"])
        p = cfg["particles"]
        if "diameter" in p:
            args.d, args.spread = float(p["diameter"]), 0.0
        else:
            lo, hi = float(p["diameter_min"]), float(p["diameter_max"])
            args.d, args.spread = (lo + hi) / 2, (hi - lo) / (hi + lo)
        args.box = [float(v) for v in cfg["container"]["size"][:2]]
        args.dt = float(lig.get(cfg, "run.timestep", args.dt))
        args.density = float(p.get("density", args.density))
        args.E = float(p.get("youngs_modulus", args.E))
        args.nu = float(p.get("poisson_ratio", args.nu))
        args.e = float(p.get("restitution", args.e))
        args.mu = float(p.get("friction", args.mu))
        args.wall_e = lig.get(cfg, "walls.restitution", args.wall_e)
        args.wall_mu = lig.get(cfg, "walls.friction", args.wall_mu)

    out = Path(args.out)
    work = out / "liggghts_pour"
    work.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    Lx, Ly = args.box
    dia = args.d * (1 + rng.uniform(-args.spread, args.spread, args.n)) if args.spread > 0 \
        else np.full(args.n, args.d)
    r = dia / 2
    pos = lattice(args.n, dia.max(), Lx, Ly, rng, z0=0.1 * dia.max())
    vel = rng.uniform(-0.05, 0.05, pos.shape)
    ids = np.arange(1, args.n + 1)
    rho = np.full(args.n, args.density)
    ztop = pos[:, 2].max() + 2 * dia.max()
    box = [[0.0, Lx], [0.0, Ly], [0.0, ztop]]
    lig.write_data(work / "pour.data", ids, pos, r, rho, box, vel=vel,
                   comment="pour lattice written by bench/vs-liggghts/intrusion/pour_liggghts.py")

    grain = dict(youngs_modulus=args.E, poisson_ratio=args.nu, restitution=args.e, friction=args.mu)
    wall = dict(grain, restitution=args.e if args.wall_e is None else args.wall_e,
                friction=args.mu if args.wall_mu is None else args.wall_mu)
    max_chunks = max(1, int(math.ceil(args.max_time / (args.dt * args.check))))
    deck = lig.header() + f"""read_data       pour.data
neighbor        {lig.g17(args.skin * args.d)} bin
neigh_modify    delay 0

{lig.materials_block(grain, wall, grain)}
pair_style      gran model hertz tangential history
pair_coeff      * *
timestep        {lig.g17(args.dt)}

{lig.box_walls(Lx, Ly)}fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix integr all nve/sphere

variable vrms equal sqrt(2.0*ke/mass(all))
thermo_style custom step atoms ke v_vrms
thermo {args.check}
thermo_modify lost error norm no

variable chunk loop {max_chunks}
label settle
run {args.check}
if "${{vrms}} < {lig.g17(args.vstop)}" then "jump SELF settled"
next chunk
jump SELF settle
label settled
variable s equal step
print "SETTLED_STEP ${{s}}"
write_dump all custom bed.dump id x y z radius density modify format "%d %.17g %.17g %.17g %.17g %.17g"
"""
    if args.contacts:
        # LIGGGHTS wants the compute defined before the first run; it is evaluated only when
        # the dump asks for it, so it costs nothing during the settling.
        deck = deck.replace("timestep ", "compute cpl all pair/gran/local force_normal\ntimestep ", 1)
        deck += """dump dcl all local 1 contacts.dump c_cpl[1] c_cpl[2] c_cpl[3]
run 1
"""
    (work / "in.pour").write_text(deck)
    print(f"pouring {args.n} particles (d = {args.d} m) into {Lx} x {Ly} m, dt = {args.dt} s ...", flush=True)
    text, wall_total = lig.run("in.pour", work, args.np, args.liggghts)
    loops = lig.loop_times(text)
    if args.contacts:
        loops = loops[:-1]  # the one step that dumps the contacts is not part of the settling
    steps = sum(l[2] for l in loops)
    loop_s = sum(l[0] for l in loops)
    b = lig.read_dump(work / "bed.dump")
    n = len(b["id"])
    last_vrms = [l.split()[3] for l in text.splitlines()
                 if len(l.split()) == 4 and l.split()[0].isdigit()]
    settled = bool(last_vrms) and float(last_vrms[-1]) < args.vstop
    pos = np.column_stack([b["x"], b["y"], b["z"]])
    lig.write_bed(out / "bed.csv", b["id"], pos, b["radius"], b["density"])
    hs = lig.surface_height(b["x"], b["y"], b["z"], b["radius"], Lx, Ly)
    packing = float(np.sum(4 / 3 * np.pi * b["radius"] ** 3) / (Lx * Ly * hs))
    summary = dict(
        tool="LIGGGHTS 3.8 (bench/vs-liggghts/intrusion/pour_liggghts.py)",
        particles=n, diameter_m=args.d, spread=args.spread, box_m=[Lx, Ly],
        timestep_s=args.dt, steps=steps, settle_time_s=steps * args.dt,
        settled=bool(settled), final_vrms_m_s=float(last_vrms[-1]) if last_vrms else None,
        vstop_m_s=args.vstop, surface_height_m=hs, mean_packing_fraction=packing,
        wall_time_s=loop_s, process_wall_time_s=wall_total, mpi_ranks=args.np,
        particle_steps_per_second=n * steps / loop_s if loop_s > 0 else None,
        materials=dict(grain=grain, wall=wall, density=args.density), seed=args.seed,
        lost_atoms=args.n - n)
    lig.save_json(out / "pour_summary.json", summary)
    print(f"settled={settled} after {steps} steps ({steps * args.dt:.3f} s simulated), "
          f"LIGGGHTS loop time {loop_s:.1f} s = {summary['particle_steps_per_second']:.3g} particle-steps/s; "
          f"surface {hs * 100:.2f} cm, packing {packing:.3f}")
    print(f"wrote {out / 'bed.csv'} and {out / 'pour_summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
