"""Shared helpers for the LIGGGHTS intrusion/pour scripts (python3 + numpy only).

Nothing here is LIGGGHTS code: it writes LIGGGHTS input files and runs the Debian
`liggghts` binary (optionally under mpirun).
"""
import json
import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

# Paper (Pravin et al. 2021, Table I) defaults, used when a config does not say otherwise.
PAPER = dict(density=1100.0, youngs_modulus=5e6, poisson_ratio=0.3, restitution=0.2, friction=0.5)

# atom types: LIGGGHTS uses atom types as material ids for meshes and primitive walls too
T_GRAIN, T_WALL, T_ROD = 1, 2, 3


def g17(v):
    return repr(float(v))


def get(d, dotted, default=None):
    """get(cfg, 'particles.friction') with a default for missing keys."""
    cur = d
    for k in dotted.split("."):
        if not isinstance(cur, dict) or k not in cur or cur[k] is None:
            return default
        cur = cur[k]
    return cur


def materials_block(grain, wall, rod):
    """fix property/global lines for three materials (dicts with youngs_modulus,
    poisson_ratio) and the pairwise restitution / friction: grain-grain from `grain`,
    grain-wall from `wall`, grain-rod from `rod`. Pairs that never touch (wall-rod,
    wall-wall, rod-rod) get the grain values as placeholders."""
    E = [grain["youngs_modulus"], wall["youngs_modulus"], rod["youngs_modulus"]]
    nu = [grain["poisson_ratio"], wall["poisson_ratio"], rod["poisson_ratio"]]

    def matrix(key):
        m = [[grain[key]] * 3 for _ in range(3)]
        m[0][1] = m[1][0] = wall[key]
        m[0][2] = m[2][0] = rod[key]
        return " ".join(g17(v) for row in m for v in row)

    return "\n".join([
        "fix m1 all property/global youngsModulus peratomtype " + " ".join(g17(v) for v in E),
        "fix m2 all property/global poissonsRatio peratomtype " + " ".join(g17(v) for v in nu),
        "fix m3 all property/global coefficientRestitution peratomtypepair 3 " + matrix("restitution"),
        "fix m4 all property/global coefficientFriction peratomtypepair 3 " + matrix("friction"),
    ]) + "\n"


def write_data(path, ids, pos, radius, density, box, vel=None, comment="LIGGGHTS data file"):
    """atom_style granular data file: 'atom-ID atom-type diameter density x y z'."""
    box = np.asarray(box, float)
    with open(path, "w") as f:
        f.write(f"{comment}\n\n{len(ids)} atoms\n3 atom types\n\n")
        for k, ax in enumerate("xyz"):
            f.write(f"{g17(box[k, 0])} {g17(box[k, 1])} {ax}lo {ax}hi\n")
        f.write("\nAtoms\n\n")
        for i, p, r, rho in zip(ids, pos, radius, density):
            f.write(f"{int(i)} {T_GRAIN} {g17(2 * r)} {g17(rho)} {g17(p[0])} {g17(p[1])} {g17(p[2])}\n")
        if vel is not None:
            f.write("\nVelocities\n\n")
            for i, v in zip(ids, vel):
                f.write(f"{int(i)} {g17(v[0])} {g17(v[1])} {g17(v[2])} 0 0 0\n")


def box_walls(Lx, Ly):
    """Floor z = 0 and four side walls as primitive planes (they act on both sides)."""
    return "".join([
        f"fix wfloor all wall/gran model hertz tangential history primitive type {T_WALL} zplane 0.0\n",
        f"fix wx0 all wall/gran model hertz tangential history primitive type {T_WALL} xplane 0.0\n",
        f"fix wx1 all wall/gran model hertz tangential history primitive type {T_WALL} xplane {g17(Lx)}\n",
        f"fix wy0 all wall/gran model hertz tangential history primitive type {T_WALL} yplane 0.0\n",
        f"fix wy1 all wall/gran model hertz tangential history primitive type {T_WALL} yplane {g17(Ly)}\n",
    ])


def header():
    return f"""units           si
atom_style      granular
atom_modify     map array
boundary        f f m
newton          off
communicate     single vel yes
hard_particles  yes
"""

def ensure_packages():
    """Installs liggghts and mpirun (openmpi-bin) from Debian if they are missing."""
    missing = [pkg for exe, pkg in (("liggghts", "liggghts"), ("mpirun", "openmpi-bin"))
               if shutil.which(exe) is None]
    if not missing:
        return
    print(f"installing {' '.join(missing)} with apt-get", flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    cmd = sudo + ["apt-get", "install", "-y", "--no-install-recommends"] + missing
    if subprocess.run(cmd, env=env).returncode != 0:
        subprocess.run(sudo + ["apt-get", "update"], env=env, check=True)
        subprocess.run(cmd, env=env, check=True)


def liggghts_cmd(np_, exe="liggghts"):
    if np_ and np_ > 1:
        return ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(np_), exe]
    return [exe]


def run(deck, cwd, np_=1, exe="liggghts", echo=False):
    """Run LIGGGHTS on `deck` (a file name in cwd). Returns (stdout text, wall seconds)."""
    cmd = liggghts_cmd(np_, exe) + ["-in", deck, "-log", "log.liggghts"]
    t0 = time.perf_counter()
    with open(Path(cwd) / "liggghts.out", "w") as out:
        res = subprocess.run(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - t0
    text = (Path(cwd) / "liggghts.out").read_text()
    if echo:
        print(text)
    if res.returncode != 0 or re.search(r"^ERROR", text, re.M):
        tail = "\n".join(text.splitlines()[-30:])
        raise RuntimeError(f"LIGGGHTS failed in {cwd} (exit {res.returncode}):\n{tail}")
    return text, wall


LOOP_RE = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)


def loop_times(text):
    """[(seconds, procs, steps, atoms)] for each `run` in a LIGGGHTS screen output."""
    return [(float(a), int(b), int(c), int(d)) for a, b, c, d in LOOP_RE.findall(text)]


def read_dump(path):
    """Last snapshot of a LAMMPS text dump as {column: array}, sorted by id."""
    with open(path) as f:
        lines = f.read().splitlines()
    k = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    n = int(lines[[i for i, l in enumerate(lines) if l.startswith("ITEM: NUMBER OF ATOMS")][-1] + 1])
    a = np.array([[float(v) for v in l.split()] for l in lines[k + 1:k + 1 + n]])
    a = a[np.argsort(a[:, cols.index("id")])]
    return {c: a[:, i] for i, c in enumerate(cols)}


def read_bed(path):
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    with open(path) as f:
        cols = f.readline().strip().split(",")
    return {c: a[:, i] for i, c in enumerate(cols)}


def write_bed(path, ids, pos, radius, density):
    with open(path, "w") as f:
        f.write("id,x,y,z,radius,density\n")
        for i, p, r, rho in zip(ids, pos, radius, density):
            f.write(f"{int(i)},{p[0]!r},{p[1]!r},{p[2]!r},{float(r)!r},{float(rho)!r}\n")


def surface_height(x, y, z, r, Lx, Ly, cell=None):
    """Bed surface estimate: mean over an xy grid of cells (2 mean diameters wide, one cell
    kept clear of the walls) of the highest particle top z + r in each cell."""
    d = 2 * float(np.mean(r))
    cell = cell or 2 * d
    nx, ny = max(int(Lx / cell), 1), max(int(Ly / cell), 1)
    ix = np.clip((x / Lx * nx).astype(int), 0, nx - 1)
    iy = np.clip((y / Ly * ny).astype(int), 0, ny - 1)
    top = np.full((nx, ny), -np.inf)
    np.maximum.at(top, (ix, iy), z + r)
    inner = top[1:-1, 1:-1] if nx > 2 and ny > 2 else top
    inner = inner[np.isfinite(inner)]
    return float(np.mean(inner))


def work(depth, fz):
    """W = integral of fz d(depth) from depth 0 to the final depth (trapezoid); samples
    above the surface (depth < 0) are dropped and the crossing segment is interpolated."""
    depth = np.asarray(depth, float)
    fz = np.asarray(fz, float)
    if len(depth) < 2:
        return 0.0
    keep = depth >= 0
    d, f = depth[keep], fz[keep]
    first = int(np.argmax(keep))
    if first > 0 and keep.any():
        d0, d1, f0, f1 = depth[first - 1], depth[first], fz[first - 1], fz[first]
        f_at0 = f0 + (f1 - f0) * (0 - d0) / (d1 - d0)
        d, f = np.concatenate([[0.0], d]), np.concatenate([[f_at0], f])
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(d)))


def save_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2)
        f.write("\n")
