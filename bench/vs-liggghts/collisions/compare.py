#!/usr/bin/python3
"""Run intrude's single-collision scenes in LIGGGHTS and compare the trajectories.

For every scene (default: examples/verify/*.toml) this script
  1. reads the scene TOML,
  2. writes the equivalent LIGGGHTS 3.8 deck (hertz / tangential history, primitive walls),
     runs it in a temporary directory and converts its dump into intrude's trajectory.csv
     format, saved as reference/<scene>.csv next to this script,
  3. runs `intrude simulate SCENE --out DIR` if the intrude binary exists,
  4. compares every column over the whole run: the deviation of a column is
     max |intrude - liggghts| / max |liggghts| over all rows (see `column_scales`),
     and exits 1 if any exceeds --tol.
It also prints the restitution (-v_n after / v_n before) of each contact, from both codes.

Without LIGGGHTS (or with --from-reference) the committed reference CSVs are used instead.
Only python3 (>= 3.11, for tomllib) and numpy are needed.
"""
import argparse
import math
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
SCENE_DIR = ROOT / "examples" / "verify"
REF_DIR = HERE / "reference"

COLUMNS = ["time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
           "fx", "fy", "fz", "tx", "ty", "tz"]
QUANTITIES = COLUMNS[2:]
DUMP_FIELDS = "id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz"
AXES = {(1, 0, 0): "x", (0, 1, 0): "y", (0, 0, 1): "z"}


# --------------------------------------------------------------------------- scene

class Scene:
    """The parts of an intrude scene file that LIGGGHTS needs."""

    def __init__(self, path):
        self.path = Path(path)
        self.name = self.path.stem
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        sim = doc["simulation"]
        self.duration = float(sim["duration"])
        self.dt = float(sim["timestep"])
        self.gravity = [float(g) for g in sim.get("gravity", [0.0, 0.0, 0.0])]
        self.output_interval = float(sim.get("output_interval", self.dt))
        self.steps = int(round(self.duration / self.dt))
        self.every = int(round(self.output_interval / self.dt))
        if abs(self.steps * self.dt - self.duration) > 1e-9 * self.duration:
            raise ValueError(f"{path}: duration is not a whole number of timesteps")
        if self.every < 1 or abs(self.every * self.dt - self.output_interval) > 1e-9 * self.output_interval:
            raise ValueError(f"{path}: output_interval is not a whole number of timesteps")

        self.materials = {}
        for name, m in doc["materials"].items():
            self.materials[name] = dict(density=float(m["density"]),
                                        E=float(m["youngs_modulus"]),
                                        nu=float(m["poisson_ratio"]))
        self.pairs = {}
        for it in doc.get("interactions", []):
            a, b = it["materials"]
            self.pairs[frozenset((a, b))] = (float(it["restitution"]), float(it["friction"]))

        self.particles = []
        for p in doc.get("particles", []):
            self.particles.append(dict(
                material=p["material"], radius=float(p["radius"]),
                x=[float(v) for v in p["position"]],
                v=[float(v) for v in p.get("velocity", [0.0, 0.0, 0.0])],
                w=[float(v) for v in p.get("angular_velocity", [0.0, 0.0, 0.0])]))
        self.planes = []
        for pl in doc.get("planes", []):
            n = [float(v) for v in pl["normal"]]
            norm = math.sqrt(sum(c * c for c in n))
            n = [c / norm for c in n]
            key = tuple(int(round(abs(c))) for c in n)
            if key not in AXES or any(abs(abs(c) - round(abs(c))) > 1e-12 for c in n):
                raise ValueError(f"{path}: plane normal {n} is not axis-aligned; "
                                 "LIGGGHTS primitive walls cannot represent it")
            axis = "xyz".index(AXES[key])
            self.planes.append(dict(material=pl["material"],
                                    point=[float(v) for v in pl["point"]],
                                    normal=n, axis=axis, pos=float(pl["point"][axis]),
                                    sign=1.0 if n[axis] > 0 else -1.0))

        # atom types: one per material, in order of first use (particles, then planes)
        self.types = []
        for body in self.particles + self.planes:
            if body["material"] not in self.types:
                self.types.append(body["material"])
        # every pair that can touch needs an interaction
        pmats = {p["material"] for p in self.particles}
        wmats = {w["material"] for w in self.planes}
        needed = {frozenset((a, b)) for a in pmats for b in pmats}
        needed |= {frozenset((a, b)) for a in pmats for b in wmats}
        missing = [tuple(sorted(k)) for k in needed if k not in self.pairs]
        if missing:
            raise ValueError(f"{path}: no [[interactions]] for {missing}")
        for p in self.particles:
            for w in self.planes:
                s = w["sign"] * (p["x"][w["axis"]] - w["pos"])
                if s <= 0:
                    raise ValueError(f"{path}: a particle starts behind a plane")

    def pair(self, a, b):
        # pairs that never touch (plane-plane) get placeholders; LIGGGHTS wants a full matrix
        return self.pairs.get(frozenset((a, b)), (0.5, 0.5))


# --------------------------------------------------------------------------- LIGGGHTS

def write_liggghts_case(scene, workdir):
    """Write data file + input deck for `scene` into workdir; returns the deck's name."""
    workdir = Path(workdir)
    ntypes = len(scene.types)
    tindex = {m: i + 1 for i, m in enumerate(scene.types)}
    rmax = max(p["radius"] for p in scene.particles)
    lo = [min(p["x"][k] for p in scene.particles) - 4 * rmax for k in range(3)]
    hi = [max(p["x"][k] for p in scene.particles) + 4 * rmax for k in range(3)]
    g17 = lambda v: repr(float(v))
    lines = ["LIGGGHTS data file written by bench/vs-liggghts/collisions/compare.py", "",
             f"{len(scene.particles)} atoms", f"{ntypes} atom types", ""]
    for k, ax in enumerate("xyz"):
        lines.append(f"{g17(lo[k])} {g17(hi[k])} {ax}lo {ax}hi")
    lines += ["", "Atoms", ""]
    # atom_style granular: atom-ID atom-type diameter density x y z
    for i, p in enumerate(scene.particles):
        rho = scene.materials[p["material"]]["density"]
        lines.append(f"{i + 1} {tindex[p['material']]} {g17(2 * p['radius'])} {g17(rho)} "
                     + " ".join(g17(c) for c in p["x"]))
    lines += ["", "Velocities", ""]
    # granular velocities: atom-ID vx vy vz wx wy wz
    for i, p in enumerate(scene.particles):
        lines.append(f"{i + 1} " + " ".join(g17(c) for c in p["v"] + p["w"]))
    (workdir / "particles.data").write_text("\n".join(lines) + "\n")

    E = " ".join(g17(scene.materials[m]["E"]) for m in scene.types)
    nu = " ".join(g17(scene.materials[m]["nu"]) for m in scene.types)
    e = " ".join(g17(scene.pair(a, b)[0]) for a in scene.types for b in scene.types)
    mu = " ".join(g17(scene.pair(a, b)[1]) for a in scene.types for b in scene.types)
    skin = 0.1 * min(p["radius"] for p in scene.particles)
    fmt = "%d" + " %.17g" * 15
    deck = f"""# generated by bench/vs-liggghts/collisions/compare.py from {scene.path.name}
units           si
atom_style      granular
atom_modify     map array
boundary        m m m
newton          off
communicate     single vel yes
hard_particles  yes
read_data       particles.data

neighbor        {g17(skin)} bin
neigh_modify    delay 0

fix m1 all property/global youngsModulus peratomtype {E}
fix m2 all property/global poissonsRatio peratomtype {nu}
fix m3 all property/global coefficientRestitution peratomtypepair {ntypes} {e}
fix m4 all property/global coefficientFriction peratomtypepair {ntypes} {mu}

pair_style      gran model hertz tangential history
pair_coeff      * *
timestep        {g17(scene.dt)}
"""
    for k, w in enumerate(scene.planes):
        deck += (f"fix wall{k} all wall/gran model hertz tangential history primitive "
                 f"type {tindex[w['material']]} {'xyz'[w['axis']]}plane {g17(w['pos'])}\n")
    gmag = math.sqrt(sum(c * c for c in scene.gravity))
    if gmag > 0:
        gdir = " ".join(g17(c / gmag) for c in scene.gravity)
        deck += f"fix grav all gravity {g17(gmag)} vector {gdir}\n"
    deck += f"""fix integr all nve/sphere

dump d all custom {scene.every} traj.dump {DUMP_FIELDS}
dump_modify d sort id format "{fmt}"
thermo_style custom step atoms ke
thermo {max(scene.steps // 10, 1)}
run {scene.steps}
"""
    (workdir / "in.collision").write_text(deck)
    return "in.collision"


def read_dump(path, dt):
    """LAMMPS text dump -> array with intrude's columns (time, id from 0, ...)."""
    rows = []
    with open(path) as f:
        it = iter(f)
        step = None
        for line in it:
            if line.startswith("ITEM: TIMESTEP"):
                step = int(next(it))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                n = int(next(it))
            elif line.startswith("ITEM: ATOMS"):
                for _ in range(n):
                    vals = next(it).split()
                    rows.append([step * dt, int(vals[0]) - 1] + [float(v) for v in vals[1:]])
    a = np.array(rows, dtype=float)
    return a[np.lexsort((a[:, 1], a[:, 0]))]


def run_liggghts(scene, exe, keep=None):
    tmp = Path(tempfile.mkdtemp(prefix=f"lig_{scene.name}_"))
    try:
        deck = write_liggghts_case(scene, tmp)
        res = subprocess.run([exe, "-in", deck, "-log", "none"], cwd=tmp,
                             capture_output=True, text=True)
        (tmp / "liggghts.out").write_text(res.stdout + res.stderr)
        if res.returncode != 0 or "ERROR" in res.stdout:
            raise RuntimeError(f"LIGGGHTS failed for {scene.name}; see {tmp}/liggghts.out\n"
                               + res.stdout[-2000:] + res.stderr[-2000:])
        traj = read_dump(tmp / "traj.dump", scene.dt)
        loop = [l for l in res.stdout.splitlines() if l.startswith("Loop time")]
        return traj, (loop[0] if loop else "")
    finally:
        if keep:
            dest = Path(keep) / scene.name
            if dest.exists():
                shutil.rmtree(dest)
            shutil.copytree(tmp, dest)
        shutil.rmtree(tmp, ignore_errors=True)


def write_csv(path, traj):
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in traj:
            f.write(repr(float(r[0])) + f",{int(r[1])}," + ",".join("%.14g" % v for v in r[2:]) + "\n")


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    idx = [header.index(c) for c in COLUMNS]
    a = data[:, idx]
    return a[np.lexsort((a[:, 1], a[:, 0]))]


# --------------------------------------------------------------------------- intrude

def run_intrude(scene, exe):
    out = Path(tempfile.mkdtemp(prefix=f"intrude_{scene.name}_"))
    try:
        res = subprocess.run([str(exe), "simulate", str(scene.path), "--out", str(out)],
                             capture_output=True, text=True)
        if res.returncode != 0:
            raise RuntimeError(f"intrude failed for {scene.name}:\n{res.stdout[-2000:]}{res.stderr[-2000:]}")
        return read_csv(out / "trajectory.csv")
    finally:
        shutil.rmtree(out, ignore_errors=True)


# --------------------------------------------------------------------------- analysis

def column_scales(ref):
    """Scale of each quantity: max |value| over the run; a column that is zero throughout
    uses the largest scale of its 3-vector (e.g. ty for an identically zero tx), and a
    vector that is zero throughout uses 1 (absolute deviation)."""
    s = np.abs(ref[:, 2:]).max(axis=0)
    out = s.copy()
    for g in range(0, len(QUANTITIES), 3):
        vec = s[g:g + 3].max()
        for k in range(g, g + 3):
            if s[k] <= 1e-12 * vec:
                out[k] = vec
            if out[k] == 0.0:
                out[k] = 1.0
    return out


def deviations(ref, other, dt):
    """Max relative deviation per quantity over the rows both trajectories have."""
    key = lambda a: np.rint(a[:, 0] / dt).astype(np.int64) * 1000003 + a[:, 1].astype(np.int64)
    kr, ko = key(ref), key(other)
    common, ir, io = np.intersect1d(kr, ko, return_indices=True)
    missing = len(kr) - len(common)
    extra = len(ko) - len(common)
    scale = column_scales(ref)
    dev = np.abs(ref[ir, 2:] - other[io, 2:]).max(axis=0) / scale if len(common) else np.full(15, np.inf)
    return dev, missing, extra


def per_particle(traj):
    """{id: (times, rows)}."""
    out = {}
    for pid in np.unique(traj[:, 1]).astype(int):
        rows = traj[traj[:, 1] == pid]
        out[pid] = rows
    return out


def contacts(scene, traj):
    """Restitution of each contact: list of (label, e or None, note)."""
    P = per_particle(traj)
    res = []
    bodies = []
    n = len(scene.particles)
    for i in range(n):
        for j in range(i + 1, n):
            bodies.append(("p", i, j))
        for k in range(len(scene.planes)):
            bodies.append(("w", i, k))
    for kind, i, j in bodies:
        A = P[i]
        ri = scene.particles[i]["radius"]
        if kind == "p":
            B = P[j]
            m = min(len(A), len(B))
            d = A[:m, 2:5] - B[:m, 2:5]
            dist = np.linalg.norm(d, axis=1)
            nrm = d / dist[:, None]
            overlap = ri + scene.particles[j]["radius"] - dist
            vrel = A[:m, 5:8] - B[:m, 5:8]
            label = f"particle {i} - particle {j}"
        else:
            w = scene.planes[j]
            m = len(A)
            nvec = np.array(w["normal"])
            dist = (A[:, 2:5] - np.array(w["point"])) @ nvec
            nrm = np.tile(nvec, (m, 1))
            overlap = ri - dist
            vrel = A[:, 5:8]
            label = f"particle {i} - plane {j}"
        vn = np.einsum("ij,ij->i", vrel, nrm)
        touching = overlap > 0
        if not touching.any():
            continue
        k0 = int(np.argmax(touching))
        if k0 == 0:
            # persistent contact from the start: report the tangential speed ratio instead
            vt = vrel - vn[:, None] * nrm
            r0, r1 = np.linalg.norm(vt[0]), np.linalg.norm(vt[-1])
            res.append((label, None, f"in contact from t=0; |v_t| end/start = {r1 / r0:.6f}"
                        if r0 > 0 else "in contact from t=0"))
            continue
        after = np.nonzero(~touching[k0:])[0]
        if len(after) == 0:
            res.append((label, None, "still in contact at the end"))
            continue
        k1 = k0 + int(after[0])
        e = -vn[k1] / vn[k0 - 1]
        res.append((label, e, f"t_contact ~ [{A[k0 - 1, 0]:.4g}, {A[k1, 0]:.4g}] s"))
    return res


def rolling_note(scene, traj):
    """For a single sphere that starts touching a plane (sliding_to_rolling): the final
    tangential speed over the initial one (5/7 for a rigid ball) and when slipping ended."""
    if not scene.planes or len(scene.particles) != 1:
        return None
    A = per_particle(traj)[0]
    w = scene.planes[0]
    nvec = np.array(w["normal"])
    R = scene.particles[0]["radius"]
    if (A[0, 2:5] - np.array(w["point"])) @ nvec > R * (1 + 1e-9):
        return None
    v = A[:, 5:8]
    vt = np.linalg.norm(v - np.outer(v @ nvec, nvec), axis=1)
    if vt[0] == 0:
        return None
    settled = np.nonzero(np.abs(vt - vt[-1]) < 1e-3 * vt[0])[0]
    t_stick = A[settled[0], 0] if len(settled) else float("nan")
    return (f"v_t end / v_t start = {vt[-1] / vt[0]:.6f} (rigid ball 5/7 = {5 / 7:.6f}); "
            f"|v_t - v_t,end| < 1e-3 v_t,start from t = {t_stick:.5g} s")


# --------------------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", help="scene TOML files (default: examples/verify/*.toml)")
    ap.add_argument("--intrude", default=str(ROOT / "build" / "apps" / "intrude" / "intrude"),
                    help="intrude binary (default: build/apps/intrude/intrude under the repo root)")
    ap.add_argument("--liggghts", default="liggghts", help="LIGGGHTS executable (default: liggghts)")
    ap.add_argument("--tol", type=float, default=1e-6, help="max allowed relative deviation (default 1e-6)")
    ap.add_argument("--from-reference", action="store_true",
                    help="do not run LIGGGHTS; compare against reference/<scene>.csv")
    ap.add_argument("--no-save", action="store_true", help="do not overwrite reference/<scene>.csv")
    ap.add_argument("--keep", metavar="DIR", help="keep each LIGGGHTS work directory under DIR")
    args = ap.parse_args(argv)

    scenes = [Path(s) for s in args.scenes] or sorted(SCENE_DIR.glob("*.toml"))
    if not scenes:
        print(f"no scenes found in {SCENE_DIR}", file=sys.stderr)
        return 2
    have_liggghts = shutil.which(args.liggghts) is not None and not args.from_reference
    if not have_liggghts and not args.from_reference:
        print(f"note: {args.liggghts} not found; using the saved references")
    intrude = Path(args.intrude)
    have_intrude = intrude.is_file()
    if not have_intrude:
        print(f"note: intrude binary {intrude} not found; running LIGGGHTS only")
    REF_DIR.mkdir(exist_ok=True)

    failed = []
    for path in scenes:
        scene = Scene(path)
        print(f"\n=== {scene.name}  ({scene.steps} steps of {scene.dt:g} s, output every {scene.every})")
        ref_path = REF_DIR / f"{scene.name}.csv"
        if have_liggghts:
            ref, loop = run_liggghts(scene, args.liggghts, args.keep)
            print(f"LIGGGHTS: {loop}")
            if not args.no_save:
                write_csv(ref_path, ref)
                ref = read_csv(ref_path)   # compare against exactly what is committed
                print(f"saved {ref_path.relative_to(ROOT)} ({ref_path.stat().st_size / 1024:.0f} kB, {len(ref)} rows)")
        else:
            if not ref_path.exists():
                print(f"no reference {ref_path}; skipped")
                failed.append(scene.name)
                continue
            ref = read_csv(ref_path)
        mine = run_intrude(scene, intrude) if have_intrude else None

        print("restitution (-v_n after / v_n before):")
        cr = contacts(scene, ref)
        cm = contacts(scene, mine) if mine is not None else [None] * len(cr)
        for a, b in zip(cr, cm):
            es = lambda c: "   n/a   " if c is None or c[1] is None else f"{c[1]:.7f}"
            print(f"  {a[0]:<26} LIGGGHTS {es(a)}  intrude {es(b)}   {a[2]}")
        note = rolling_note(scene, ref)
        if note:
            print(f"  LIGGGHTS: {note}")
            if mine is not None:
                print(f"  intrude:  {rolling_note(scene, mine)}")

        if mine is None:
            continue
        dev, missing, extra = deviations(ref, mine, scene.dt)
        print(f"{'quantity':>9} {'max rel dev':>12} {'scale':>12}")
        scale = column_scales(ref)
        for q, d, s in zip(QUANTITIES, dev, scale):
            flag = "  FAIL" if not d <= args.tol else ""
            print(f"{q:>9} {d:12.3e} {s:12.4e}{flag}")
        if missing or extra:
            print(f"rows: {missing} LIGGGHTS rows missing from intrude, {extra} extra intrude rows")
        if not (dev <= args.tol).all() or missing:
            failed.append(scene.name)

    if have_intrude:
        print(f"\n{len(scenes) - len(failed)} passed, {len(failed)} failed" + (f": {' '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
