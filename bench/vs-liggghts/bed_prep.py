#!/usr/bin/python3
"""Bed preparation, intrude vs LIGGGHTS 3.8: wall time from an empty container to a settled bed,
and whether the beds are equivalent (packing fraction away from the walls, distribution of
normal contact forces at rest). Writes bench/results/DATE-bed-prep[-TAG].md.

  /usr/bin/python3 bench/vs-liggghts/bed_prep.py [--case large] [--methods deposit,compact]
        [--compact 0.55] [--replicate 3,3] [--cores 2] [--out /tmp/intrude-bed-prep]
        [--intrude build/apps/intrude/intrude] [--tag T]

Cases: "quick" (examples/quick.toml: 6 mm grains, 12 x 10 cm filled to 8 cm, ~5100 grains) and
"large" (the paper's 25 x 25 cm container filled to 10 cm with 6 mm grains, ~33 k grains).

- intrude, one bed per --methods entry, each followed by a very short intrusion (not timed);
  time: summary.json bed.wall_time_s.
  deposit: bed.method = deposit (sequential deposition into stable positions, compressed
  geometrically under the bed's weight, then settled: nothing falls);
  compact: bed.compact_packing_fraction = --compact (the inserted column is compacted
  geometrically, without overlaps, before it is poured: grains fall ~1-2 cm instead of ~10 cm);
  plain: the uncompacted insertion column (the default of the reduced sweeps), for reference;
  replicate: bed.replicate = --replicate with the compacted column (a periodic patch of 1/(x*y)
  of the container is poured, copied over the container, cut at the walls and settled there).
- LIGGGHTS: pour_liggghts.py --like the intrude run (same grains, box, materials, time step;
  loose jittered lattice at packing fraction 0.30 with small random velocities, the usual
  pour-and-settle deck) stopped by the same criterion: intrude stops when the mean kinetic
  energy per grain is below bed.settle_energy_ratio * m g d (checked every
  bed.settle_check_interval), so LIGGGHTS stops when its rms speed is below
  sqrt(2 * ratio * g * d), checked at the same interval. Time: the "Loop time" of its runs.
- Both codes on --cores cores (threads / MPI ranks).
- Packing fraction: the same measurement for both beds (slabs of d/4 over grains whose centres
  are >= 3 d from the side walls, bulk between 3 d above the floor and 3 d below the surface),
  reimplemented here and checked against intrude's own figure for its bed.
- Normal forces at rest: intrude's rest snapshot (`intrude analyze`), LIGGGHTS's compute
  pair/gran/local force_normal after settling; f_n / <f_n> in bins of 0.25, the mean, the
  fraction of contacts above 2 and 6 <f_n>, and the largest difference of the two cumulative
  distributions (Kolmogorov-Smirnov distance of the binned data).
"""
import argparse
import datetime as dt
import json
import math
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.path.insert(0, str(HERE / "intrusion"))
import lig  # noqa: E402

CASES = {
    "quick": dict(config="examples/quick.toml", sets=[],
                  text="examples/quick.toml: 6 mm grains, 12 x 10 cm box filled to 8 cm"),
    "large": dict(config="examples/quick.toml",
                  sets=["container.size=[0.25,0.25]", "container.fill_height=0.10"],
                  text="the paper's container: 25 x 25 cm filled to 10 cm, 6 mm grains"),
}


def run(cmd, **kw):
    print("+ " + shlex.join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], check=True, **kw)


def cpu_model():
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown"


VARIANTS = {"deposit": "intrude, deposited", "compact": "intrude, compacted column",
            "plain": "intrude, plain column", "replicate": "intrude, replicated patch"}


def intrude_bed(args, case, out, variant):
    """Prepares a bed with intrude (fresh cache), returns the run directory."""
    sets = list(CASES[case]["sets"]) + [
        f"run.threads={args.cores}", "intruders.depth=0.002",
        f"bed.cache_dir={out / 'cache'}", f"bed.seed={args.seed}"]
    if variant in ("compact", "replicate"):
        sets.append(f"bed.compact_packing_fraction={args.compact}")
    if variant == "replicate":
        sets.append(f"bed.replicate=[{args.replicate}]")
    elif variant == "deposit":
        sets.append("bed.method=deposit")
    run_dir = out / f"intrude-{variant}"
    cache = out / "cache"
    if cache.exists():
        for f in cache.iterdir():
            f.unlink()
    cmd = [args.intrude, "run", REPO / CASES[case]["config"], "--out", run_dir, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    run(cmd)
    run([args.intrude, "analyze", run_dir])
    return run_dir


def measure_bed(x, y, z, r, lx, ly, d, margin_d=3.0):
    """Bulk packing fraction as intrude's measure_bed (scene/measure.cpp)."""
    margin = margin_d * d
    x0, x1, y0, y1 = margin, lx - margin, margin, ly - margin
    area = (x1 - x0) * (y1 - y0)
    ztop = float(np.max(z + r))
    b = 0.25 * d
    nb = int(math.ceil(ztop / b)) + 1
    vol = np.zeros(nb)
    sel = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    for zc, rc in zip(z[sel], r[sel]):
        k0 = max(0, int(math.floor((zc - rc) / b)))
        k1 = min(nb - 1, int(math.floor((zc + rc) / b)))
        for k in range(k0, k1 + 1):
            lo = max(k * b, zc - rc) - zc
            hi = min((k + 1) * b, zc + rc) - zc
            if hi > lo:
                vol[k] += math.pi * (rc * rc * hi - hi ** 3 / 3) - math.pi * (rc * rc * lo - lo ** 3 / 3)
    zc = (np.arange(nb) + 0.5) * b
    phi = vol / (area * b)

    def mean_between(za, zb):
        m = (zc >= za) & (zc <= zb)
        return float(phi[m].mean()) if m.any() else 0.0

    bulk = mean_between(margin, max(margin + b, 0.5 * ztop))
    surface = 0.0
    for _ in range(4):
        for k in range(nb - 1, 0, -1):
            if phi[k - 1] >= 0.5 * bulk:
                t = (phi[k - 1] - 0.5 * bulk) / max(phi[k - 1] - phi[k], 1e-300)
                surface = zc[k - 1] + t * b
                break
        refined = mean_between(margin, surface - margin)
        if refined <= 0 or refined == bulk:
            break
        bulk = refined
    return bulk, surface


def read_bed_csv(path):
    a = np.genfromtxt(path, delimiter=",", names=True)
    return a["x"], a["y"], a["z"], a["radius"]


def pdf_stats(fn_over_mean_density, centers, width=0.25):
    p = np.asarray(fn_over_mean_density) * width
    c = np.asarray(centers)
    return dict(frac_above_2=float(p[c - width / 2 >= 2.0 - 1e-9].sum()),
                frac_above_6=float(p[c - width / 2 >= 6.0 - 1e-9].sum()),
                cdf=np.cumsum(p))


def binned_pdf(fn, width=0.25, max_ratio=30.0):
    fn = np.asarray(fn)
    mean = float(fn.mean())
    edges = np.arange(0.0, max_ratio + width / 2, width)
    h, _ = np.histogram(fn / mean, bins=edges)
    return mean, 0.5 * (edges[1:] + edges[:-1]), h / (len(fn) * width)


def read_contacts_dump(path):
    """Normal-force magnitudes of the last snapshot of a LIGGGHTS dump local file."""
    lines = Path(path).read_text().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: ENTRIES")]
    if not starts:
        raise SystemExit(f"{path}: no ENTRIES")
    rows = [l.split() for l in lines[starts[-1] + 1:] if l and not l.startswith("ITEM")]
    f = np.array(rows, dtype=float)
    fn = np.sqrt((f[:, :3] ** 2).sum(axis=1))
    return fn[fn > 0]


def intrude_pdf(run_dir):
    rows = [l.split(",") for l in (run_dir / "analysis" / "force_pdf.csv").read_text().splitlines()[1:]]
    rest = [(float(c), float(p)) for lab, c, p in rows if lab == "rest"]
    counts = [l.split(",") for l in (run_dir / "analysis" / "force_counts.csv").read_text().splitlines()[1:]]
    mean = next(float(r[3]) for r in counts if r[0] == "rest")
    contacts = next(int(r[2]) for r in counts if r[0] == "rest")
    return mean, contacts, np.array([c for c, _ in rest]), np.array([p for _, p in rest])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="large", choices=list(CASES))
    ap.add_argument("--compact", type=float, default=0.55, help="bed.compact_packing_fraction (0.55)")
    ap.add_argument("--cores", type=int, default=2, help="intrude threads and LIGGGHTS ranks (2)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--replicate", default="3,3",
                    help="tiles per side of the replicate method's periodic patch (3,3)")
    ap.add_argument("--methods", default="deposit,compact",
                    help="intrude's preparations, comma-separated: deposit (bed.method = deposit), "
                         "compact (compacted column), plain (uncompacted column), replicate (a "
                         "compacted column poured as a periodic patch of 1/(x*y) of the container, "
                         "copied over it, cut at the walls and settled: bed.replicate); default "
                         "deposit,compact")
    ap.add_argument("--out", type=Path, default=Path("/tmp/intrude-bed-prep"))
    ap.add_argument("--intrude", default=str(REPO / "build" / "apps" / "intrude" / "intrude"))
    ap.add_argument("--results", type=Path, default=REPO / "bench" / "results")
    ap.add_argument("--tag", default="")
    ap.add_argument("--no-save", action="store_true")
    args = ap.parse_args(argv)
    args.out = args.out.resolve()
    args.out.mkdir(parents=True, exist_ok=True)
    lig.ensure_packages()

    rows = {}
    variants = [v.strip() for v in args.methods.split(",") if v.strip()]
    for v in variants:
        if v not in VARIANTS:
            ap.error(f"--methods: {v!r} is not one of {', '.join(VARIANTS)}")
    for variant in variants:
        name = VARIANTS[variant]
        rd = intrude_bed(args, args.case, args.out, variant)
        sm = json.loads((rd / "summary.json").read_text())
        bed = sm["bed"]
        x, y, z, r = read_bed_csv(rd / "bed.csv")
        cfg = sm["config"]
        lx, ly = cfg["container"]["size"][:2]
        d = float(cfg["particles"]["diameter"])
        phi, surf = measure_bed(x, y, z, r, lx, ly, d)
        mean, contacts, c, p = intrude_pdf(rd)
        steps = bed["steps"]
        if bed.get("patch_steps"):
            steps = f"{bed['patch_steps']} on a patch of {bed['patch_particles']} + {bed['steps']}"
        rows[name] = dict(particles=bed["particles"], steps=steps, sim_time=bed["simulated_time_s"],
                          wall=bed["wall_time_s"], phi=phi, phi_intrude=bed["packing_fraction"], surface=surf,
                          mean_fn=mean, contacts=contacts, centers=c.tolist(), density=p.tolist(), run_dir=str(rd))
        ratio, interval = cfg["bed"]["settle_energy_ratio"], cfg["bed"]["settle_check_interval"]
        dt_ = cfg["run"]["timestep"]
        like = rd

    vstop = math.sqrt(2 * ratio * 9.81 * d)
    check = max(1, int(interval / dt_))
    lig_out = args.out / "liggghts"
    run([sys.executable, HERE / "intrusion" / "pour_liggghts.py", "--like", like, "--out", lig_out,
         "--np", args.cores, "--vstop", f"{vstop:.6g}", "--check", check, "--seed", args.seed, "--contacts"])
    ps = json.loads((lig_out / "pour_summary.json").read_text())
    x, y, z, r = read_bed_csv(lig_out / "bed.csv")
    phi, surf = measure_bed(x, y, z, r, lx, ly, d)
    fn = read_contacts_dump(lig_out / "liggghts_pour" / "contacts.dump")
    mean, c, p = binned_pdf(fn)
    rows["LIGGGHTS"] = dict(particles=ps["particles"], steps=ps["steps"], sim_time=ps["settle_time_s"],
                            wall=ps["wall_time_s"], phi=phi, phi_intrude=None, surface=surf, mean_fn=mean,
                            contacts=int(len(fn)), centers=c.tolist(), density=p.tolist(),
                            settled=ps["settled"])

    lg = rows["LIGGGHTS"]
    lines = [f"# Bed preparation, intrude vs LIGGGHTS ({dt.date.today().isoformat()})", "",
             f"- machine: {cpu_model()}, {os.cpu_count()} cores; both codes on {args.cores} core(s)",
             f"- commit: {subprocess.run(['git', '-C', REPO, 'rev-parse', '--short', 'HEAD'], capture_output=True, text=True).stdout.strip()}",
             f"- case: {args.case} ({CASES[args.case]['text']}), bed seed {args.seed}",
             f"- settling criterion: mean KE per grain < {ratio:g} m g d (intrude), rms speed < "
             f"{vstop:.4g} m/s (LIGGGHTS), checked every {check} steps",
             f"- command: `{shlex.join([sys.executable] + sys.argv)}`", "",
             "| code | grains | steps | simulated s | wall s | speed-up vs LIGGGHTS | phi (3 d from walls) | "
             "surface cm | <f_n> N | contacts | f_n > 2<f_n> | f_n > 6<f_n> | KS distance to LIGGGHTS |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lst = pdf_stats(lg["density"], lg["centers"])
    for name, rw in rows.items():
        st = pdf_stats(rw["density"], rw["centers"])
        ks = float(np.max(np.abs(st["cdf"] - lst["cdf"]))) if len(st["cdf"]) == len(lst["cdf"]) else float("nan")
        rw.update(frac_above_2=st["frac_above_2"], frac_above_6=st["frac_above_6"], ks=ks)
        lines.append(f"| {name} | {rw['particles']} | {rw['steps']} | {rw['sim_time']:.3f} | {rw['wall']:.1f} | "
                     f"{lg['wall'] / rw['wall']:.2f} | {rw['phi']:.4f} | {rw['surface'] * 100:.2f} | "
                     f"{rw['mean_fn']:.4g} | {rw['contacts']} | {st['frac_above_2']:.4f} | "
                     f"{st['frac_above_6']:.5f} | {ks:.3f} |")
    lines += ["", "intrude's own packing fraction of its beds (check of the measurement above): " +
              ", ".join(f"{k}: {v['phi_intrude']:.4f}" for k, v in rows.items() if v["phi_intrude"]),
              f"LIGGGHTS settled: {lg['settled']}"]
    text = "\n".join(lines) + "\n"
    print(text)
    lig.save_json(args.out / "bed_prep.json", rows)
    if not args.no_save:
        path = args.results / f"{dt.date.today().isoformat()}-bed-prep{'-' + args.tag if args.tag else ''}.md"
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
