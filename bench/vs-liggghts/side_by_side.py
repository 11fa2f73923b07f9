#!/usr/bin/python3
"""intrude vs LIGGGHTS 3.8 side by side: work W over several beds, and intrusion throughput
at 1 and 2 cores, in one command. Writes a dated Markdown report.

  /usr/bin/python3 bench/vs-liggghts/side_by_side.py [--seeds 3] [--repeats 3] [--large]
        [--out /tmp/intrude-vs-liggghts] [--intrude /tmp/intrude-bench/intrude]
        [--results bench/results] [--no-save]

Case "quick" (examples/quick.toml: 6 mm grains, 12 x 10 cm box filled to 8 cm, ~5100 grains,
square rods D 5 mm, L 5 cm, gap 3 d, 1 m/s to 5 cm, dt 5e-6):
  1. W: for bed seeds 1..K, `intrude run` (--w-threads, 1; prepares the bed and caches it in
     OUT/bed-cache) and run_liggghts.py on the same run directory (1 rank). Per seed
     W_intrude, W_LIGGGHTS and their ratio; mean and std of the ratio; bed-to-bed spread
     std/mean of W in each code (sample std, ddof = 1); mean total force in depth bins.
  2. Throughput: for seed 1, R rounds of  intrude 1 thread, LIGGGHTS 1 rank, intrude 2
     threads, LIGGGHTS 2 ranks  (alternating, so slow drifts of the machine hit both codes).
     intrude reruns load the cached bed; its time is summary.json `wall_time_s` (intrusion
     only); LIGGGHTS's is the "Loop time" of the intrusion `run` (run_liggghts.py). Medians.
     The timed intrude runs write what the LIGGGHTS deck writes, the rod forces only
     (`output.snapshots = false`); the W runs keep their snapshots for `intrude analyze`.
--large adds the paper's container with 6 mm grains (25 x 25 cm filled to 10 cm, ~34 k grains,
cylindrical rods s = 2 d, to 8 cm) with K = 1 and R = 1. --cases quick,large,fine picks cases;
"fine" is the paper's 2 mm grains in the reduced 8 x 9 cm container (~107 k grains, the bed of
the reduced sweeps from the user's bed cache), cylinders s = 2 d, 2 cm deep (K = 1).

For each timed run the report also gives the CPU used by *other* processes while it ran
(busy time in /proc/stat minus this script's children's CPU time, in cores), to show whether
the machine was quiet; before each run it waits (up to --quiet-max-wait s) until the other
processes use < --quiet-threshold cores, and it repeats a timing run during which they used
more than --disturbed cores (up to --retries times; the least disturbed attempt counts).
Raw numbers: OUT/side_by_side.json.
"""
import argparse
import datetime as dt
import json
import os
import re
import resource
import shlex
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.path.insert(0, str(HERE / "intrusion"))
import lig  # noqa: E402

RUN_LIGGGHTS = HERE / "intrusion" / "run_liggghts.py"

CASES = {
    "quick": dict(
        config="examples/quick.toml", sets=[],
        text="examples/quick.toml: 6 mm grains, 12 x 10 cm box filled to 8 cm, square rods "
             "D = 5 mm, L = 5 cm, gap 3 d, 1 m/s to 5 cm, dt 5e-6 s"),
    "large": dict(
        config="examples/quick.toml",
        sets=["container.size=[0.25,0.25]", "container.fill_height=0.10", "intruders.depth=0.08",
              "intruders.shape=cylinder", "intruders.gap_over_d=2"],
        text="examples/quick.toml with the paper's container: 25 x 25 cm filled to 10 cm, 6 mm "
             "grains, cylindrical rods D = 5 mm, L = 5 cm, gap 2 d, 1 m/s to 8 cm, dt 5e-6 s"),
    "fine": dict(
        config="examples/paper/reduced.toml",
        sets=["intruders.shape=cylinder", "intruders.gap_over_d=2", "intruders.depth=0.02"],
        shared_bed=True,
        text="examples/paper/reduced.toml: the paper's 2 mm grains in an 8 x 9 cm container filled "
             "to 10 cm at packing fraction 0.62 (~107 k grains; the bed of the reduced Fig. 2c sweep, "
             "taken from the user's bed cache), cylindrical rods D = 5 mm, L = 5 cm, gap 2 d, 1 m/s, "
             "to 2 cm (shortened: ~4600 steps), dt 5e-6 s"),
}


# --------------------------------------------------------------------------- environment

def sh(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw).stdout.strip()


def ensure_packages():
    lig.ensure_packages()


def cpu_model():
    for line in sh(["lscpu"]).splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def uptime():
    return sh(["uptime"])


def load1():
    return float(Path("/proc/loadavg").read_text().split()[0])


def busy_seconds():
    """Busy CPU time of the whole machine (all cores) from /proc/stat, seconds."""
    f = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    v = [int(x) for x in f]
    busy = v[0] + v[1] + v[2] + sum(v[5:8])        # user nice system irq softirq steal
    return busy / os.sysconf("SC_CLK_TCK")


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


QUIET = dict(threshold=0.25, max_wait=60.0, waited=0.0, nice=0, pin=0)


def _raise_priority():
    if QUIET["nice"]:
        try:
            os.nice(QUIET["nice"])
        except OSError:
            pass          # not root: run at the normal priority


def _one_core():
    """1-core runs of both codes on the same CPU (QUIET['pin']): this machine's two vCPUs have
    run up to 1.6x apart in speed, so an unpinned run's speed depends on where it lands."""
    _raise_priority()
    if QUIET["pin"] >= 0:
        os.sched_setaffinity(0, {QUIET["pin"]})


def wait_quiet():
    """Wait (up to QUIET['max_wait'] s) until the other processes use < QUIET['threshold']
    cores over two consecutive 1 s windows; nothing of ours runs meanwhile. Returns the
    load seen in the last window."""
    t0, ok, load = time.perf_counter(), 0, 0.0
    while True:
        b0 = busy_seconds()
        time.sleep(1.0)
        load = busy_seconds() - b0
        ok = ok + 1 if load < QUIET["threshold"] else 0
        waited = time.perf_counter() - t0
        if ok >= 2 or waited > QUIET["max_wait"]:
            break
    if waited > 5:
        print(f"  (waited {waited:.0f} s for a quiet machine; other load now {load:.2f} cores)", flush=True)
    QUIET["waited"] += waited
    return load


def measured(cmd, log, cores):
    """Run cmd (stdout+stderr to log) once the machine is quiet, on one pinned CPU if
    cores == 1; returns (process wall s, other processes' CPU in cores while it ran)."""
    wait_quiet()
    b0, c0, t0 = busy_seconds(), children_cpu(), time.perf_counter()
    with open(log, "w") as f:
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=REPO,
                            preexec_fn=_one_core if cores == 1 else _raise_priority).returncode
    wall = time.perf_counter() - t0
    other = max(0.0, (busy_seconds() - b0) - (children_cpu() - c0)) / wall
    if rc != 0:
        tail = "\n".join(Path(log).read_text().splitlines()[-30:])
        raise SystemExit(f"command failed (exit {rc}): {shlex.join(map(str, cmd))}\n{tail}")
    return wall, other


# --------------------------------------------------------------------------- the two codes

def run_intrude(args, case, seed, threads, out, snapshots=True):
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    # A case with shared_bed uses the user's bed cache (a bed other work has prepared already).
    cache = [] if CASES[case].get("shared_bed") else [f"bed.cache_dir={args.out / 'bed-cache'}"]
    sets = CASES[case]["sets"] + [f"bed.seed={seed}", f"run.threads={threads}"] + cache
    if not snapshots:
        sets.append("output.snapshots=false")
    cmd = [args.intrude, "run", str(REPO / CASES[case]["config"])]
    for s in sets:
        cmd += ["--set", s]
    cmd += ["--out", str(out), "--quiet"]
    wall, other = measured(cmd, out.parent / f"{out.name}.log", threads)
    s = json.loads((out / "summary.json").read_text())
    intr = s.get("intrusion", {})
    bed = s.get("bed", {})
    fz = load_force(out / "force.csv")
    r = dict(code="intrude", case=case, seed=seed, cores=threads, run_dir=str(out),
             threads_reported=s.get("threads"), particles=int(s["particles"]),
             steps=int(intr.get("steps", s["steps"])),
             wall_time_s=float(intr.get("wall_time_s", s["wall_time_s"])),
             work_J=float(s["work_J"]), work_trapezoid_J=lig.work(fz["depth_m"], fz["fz_total_N"]),
             final_depth_m=float(fz["depth_m"][-1]), surface_height_m=s.get("surface_height_m"),
             bed_cached=bed.get("cached"), bed_wall_time_s=bed.get("wall_time_s"),
             bed_steps=bed.get("steps"), bed_particle_steps_per_second=bed.get("particle_steps_per_second"),
             packing_fraction=bed.get("packing_fraction", s.get("packing_fraction")),
             process_wall_s=wall, other_cpu_cores=other)
    r["particle_steps_per_second"] = r["particles"] * r["steps"] / r["wall_time_s"]
    print(f"  intrude  {case} seed {seed} {threads} thread(s): W = {r['work_J']:.5g} J, "
          f"intrusion {r['wall_time_s']:.2f} s ({r['particle_steps_per_second']:.3g} p-steps/s), "
          f"bed {'cached' if r['bed_cached'] else 'prepared in %.0f s' % (r['bed_wall_time_s'] or 0)}, "
          f"others {other:.2f} cores", flush=True)
    if r["threads_reported"] is not None and int(r["threads_reported"]) != threads:
        print(f"  WARNING: asked for {threads} threads, intrude reports {r['threads_reported']}")
    return r


def run_lig(args, case, seed, np_, run_dir, out):
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    cmd = [sys.executable, str(RUN_LIGGGHTS), str(run_dir), "--out", str(out), "--np", str(np_)]
    out.parent.mkdir(parents=True, exist_ok=True)
    wall, other = measured(cmd, out.parent / f"{out.name}.log", np_)
    s = json.loads((out / "summary.json").read_text())
    text = (out / "liggghts.out").read_text()
    warnings = sorted(set(l.strip() for l in text.splitlines() if "WARNING" in l))
    version = next((l.strip() for l in text.splitlines() if l.startswith("LIGGGHTS (Version")), None)
    fz = load_force(out / "force.csv")
    r = dict(code="LIGGGHTS", case=case, seed=seed, cores=np_, run_dir=str(out),
             ranks_reported=s.get("mpi_ranks"), particles=int(s["particles"]), steps=int(s["steps"]),
             wall_time_s=float(s["wall_time_s"]), work_J=float(s["work_J"]),
             work_trapezoid_J=lig.work(fz["depth_m"], fz["fz_total_N"]),
             final_depth_m=float(s["final_depth_m"]), lost_atoms=int(s.get("lost_atoms", 0)),
             relax_mean_displacement_m=s.get("relax_mean_displacement_m"),
             relax_max_displacement_m=s.get("relax_max_displacement_m"),
             rod_position_error_m=s.get("rod_position_error_m"),
             warnings=warnings, version=version, process_wall_s=wall, other_cpu_cores=other)
    r["particle_steps_per_second"] = r["particles"] * r["steps"] / r["wall_time_s"]
    print(f"  LIGGGHTS {case} seed {seed} {np_} rank(s): W = {r['work_J']:.5g} J, "
          f"intrusion {r['wall_time_s']:.2f} s ({r['particle_steps_per_second']:.3g} p-steps/s), "
          f"lost {r['lost_atoms']}, {len(warnings)} warning kind(s), others {other:.2f} cores", flush=True)
    return r


def load_force(path):
    with open(path) as f:
        cols = f.readline().strip().split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {c: a[:, i] for i, c in enumerate(cols)}


def binned(run_dir, edges):
    F = load_force(Path(run_dir) / "force.csv")
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (F["depth_m"] >= lo) & (F["depth_m"] < hi)
        out.append(float(F["fz_total_N"][m].mean()) if m.any() else float("nan"))
    return out


# --------------------------------------------------------------------------- one case

def run_case(args, case, seeds, repeats):
    base = args.out / case
    print(f"\n== case {case}: {CASES[case]['text']}", flush=True)
    print(f"-- W over bed seeds {seeds} (intrude {args.w_threads} thread(s), LIGGGHTS 1 rank)", flush=True)
    w = []
    for seed in seeds:
        ri = run_intrude(args, case, seed, args.w_threads, base / f"seed{seed}")
        rl = run_lig(args, case, seed, 1, ri["run_dir"], base / f"seed{seed}" / "liggghts")
        w.append(dict(seed=seed, intrude=ri, liggghts=rl))
    print(f"-- throughput, seed {seeds[0]}, {repeats} round(s); load {load1():.2f}", flush=True)
    tput = []
    run_dir = w[0]["intrude"]["run_dir"]

    def timed(fn, *a, out, **kw):
        """A timing run, repeated (up to --retries times) while other processes disturbed it;
        the least disturbed attempt counts."""
        tries = []
        for attempt in range(1 + args.retries):
            tries.append(fn(*a, out if attempt == 0 else f"{out}-a{attempt}", **kw))
            if tries[-1]["other_cpu_cores"] <= args.disturbed:
                break
            if attempt < args.retries:
                print(f"  disturbed (other processes used {tries[-1]['other_cpu_cores']:.2f} cores > "
                      f"{args.disturbed}): repeating", flush=True)
        best = min(tries, key=lambda r: r["other_cpu_cores"])
        best["attempts"] = len(tries)
        best["rejected"] = [dict(wall_time_s=r["wall_time_s"], other_cpu_cores=r["other_cpu_cores"])
                            for r in tries if r is not best]
        tput.append(best)

    for k in range(repeats):
        # Same output as the LIGGGHTS deck, whose intrusion run writes only the thermo rows:
        # no snapshots (on `fine` they are 4 x 50 MB, ~4 s of the run).
        timed(run_intrude, args, case, seeds[0], 1, out=base / f"tput/intrude-t1-r{k}",
              snapshots=False)
        timed(run_lig, args, case, seeds[0], 1, run_dir, out=base / f"tput/liggghts-np1-r{k}")
        timed(run_intrude, args, case, seeds[0], 2, out=base / f"tput/intrude-t2-r{k}",
              snapshots=False)
        timed(run_lig, args, case, seeds[0], 2, run_dir, out=base / f"tput/liggghts-np2-r{k}")
    # depth bins of args.bin
    dmax = min(min(x["intrude"]["final_depth_m"], x["liggghts"]["final_depth_m"]) for x in w)
    edges = np.arange(0.0, dmax + 1e-9, args.bin)
    if dmax - edges[-1] > 1e-4:
        edges = np.append(edges, dmax)
    for x in w:
        x["bins_intrude"] = binned(x["intrude"]["run_dir"], edges)
        x["bins_liggghts"] = binned(x["liggghts"]["run_dir"], edges)
    return dict(case=case, text=CASES[case]["text"], sets=CASES[case]["sets"], seeds=seeds,
                w_threads=args.w_threads,
                repeats=repeats, w=w, tput=tput, edges=edges.tolist())


# --------------------------------------------------------------------------- tables

def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def std(v):
    return statistics.stdev(v) if len(v) > 1 else float("nan")


def case_tables(res):
    w, tput = res["w"], res["tput"]
    out = []
    # W per seed
    rows = []
    ratios = [x["intrude"]["work_J"] / x["liggghts"]["work_J"] for x in w]
    for x, q in zip(w, ratios):
        i, l = x["intrude"], x["liggghts"]
        rows.append([x["seed"], i["particles"], f"{i['surface_height_m'] * 100:.2f}" if i["surface_height_m"] else "n/a",
                     f"{i['packing_fraction']:.4f}" if i["packing_fraction"] else "n/a",
                     i["steps"], f"{i['work_J']:.4f}", f"{l['work_J']:.4f}", f"{q:.3f}",
                     f"{i['work_trapezoid_J'] / l['work_trapezoid_J']:.3f}",
                     f"{l['relax_mean_displacement_m'] * 1e6:.1f} / {l['relax_max_displacement_m'] * 1e6:.0f}",
                     l["lost_atoms"]])
    wi = [x["intrude"]["work_J"] for x in w]
    wl = [x["liggghts"]["work_J"] for x in w]
    if len(w) > 1:
        rows.append(["mean", "", "", "", "", f"{np.mean(wi):.4f}", f"{np.mean(wl):.4f}",
                     f"{np.mean(ratios):.3f} +- {std(ratios):.3f}", "", "", ""])
        rows.append(["spread std/mean", "", "", "", "", f"{std(wi) / np.mean(wi) * 100:.1f} %",
                     f"{std(wl) / np.mean(wl) * 100:.1f} %", "", "", "", ""])
    out.append((f"W per bed seed (intrude on {res['w_threads']} thread(s), LIGGGHTS on 1 rank, same bed)",
                md_table(["seed", "grains", "surface (cm)", "packing", "steps", "W intrude (J)",
                          "W LIGGGHTS (J)", "ratio", "ratio, both W by trapezoid of force.csv",
                          "LIGGGHTS relax moved grains, mean / max (um)", "LIGGGHTS lost atoms"], rows)))
    # depth bins
    e = res["edges"]
    bi = np.array([x["bins_intrude"] for x in w])
    bl = np.array([x["bins_liggghts"] for x in w])
    rows = []
    for k in range(len(e) - 1):
        a, b = float(np.nanmean(bi[:, k])), float(np.nanmean(bl[:, k]))
        per = " ".join(f"{p:.2f}" for p in bi[:, k] / bl[:, k])
        rows.append([f"{e[k] * 1000:.0f} - {e[k + 1] * 1000:.0f}", f"{a:.2f}", f"{b:.2f}", f"{a / b:.3f}", per])
    out.append((f"Mean total rod force fz_total in depth bins, averaged over the {len(w)} bed(s)",
                md_table(["depth (mm)", "intrude (N)", "LIGGGHTS (N)", "ratio", "ratio per seed"], rows)))
    # throughput medians
    med = {}
    for code in ("intrude", "LIGGGHTS"):
        for cores in (1, 2):
            runs = [r for r in tput if r["code"] == code and r["cores"] == cores]
            if runs:
                t = statistics.median(r["wall_time_s"] for r in runs)
                med[code, cores] = dict(t=t, n=runs[0]["particles"], steps=runs[0]["steps"],
                                        pps=runs[0]["particles"] * runs[0]["steps"] / t,
                                        all=[r["wall_time_s"] for r in runs],
                                        other=max(r["other_cpu_cores"] for r in runs))
    rows = []
    for cores in (1, 2):
        for code in ("intrude", "LIGGGHTS"):
            m = med.get((code, cores))
            if not m:
                continue
            ratio = ""
            if code == "intrude" and ("LIGGGHTS", cores) in med:
                ratio = f"{m['pps'] / med['LIGGGHTS', cores]['pps']:.2f}"
            rows.append([res["case"], code, f"{cores} {'thread' if code == 'intrude' else 'rank'}{'s' if cores > 1 else ''}",
                         m["n"], m["steps"], f"{m['t']:.2f}", f"{m['pps']:.3g}", ratio,
                         " ".join(f"{v:.2f}" for v in m["all"]), f"{m['other']:.2f}"])
    out.append((f"Intrusion throughput, seed {res['seeds'][0]}, median of {res['repeats']} (alternating runs)",
                md_table(["case", "code", "threads / processes", "particles", "steps", "median wall time (s)",
                          "particle-steps/s", "intrude / LIGGGHTS at equal cores", "all wall times (s)",
                          "max other CPU load (cores)"], rows)))
    speed = []
    for code in ("intrude", "LIGGGHTS"):
        if (code, 1) in med and (code, 2) in med:
            speed.append(f"{code} 1 -> 2 {'threads' if code == 'intrude' else 'ranks'}: speed-up "
                         f"{med[code, 1]['t'] / med[code, 2]['t']:.2f}")
    # determinism / W of the timing reruns
    wt = {}
    for r in tput:
        wt.setdefault((r["code"], r["cores"]), []).append(r["work_J"])
    wnote = "; ".join(f"{c} {n}: " + " ".join(f"{v:.5f}" for v in vs) for (c, n), vs in wt.items())
    return out, speed, med, wnote


def report(args, results, meta):
    parts = [f"# intrude vs LIGGGHTS 3.8: {meta['date']}", ""]
    parts += [f"- machine: {meta['cpu']}, {os.cpu_count()} cores",
              f"- load before: `{meta['uptime_before']}`",
              f"- load after: `{meta['uptime_after']}`",
              f"- intrude: `{args.intrude}` ({meta['intrude_version']}), /work/main at commit "
              f"`{meta['commit']}` when the run started",
              f"- LIGGGHTS: `{meta['liggghts_version']}` (`/usr/bin/liggghts`, `mpirun --allow-run-as-root "
              f"--oversubscribe -np 2` for 2 ranks)",
              f"- command (from `{REPO}`): `{meta['command']}`",
              f"- total run time of the command: {meta['elapsed_s'] / 60:.1f} min, of which "
              f"{meta['quiet_wait_s'] / 60:.1f} min waiting before runs for the other processes to use "
              f"< {QUIET['threshold']} cores (at most {QUIET['max_wait']:.0f} s per run); all runs at nice "
              f"{QUIET['nice']}; 1-core runs of both codes pinned to "
              f"{'CPU %d' % QUIET['pin'] if QUIET['pin'] >= 0 else 'no CPU'}; a timing run during which the other processes used > {args.disturbed} cores "
              f"was repeated up to {args.retries} times, the least disturbed attempt counts",
              "",
              "W = work of both rods from depth 0 (bed surface) to the final depth, as each code reports it "
              "(intrude `summary.json` `work_J`; LIGGGHTS: run_liggghts.py's trapezoid of its force.csv). "
              "LIGGGHTS starts from intrude's settled bed (bed.csv) of the same seed, relaxes it 1000 "
              "steps with the rods still (no tangential history can be passed over), then runs exactly "
              "intrude's step count with the same dt. Timings are of the intrusion only: intrude "
              "`summary.json` `wall_time_s` (bed loaded from the cache), LIGGGHTS `Loop time` of the "
              "intrusion `run`. Both write the same output in the timed runs: the rod forces every "
              "`run.output_every` steps (intrude: `output.snapshots = false`; the LIGGGHTS deck has "
              "no dump in its intrusion run). \"other CPU load\" is the busy CPU of all processes not started by this "
              "script during a run (whole process, bed loading and LIGGGHTS relaxation included), in "
              "cores (0 = quiet machine).", ""]
    if meta.get("rendered_from"):
        parts += [f"(Report re-rendered from the run's raw numbers `{meta['rendered_from']}` with "
                  f"`--from-json`; the numbers are those of the command above.)", ""]
    if meta.get("notes"):
        parts += ["## Notes", "", meta["notes"].strip(), ""]
    for res in results:
        parts += [f"## Case {res['case']}", "", res["text"] + (
            " (`" + " ".join(f"--set {s}" for s in res["sets"]) + "`)" if res["sets"] else "") + ".", ""]
        tables, speed, med, wnote = case_tables(res)
        for title, t in tables:
            parts += [f"### {title}", "", t, ""]
        parts += ["- " + s for s in speed]
        parts += [f"- W of the timing runs (J): {wnote}"]
        bed = [x["intrude"] for x in res["w"]]
        parts += [f"- intrude bed preparation (seed: wall s, steps, particle-steps/s; {res['w_threads']} thread(s)): " + "; ".join(
            f"{b['seed']}: " + ("cached" if b["bed_cached"] else
                                f"{b['bed_wall_time_s']:.1f} s, {b['bed_steps']}, {b['bed_particle_steps_per_second']:.3g}")
            for b in bed)]
        rej = [(r, x) for r in res["tput"] for x in r.get("rejected", [])]
        parts += [f"- timing runs repeated because other processes used > {args.disturbed} cores meanwhile: "
                  + ("none" if not rej else "; ".join(
                      f"{r['code']} {r['cores']} core(s): {x['wall_time_s']:.2f} s at {x['other_cpu_cores']:.2f} cores"
                      for r, x in rej))]
        tb = [r for r in res["tput"] if r["code"] == "intrude"]
        parts += [f"- intrude timing reruns loaded the cached bed: "
                  f"{'yes' if all(r['bed_cached'] for r in tb) else 'NO'} ({sum(bool(r['bed_cached']) for r in tb)}/{len(tb)})"]
        lg = [x["liggghts"] for x in res["w"]] + [r for r in res["tput"] if r["code"] == "LIGGGHTS"]
        warns = sorted(set(wv for r in lg for wv in r["warnings"]))
        parts += [f"- LIGGGHTS lost atoms (all runs): {sorted(set(r['lost_atoms'] for r in lg))}; max rod "
                  f"position error {max(r['rod_position_error_m'] or 0 for r in lg):.2g} m"]
        parts += ["- LIGGGHTS warnings: " + ("none" if not warns else "; ".join(f"`{x}`" for x in warns))]
        parts += [""]
    return "\n".join(parts)


def print_tables(results):
    for res in results:
        tables, speed, med, wnote = case_tables(res)
        print(f"\n===== case {res['case']}")
        for title, t in tables:
            print(f"\n{title}\n{t}")
        for s in speed:
            print(s)
        print(f"W of the timing runs (J): {wnote}")


def write_atomic(path, text):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.tmp.{os.getpid()}")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


# --------------------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=3, help="K bed seeds 1..K for the W comparison (3)")
    ap.add_argument("--repeats", type=int, default=3, help="R timing rounds (3)")
    ap.add_argument("--large", action="store_true", help="also the 25 x 25 cm case (K = 1, R = 1)")
    ap.add_argument("--only-large", action="store_true", help="only the 25 x 25 cm case")
    ap.add_argument("--cases", help="comma-separated cases to run instead (quick, large, fine); "
                                    "large and fine with K = 1, R = --repeats")
    ap.add_argument("--tag", default="", help="report name suffix: bench/results/DATE-vs-liggghts-TAG.md")
    ap.add_argument("--out", type=Path, default=Path("/tmp/intrude-vs-liggghts"),
                    help="work directory for the runs and the bed cache (/tmp/intrude-vs-liggghts)")
    ap.add_argument("--intrude", default="/tmp/intrude-bench/intrude", help="intrude binary")
    ap.add_argument("--results", type=Path, default=REPO / "bench" / "results",
                    help="where the Markdown report goes (bench/results)")
    ap.add_argument("--bin", type=float, default=0.005, help="depth bin of the force table, m (0.005)")
    ap.add_argument("--no-save", action="store_true", help="print only, write no report")
    ap.add_argument("--from-json", type=Path, metavar="OUT/side_by_side.json",
                    help="run nothing: re-render the report of an earlier run from its raw numbers")
    ap.add_argument("--notes", type=Path, help="Markdown file whose text goes into the report as Notes")
    ap.add_argument("--w-threads", type=int, default=1,
                    help="intrude threads of the W runs that prepare the beds (1: W does not depend "
                         "on it, and one thread does not collapse when another program wants a core)")
    ap.add_argument("--quiet-threshold", type=float, default=0.25,
                    help="before each run wait until other processes use < this many cores (0.25)")
    ap.add_argument("--quiet-max-wait", type=float, default=60.0,
                    help="longest wait for a quiet machine before a run, s (60)")
    ap.add_argument("--pin", type=int, default=0,
                    help="CPU for every 1-core run of both codes (0; -1: not pinned)")
    ap.add_argument("--nice", type=int, default=-10,
                    help="nice increment of the runs (-10 as root: the timed codes get the cores "
                         "ahead of other normal-priority processes; 0 = as is)")
    ap.add_argument("--disturbed", type=float, default=0.15,
                    help="a timing run during which other processes used more cores than this is "
                         "repeated (0.15)")
    ap.add_argument("--retries", type=int, default=2, help="repeats of a disturbed timing run (2)")
    args = ap.parse_args(argv)
    QUIET.update(threshold=args.quiet_threshold, max_wait=args.quiet_max_wait, nice=args.nice,
                 pin=args.pin)
    if args.from_json:
        d = json.loads(args.from_json.read_text())
        meta, results = d["meta"], d["results"]
        st = meta.get("settings", {})
        QUIET.update({k: st[k] for k in ("threshold", "max_wait", "nice", "pin") if k in st})
        args.disturbed, args.retries = st.get("disturbed", args.disturbed), st.get("retries", args.retries)
        meta["rendered_from"] = str(args.from_json)
        if args.notes:
            meta["notes"] = args.notes.read_text()
        print_tables(results)
        if not args.no_save:
            path = args.results / f"{meta['date']}-vs-liggghts{'-' + args.tag if args.tag else ''}.md"
            write_atomic(path, report(args, results, meta) + "\n")
            print(f"wrote {path}")
        return 0
    args.out = args.out.resolve()
    args.intrude = str(Path(args.intrude).resolve())

    ensure_packages()
    if not Path(args.intrude).exists():
        raise SystemExit(f"no intrude binary at {args.intrude}")
    t_start = time.perf_counter()
    meta = dict(date=dt.date.today().isoformat(), cpu=cpu_model(), uptime_before=uptime(),
                commit=sh(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"]),
                intrude_version=sh([args.intrude, "--version"]) or "?",
                command=shlex.join([sys.executable, str(Path(sys.argv[0]))] + (argv or sys.argv[1:])))
    print(f"{meta['date']}  {meta['cpu']}\nload: {meta['uptime_before']}\ncommit {meta['commit']}", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)

    results = []
    if args.cases:
        for case in args.cases.split(","):
            if case not in CASES:
                raise SystemExit(f"--cases: unknown case '{case}' (allowed: {', '.join(CASES)})")
            seeds = list(range(1, args.seeds + 1)) if case == "quick" else [1]
            results.append(run_case(args, case, seeds, args.repeats))
    else:
        if not args.only_large:
            results.append(run_case(args, "quick", list(range(1, args.seeds + 1)), args.repeats))
        if args.large or args.only_large:
            results.append(run_case(args, "large", [1], 1))

    meta["uptime_after"] = uptime()
    meta["elapsed_s"] = time.perf_counter() - t_start
    meta["quiet_wait_s"] = QUIET["waited"]
    meta["settings"] = dict(threshold=QUIET["threshold"], max_wait=QUIET["max_wait"], nice=QUIET["nice"], pin=QUIET["pin"],
                            disturbed=args.disturbed, retries=args.retries)
    if args.notes:
        meta["notes"] = args.notes.read_text()
    lg = [r for res in results for r in [x["liggghts"] for x in res["w"]] + res["tput"] if r["code"] == "LIGGGHTS"]
    meta["liggghts_version"] = next((r["version"] for r in lg if r.get("version")), "unknown")
    lig.save_json(args.out / "side_by_side.json", dict(meta=meta, results=results))

    print_tables(results)
    print(f"\nload after: {meta['uptime_after']}; total {meta['elapsed_s'] / 60:.1f} min")
    if not args.no_save:
        path = args.results / f"{meta['date']}-vs-liggghts{'-' + args.tag if args.tag else ''}.md"
        write_atomic(path, report(args, results, meta) + "\n")
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
