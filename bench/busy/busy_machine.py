#!/usr/bin/python3
"""Throughput of an intrusion on a busy machine: beside one CPU-bound competitor of equal
priority (a second `intrude run` on 1 thread, as a user running two studies at once), and on the
quiet machine, for 1 and 2 threads (and 2 threads with run.adapt_threads = false, the team size
held fixed).

Each repetition runs every variant once, in the same order, so that drifts of the machine's
speed fall on all of them alike; the report gives the median over repetitions of the
intrusion's particle-steps per second (summary.json, the stepping only: bed loading and output
writing are left out) and the ratios. The competitor runs in a loop of its own fresh output
directories for the whole time of a busy measurement; it is started first and given a second to
load its bed. By default it runs in a session of its own, as a study started from a second
terminal does (with the kernel's autogroups on, the two sessions then get half the machine each);
--same-session puts it in the measured run's group. The bed of CONFIG must be cached (run CONFIG once first): the competitors and the
measured runs only load it.

Usage (from the repository root):
  bench/busy/busy_machine.py --config examples/quick.toml [--reps 5] [--bin B] [--csv OUT.csv]
      [--set KEY=VALUE ...] [--variants quiet-1,quiet-2,busy-1,busy-2,busy-2-fixed]
"""
import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

VARIANTS = {
    # name: (threads, busy, extra keys)
    "quiet-2": (2, False, []),
    "quiet-1": (1, False, []),
    "busy-2": (2, True, []),
    "busy-1": (1, True, []),
    "busy-2-fixed": (2, True, ["run.adapt_threads=false"]),
    "quiet-2-fixed": (2, False, ["run.adapt_threads=false"]),
}


def run_once(binary, config, sets, threads, extra, out):
    cmd = [binary, "run", config, "--out", out, "--quiet", "--set", f"run.threads={threads}",
           "--set", "output.snapshots=false", "--set", "run.checkpoint_interval=0"]
    for s in sets + extra:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    return s["intrusion"]["particle_steps_per_second"] if "intrusion" in s else s[
        "particle_steps_per_second"]


class Competitor:
    """`intrude run CONFIG` on 1 thread, over and over, until stopped."""

    def __init__(self, binary, config, sets, work, own_session):
        script = (
            'i=0; while :; do i=$((i+1)); d="$0/comp-$i"; "$1" run "$2" --out "$d" --quiet '
            '--set run.threads=1 --set output.snapshots=false --set run.checkpoint_interval=0 '
            + " ".join(f"--set '{s}'" for s in sets) + ' >/dev/null || exit 1; rm -rf "$d"; done')
        self.proc = subprocess.Popen(["sh", "-c", script, work, binary, config],
                                     start_new_session=own_session)
        self.own_session = own_session
        time.sleep(1.0)
        if self.proc.poll() is not None:
            sys.exit("the competitor did not start (is the bed of the config cached?)")

    def stop(self):
        if self.own_session:
            os.killpg(self.proc.pid, signal.SIGKILL)
        else:  # the loop, then the run it started
            subprocess.run(["pkill", "-KILL", "-P", str(self.proc.pid)])
            self.proc.kill()
        self.proc.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/apps/intrude/intrude")
    ap.add_argument("--config", default="examples/quick.toml")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--variants", default="quiet-2,quiet-1,busy-2,busy-1,busy-2-fixed")
    ap.add_argument("--csv", help="append one row per run to this file")
    ap.add_argument("--same-session", action="store_true",
                    help="run the competitor in this session: with the kernel's autogroups "
                    "(/proc/sys/kernel/sched_autogroup_enabled) it then shares one scheduling "
                    "group with the measured run (3 threads on 2 cores) instead of getting half "
                    "the machine as a second terminal's process does")
    a = ap.parse_args()
    names = a.variants.split(",")
    for n in names:
        if n not in VARIANTS:
            sys.exit(f"--variants: unknown variant '{n}' (allowed: {', '.join(VARIANTS)})")
    work = tempfile.mkdtemp(prefix="intrude-busy-")
    rates = {n: [] for n in names}
    rows = []
    try:
        for rep in range(a.reps):
            for n in names:
                threads, busy, extra = VARIANTS[n]
                comp = (Competitor(a.bin, a.config, a.sets, work, not a.same_session)
                        if busy else None)
                try:
                    out = os.path.join(work, f"{n}-{rep}")
                    r = run_once(a.bin, a.config, a.sets, threads, extra, out)
                finally:
                    if comp:
                        comp.stop()
                shutil.rmtree(out, ignore_errors=True)
                rates[n].append(r)
                rows.append((rep, n, r))
                print(f"rep {rep} {n:14s} {r:.4g} particle-steps/s", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if a.csv:
        new = not os.path.exists(a.csv)
        with open(a.csv, "a") as f:
            if new:
                f.write("config,sets,rep,variant,particle_steps_per_second\n")
            for rep, n, r in rows:
                f.write(f"{a.config},{' '.join(a.sets)},{rep},{n},{r:.6g}\n")
    med = {n: statistics.median(v) for n, v in rates.items()}
    print(f"\nmedians over {a.reps} repetitions ({a.config}):")
    for n in names:
        print(f"  {n:14s} {med[n]:.4g} particle-steps/s  (min {min(rates[n]):.4g}, "
              f"max {max(rates[n]):.4g})")
    for busy, quiet in (("busy-2", "quiet-2"), ("busy-1", "quiet-1"), ("busy-2-fixed", "quiet-2")):
        if busy in med and quiet in med:
            print(f"  {busy} / {quiet} = {med[busy] / med[quiet]:.3f}")
    for x, y in (("busy-2", "busy-1"), ("busy-2-fixed", "busy-1")):
        if x in med and y in med:
            print(f"  {x} / {y} = {med[x] / med[y]:.3f}")


if __name__ == "__main__":
    main()
