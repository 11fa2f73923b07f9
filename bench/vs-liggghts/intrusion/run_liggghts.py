#!/usr/bin/python3
"""Re-run an intrude two-rod intrusion in LIGGGHTS, starting from intrude's settled bed.

  /usr/bin/python3 bench/vs-liggghts/intrusion/run_liggghts.py RUN_DIR [--np N] [--out DIR]

Reads RUN_DIR/summary.json (resolved config, surface height, rod start, intrusion steps) and
RUN_DIR/bed.csv, then in OUT (default RUN_DIR/liggghts):
  - bed.data        the particles (atom_style granular, zero velocities)
  - rod0.stl, rod1.stl   the two rods as closed ASCII STL (square prism: 12 triangles;
                    cylinder: --facets segments, caps included), at the start position
  - in.intrusion    the deck: box walls as primitive planes, rods as fix mesh/surface/stress
                    meshes, --relax steps with the rods still, then exactly the intrusion
                    step count of the intrude run with fix move/mesh linear 0 0 -U0
  - force.csv       intrude's format: time_s,depth_m,fz_total_N,fx_rod0_N,...,fz_rod1_N
  - summary.json    work_J, wall_time_s (Loop time of the intrusion `run` only), particles,
                    steps, particle_steps_per_second, and relaxation diagnostics

Geometry conventions (same as intrude): box x in [0, Lx], y in [0, Ly], floor z = 0, open
top; rods along x, length L, centred at x = Lx/2, rod0 at y = Ly/2 - (s/2 + D/2), rod1 at
y = Ly/2 + (s/2 + D/2); depth = surface_height - rod bottom z.

Why the relaxation: intrude's bed carries tangential contact history (the springs xi) that
a data file cannot pass to LIGGGHTS, so LIGGGHTS starts every contact with xi = 0. The bed
then has to re-find an equilibrium that LIGGGHTS's own forces hold (friction is remobilised
by a small creep); running --relax steps (default 1000 = 5 ms at dt 5e-6, ~10 grain contact
times) with the rods still lets that happen before the rods move, so the transient does not
end up in the force. summary.json reports how far the grains moved in it. --relax 0 skips it.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lig  # noqa: E402


# --------------------------------------------------------------------------- config

def rod_config(summary, args):
    cfg = summary.get("config", {})
    gp = lambda k, d=None: lig.get(cfg, k, d)
    grain = {k: float(gp(f"particles.{k}", lig.PAPER[k]))
             for k in ("youngs_modulus", "poisson_ratio", "restitution", "friction")}
    def body(prefix):
        return {k: float(gp(f"{prefix}.{k}", grain[k]))
                for k in ("youngs_modulus", "poisson_ratio", "restitution", "friction")}
    size = gp("container.size")
    if size is None:
        raise SystemExit("summary.json: config.container.size missing")
    shape = str(gp("intruders.shape", gp("intruders.cross_section", "square"))).lower()
    c = dict(
        grain=grain, wall=body("walls"), rod=body("intruders"),
        Lx=float(size[0]), Ly=float(size[1]),
        D=float(gp("intruders.width", gp("intruders.diameter", 0.005))),
        L=float(gp("intruders.length", 0.05)),
        U0=abs(float(gp("intruders.speed", 1.0))),
        depth=float(gp("intruders.depth", 0.08)),
        gap=float(gp("intruders.gap", 0.0)),
        cylinder=any(w in shape for w in ("cyl", "circ", "round")),
        dt=float(args.dt or gp("run.timestep", 5e-6)),
        surface=float(summary["surface_height_m"]),
        z0=float(summary["rod_start_bottom_z_m"]),
    )
    g = gp("run.gravity", summary.get("gravity", 9.81))
    c["g"] = abs(float(g[2])) if isinstance(g, (list, tuple)) else abs(float(g))
    steps = args.steps or summary.get("intrusion_steps") or lig.get(summary, "intrusion.steps") \
        or summary.get("steps")
    if not steps:
        steps = int(round((c["depth"] + c["z0"] - c["surface"]) / (c["U0"] * c["dt"])))
        print(f"note: no step count in summary.json; using depth/U0/dt = {steps}")
    c["steps"] = int(steps)
    return c


def intrude_output_every(run_dir, dt):
    """Sample spacing of intrude's force.csv in steps (None if unknown)."""
    p = Path(run_dir) / "force.csv"
    if not p.exists():
        return None
    lines = [l for l in p.read_text().splitlines()[1:] if l.strip()]
    if len(lines) < 2:
        return None
    t = np.array([float(l.split(",")[0]) for l in lines])
    if len(t) < 2:
        return None
    return max(1, int(round(float(np.median(np.diff(t))) / dt)))


def thermo_block(text, which):
    """Rows of the `which`-th thermo block (between a 'Step ...' header and 'Loop time')."""
    blocks, cur = [], None
    for line in text.splitlines():
        if line.split()[:1] == ["Step"]:
            cur = []
        elif line.startswith("Loop time") and cur is not None:
            blocks.append(cur)
            cur = None
        elif cur is not None:
            parts = line.split()
            try:
                cur.append([float(v) for v in parts])
            except ValueError:
                pass          # warnings or other lines inside the block
    rows = [r for r in blocks[which] if len(r) == len(blocks[which][0])]
    return np.array(rows)


# --------------------------------------------------------------------------- STL

def _facet(f, a, b, c):
    a, b, c = map(np.asarray, (a, b, c))
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    f.write(f"  facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}\n    outer loop\n")
    for v in (a, b, c):
        f.write(f"      vertex {v[0]!r} {v[1]!r} {v[2]!r}\n")
    f.write("    endloop\n  endfacet\n")


def write_square_rod(path, x0, x1, yc, D, zb, name):
    """Square prism [x0,x1] x [yc-D/2, yc+D/2] x [zb, zb+D]: 12 triangles, outward normals."""
    y0, y1, z1 = yc - D / 2, yc + D / 2, zb + D
    P = {(i, j, k): (x, y, z) for i, x in enumerate((x0, x1))
         for j, y in enumerate((y0, y1)) for k, z in enumerate((zb, z1))}
    quads = [  # counter-clockwise seen from outside
        [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],  # bottom  -z
        [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],  # top     +z
        [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],  # y0      -y
        [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],  # y1      +y
        [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],  # x0      -x
        [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],  # x1      +x
    ]
    with open(path, "w") as f:
        f.write(f"solid {name}\n")
        for q in quads:
            a, b, c, d = (P[k] for k in q)
            _facet(f, a, b, c)
            _facet(f, a, c, d)
        f.write(f"endsolid {name}\n")
    return 12


def write_cylinder_rod(path, x0, x1, yc, zc, D, nseg, name, xsegs=1, equal_area=True):
    """Cylinder along x, axis (yc, zc), faceted with nseg side segments, each split into
    xsegs pieces along x, and fan caps (2 nseg (xsegs + 1) triangles). equal_area scales
    the vertex radius so that the polygon has the circle's cross-section area (surface
    within +-0.08% of R for 64 segments)."""
    R = D / 2
    if equal_area:
        R *= math.sqrt(2 * math.pi / (nseg * math.sin(2 * math.pi / nseg)))
    th = 2 * math.pi * (np.arange(nseg) + 0.5) / nseg - math.pi / 2   # a flat facet at the bottom
    ring = [(yc + R * math.cos(t), zc + R * math.sin(t)) for t in th]
    with open(path, "w") as f:
        f.write(f"solid {name}\n")
        xs = np.linspace(x0, x1, xsegs + 1)
        for k in range(nseg):
            (ya, za), (yb, zb) = ring[k], ring[(k + 1) % nseg]
            # side quads; ring runs counter-clockwise seen from +x, outward = away from axis
            for xa, xb in zip(xs[:-1], xs[1:]):
                _facet(f, (xa, ya, za), (xa, yb, zb), (xb, yb, zb))
                _facet(f, (xa, ya, za), (xb, yb, zb), (xb, ya, za))
            _facet(f, (x1, yc, zc), (x1, ya, za), (x1, yb, zb))   # +x cap
            _facet(f, (x0, yc, zc), (x0, yb, zb), (x0, ya, za))   # -x cap
        f.write(f"endsolid {name}\n")
    return 2 * nseg * (xsegs + 1)


# --------------------------------------------------------------------------- main

def build(run_dir, out, args):
    summary = json.loads((run_dir / "summary.json").read_text())
    c = rod_config(summary, args)
    bed = lig.read_bed(run_dir / "bed.csv")
    ids = bed["id"].astype(int)
    shift = 1 - ids.min() if ids.min() < 1 else 0     # LIGGGHTS ids start at 1
    lids = ids + shift
    pos = np.column_stack([bed["x"], bed["y"], bed["z"]])
    r, rho = bed["radius"], bed["density"]
    n = len(ids)
    dmean = 2 * float(np.mean(r))
    D, L, Lx, Ly = c["D"], c["L"], c["Lx"], c["Ly"]
    yc = [Ly / 2 - (c["gap"] / 2 + D / 2), Ly / 2 + (c["gap"] / 2 + D / 2)]
    x0, x1 = Lx / 2 - L / 2, Lx / 2 + L / 2
    zc = c["z0"] + D / 2
    rod_top = c["z0"] + D
    ztop = max(rod_top, float((pos[:, 2] + r).max())) + 2 * dmean
    lig.write_data(out / "bed.data", lids, pos, r, rho, [[0.0, Lx], [0.0, Ly], [0.0, ztop]],
                   comment=f"bed from {run_dir / 'bed.csv'} (ids + {shift})")
    ntri = 0
    for k in range(2):
        if c["cylinder"]:
            ntri = write_cylinder_rod(out / f"rod{k}.stl", x0, x1, yc[k], zc, D, args.facets, f"rod{k}",
                                      xsegs=args.xsegs)
        else:
            ntri = write_square_rod(out / f"rod{k}.stl", x0, x1, yc[k], D, c["z0"], f"rod{k}")

    every = args.every or intrude_output_every(run_dir, c["dt"]) or 10
    relax = int(math.ceil(args.relax / every) * every) if args.relax > 0 else 0
    skin = args.skin * dmean
    cols = " ".join(f"f_rod{k}[{q}]" for k in range(2) for q in (1, 2, 3, 9))
    deck = lig.header() + f"""processors      * * *
read_data       bed.data
neighbor        {lig.g17(skin)} bin
neigh_modify    delay 0

{lig.materials_block(c['grain'], c['wall'], c['rod'])}
pair_style      gran model hertz tangential history
pair_coeff      * *
timestep        {lig.g17(c['dt'])}

{lig.box_walls(Lx, Ly)}
# the rods: material type {lig.T_ROD}; reference point = rod centre, so f_rodK[9] is its z
fix rod0 all mesh/surface/stress file rod0.stl type {lig.T_ROD} reference_point {lig.g17(Lx / 2)} {lig.g17(yc[0])} {lig.g17(zc)}
fix rod1 all mesh/surface/stress file rod1.stl type {lig.T_ROD} reference_point {lig.g17(Lx / 2)} {lig.g17(yc[1])} {lig.g17(zc)}
fix rods all wall/gran model hertz tangential history mesh n_meshes 2 meshes rod0 rod1

fix grav all gravity {lig.g17(c['g'])} vector 0.0 0.0 -1.0
fix integr all nve/sphere

# rod forces and reference points go to the thermo output: unlike fix print, thermo also
# prints the last step of a run when it is not a multiple of the interval
thermo_style custom step atoms ke {cols}
thermo_modify norm no format float %.15g
thermo {every}

# relax the imported bed with the rods still (see run_liggghts.py docstring)
run {relax}
write_dump all custom relaxed.dump id x y z modify format "%d %.17g %.17g %.17g"

# intrusion: both rods straight down at U0
fix mv0 all move/mesh mesh rod0 linear 0.0 0.0 {lig.g17(-c['U0'])}
fix mv1 all move/mesh mesh rod1 linear 0.0 0.0 {lig.g17(-c['U0'])}
run {c['steps']}
"""
    (out / "in.intrusion").write_text(deck)
    return dict(c=c, summary=summary, n=n, ids=lids, pos=pos, every=every, relax=relax,
                ntri=ntri, skin=skin, shift=shift)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", help="intrude run directory (summary.json, bed.csv)")
    ap.add_argument("--out", help="output directory (default RUN_DIR/liggghts)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks: mpirun -np N liggghts (1)")
    ap.add_argument("--skin", type=float, default=0.25, help="neighbor skin in mean diameters (0.25)")
    ap.add_argument("--relax", type=int, default=1000,
                    help="steps with the rods still before the intrusion (1000; 0 = none)")
    ap.add_argument("--every", type=int, default=None,
                    help="force output interval in steps (default: that of RUN_DIR/force.csv, else 10)")
    ap.add_argument("--facets", type=int, default=64, help="side segments of a cylindrical rod (64)")
    ap.add_argument("--xsegs", type=int, default=1,
                    help="pieces along x of each cylinder side facet (1; LIGGGHTS warns about "
                         "skewed elements, which only matters for MPI load balance)")
    ap.add_argument("--steps", type=int, default=None, help="override the intrusion step count")
    ap.add_argument("--dt", type=float, default=None, help="override the timestep")
    ap.add_argument("--liggghts", default="liggghts")
    ap.add_argument("--dry-run", action="store_true", help="write the inputs only")
    args = ap.parse_args(argv)

    run_dir = Path(args.run_dir)
    out = Path(args.out) if args.out else run_dir / "liggghts"
    out.mkdir(parents=True, exist_ok=True)
    b = build(run_dir, out, args)
    c = b["c"]
    print(f"{b['n']} particles, {'cylinder' if c['cylinder'] else 'square'} rods D = {c['D']} m, "
          f"L = {c['L']} m, gap {c['gap']} m, U0 = {c['U0']} m/s, dt = {c['dt']} s; "
          f"relax {b['relax']} + intrusion {c['steps']} steps on {args.np} rank(s) in {out}", flush=True)
    if args.dry_run:
        return 0
    text, process_wall = lig.run("in.intrusion", out, args.np, args.liggghts)
    loops = lig.loop_times(text)
    if len(loops) < 2:
        raise SystemExit("could not find two 'Loop time of' lines in the LIGGGHTS output")
    relax_loop, run_loop = loops[-2], loops[-1]

    # forces: the thermo block of the intrusion run (its first row = intrusion step 0)
    a = thermo_block(text, -1)
    a = a[:, [0, 3, 4, 5, 6, 7, 8, 9, 10]]     # step, fx0 fy0 fz0 z0, fx1 fy1 fz1 z1
    k = a[:, 0] - b["relax"]
    with open(out / "rodforce.txt", "w") as f:
        f.write("# step fx0 fy0 fz0 zref0 fx1 fy1 fz1 zref1 (from the thermo output)\n")
        np.savetxt(f, a, fmt="%.15g")
    t = k * c["dt"]
    bottom = 0.5 * (a[:, 4] + a[:, 8]) - c["D"] / 2      # reference point = rod centre
    depth = c["surface"] - bottom
    fz_total = a[:, 3] + a[:, 7]
    with open(out / "force.csv", "w") as f:
        f.write("time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N\n")
        for i in range(len(a)):
            f.write(",".join(repr(float(v)) for v in (t[i], depth[i], fz_total[i], a[i, 1], a[i, 2],
                                                     a[i, 3], a[i, 5], a[i, 6], a[i, 7])) + "\n")
    W = lig.work(depth, fz_total)

    # how much the bed moved while relaxing
    rel = lig.read_dump(out / "relaxed.dump")
    order = np.argsort(b["ids"])
    p0 = b["pos"][order]
    disp = np.linalg.norm(np.column_stack([rel["x"], rel["y"], rel["z"]]) - p0, axis=1)
    expected_bottom = c["z0"] - c["U0"] * c["dt"] * k
    res = dict(
        tool="LIGGGHTS 3.8 (bench/vs-liggghts/intrusion/run_liggghts.py)",
        run_dir=str(run_dir), work_J=W, wall_time_s=run_loop[0], particles=run_loop[3],
        steps=run_loop[2], particle_steps_per_second=run_loop[3] * run_loop[2] / run_loop[0],
        mpi_ranks=run_loop[1], timestep_s=c["dt"], final_depth_m=float(depth[-1]),
        final_fz_total_N=float(fz_total[-1]), max_fz_total_N=float(fz_total.max()),
        relax_steps=b["relax"], relax_wall_time_s=relax_loop[0],
        relax_max_displacement_m=float(disp.max()), relax_mean_displacement_m=float(disp.mean()),
        rod_position_error_m=float(np.abs(bottom - expected_bottom).max()),
        process_wall_time_s=process_wall, force_output_every_steps=b["every"],
        skin_m=b["skin"], rod_triangles=b["ntri"], cylinder=c["cylinder"],
        surface_height_m=c["surface"], rod_start_bottom_z_m=c["z0"],
        materials=dict(grain=c["grain"], wall=c["wall"], rod=c["rod"]),
        lost_atoms=b["n"] - run_loop[3])
    lig.save_json(out / "summary.json", res)
    print(f"W = {W:.6g} J over depth {depth[-1] * 100:.2f} cm; intrusion loop {run_loop[0]:.2f} s "
          f"= {res['particle_steps_per_second']:.3g} particle-steps/s; relax moved grains "
          f"{disp.mean() * 1e6:.2f} um on average (max {disp.max() * 1e6:.1f} um)")
    print(f"wrote {out / 'force.csv'} and {out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
