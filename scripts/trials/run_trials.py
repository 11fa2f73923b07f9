#!/usr/bin/python3
"""Trials of intrude as a careful and an unlucky user would meet it: mutated configs and
command lines, damaged files, kills at random moments, concurrent runs, extreme values.

  scripts/trials/run_trials.py --bin build/apps/intrude/intrude --out /tmp/trials \
      [--kinds configs,files,kills,concurrent,extremes] [--seed 1] [--bed-cache DIR]

Every trial is generated from the seed; each outcome is classified (rejected with a clear
message, accepted with the reference result, detected and rebuilt, resumed bit-identical,
refused, ... or a failure: crash, hang, silent wrong result, unclear message, files left
behind). Writes OUT/results.json (every trial) and OUT/report.md (counts and failures with
their reproducers). The harness renices itself to 19: every run it starts inherits that.
Two small beds are used: the quick bed of examples/quick.toml (copied from --bed-cache, or
prepared once) and a tiny bed (281 grains) that the trials prepare again and again.
"""

import argparse
import json
import os
import random
import shutil
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import lib  # noqa: E402
import configs  # noqa: E402
import damage  # noqa: E402
import dynamics  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
KINDS = ["configs", "files", "kills", "concurrent", "extremes"]


class Context:
    def __init__(self, args):
        self.out = Path(args.out).resolve()
        self.repo = REPO
        self.seed = args.seed
        self.runner = lib.Runner(Path(args.bin).resolve(), self.out / "env")
        self.ref_bin = args.ref_bin
        self.quick_cache = self.out / "cache-quick"
        self.tiny_cache = self.out / "cache-tiny"
        self.work = self.out / "work"
        self.trials = []
        self.parts = [p for p in args.parts.split(",") if p]
        self._n = 0

    def rng(self, kind):
        return random.Random(f"{self.seed}-{kind}")

    def new_dir(self, stem):
        """A fresh, empty, unique directory under work/ (not created)."""
        self._n += 1
        d = self.work / f"{self._n:04d}-{stem}"
        if d.exists():
            shutil.rmtree(d)
        return d

    # The quick case of examples/quick.toml, 5 mm deep, 1 thread, on a cache of its own.
    def quick_doc(self, cache=None, depth=0.005, snapshots=False):
        return {
            "particles": {"diameter": 0.006},
            "container": {"size": [0.12, 0.10], "fill_height": 0.08},
            "intruders": {"shape": "square", "gap_over_d": 3, "depth": depth},
            "bed": {"seed": 1, "cache_dir": str(cache or self.quick_cache)},
            "run": {"threads": 1},
            "output": {"snapshots": snapshots},
        }

    # 281 grains of 6 mm in 42 x 42 mm, filled to 30 mm: a bed in ~10 s.
    def tiny_doc(self, cache=None, depth=0.004):
        return {
            "particles": {"diameter": 0.006},
            "container": {"size": [0.042, 0.042], "fill_height": 0.03},
            "intruders": {"shape": "square", "gap_over_d": 2, "length": 0.024, "depth": depth},
            "bed": {"seed": 1, "cache_dir": str(cache or self.tiny_cache)},
            "run": {"threads": 1},
            "output": {"snapshots": False},
        }

    def write_doc(self, d, doc, name="config.toml"):
        Path(d).mkdir(parents=True, exist_ok=True)
        p = Path(d) / name
        p.write_text(lib.toml_text(doc))
        return p

    def add(self, trial):
        self.trials.append(trial)
        mark = "FAIL" if trial.failed else "ok"
        print(f"[{trial.kind}] {len(self.trials):4d} {mark:4s} {trial.outcome:18s} {trial.name}"
              + (f"  -- {trial.detail[:200]}" if trial.failed else ""), flush=True)
        if len(self.trials) % 25 == 0:
            self.save()

    def save(self):
        (self.out / "results.json").write_text(
            json.dumps([t.as_dict() for t in self.trials], indent=1) + "\n")


def prepare(ctx, args):
    """The private caches and the reference results every trial is judged against."""
    ctx.out.mkdir(parents=True, exist_ok=True)
    ctx.work.mkdir(parents=True, exist_ok=True)
    ctx.quick_cache.mkdir(exist_ok=True)
    if args.bed_cache:
        for f in Path(args.bed_cache).glob("*"):
            if f.suffix in (".bed", ".json") and not (ctx.quick_cache / f.name).exists():
                shutil.copy2(f, ctx.quick_cache / f.name)
    refs = {}
    for name, doc, snaps in (("quick", ctx.quick_doc(snapshots=True), True),
                             ("tiny", ctx.tiny_doc(), False)):
        d = ctx.out / "ref" / name
        cfg = ctx.write_doc(ctx.out / "ref", doc, f"{name}.toml")
        if not (d / "summary.json").exists():
            p = ctx.runner.run(["run", cfg, "--out", d, "--quiet"], timeout=3600)
            if p.rc != 0:
                sys.exit(f"reference run {name} failed: {p.stderr}")
        refs[name] = {"dir": d, "force": (d / "force.csv").read_bytes(),
                      "work": lib.summary_work(d), "config": cfg}
    if ctx.ref_bin:  # the reference itself against another binary (the base commit's)
        other = lib.Runner(Path(ctx.ref_bin).resolve(), ctx.out / "env")
        d = ctx.out / "ref" / "quick-ref-bin"
        if not (d / "force.csv").exists():
            other.run(["run", refs["quick"]["config"], "--out", d, "--quiet"], timeout=3600)
        same = lib.read_bytes(d / "force.csv") == refs["quick"]["force"]
        print(f"reference quick force.csv {'identical to' if same else 'DIFFERS from'} "
              f"the one of {ctx.ref_bin}", flush=True)
        refs["ref_bin_identical"] = same
    ctx.refs = refs
    print(f"references: quick W = {refs['quick']['work']} J, tiny W = {refs['tiny']['work']} J",
          flush=True)


def report(ctx, args, started):
    by_kind = defaultdict(Counter)
    for t in ctx.trials:
        by_kind[t.kind][t.outcome] += 1
    fails = [t for t in ctx.trials if t.failed]
    lines = ["# Trials of intrude", "",
             f"Command: `scripts/trials/run_trials.py --bin {args.bin} --out {args.out} "
             f"--kinds {args.kinds} --seed {args.seed}`", "",
             f"{len(ctx.trials)} trials, {len(fails)} failed; "
             f"wall time {(time.time() - started) / 60:.0f} min (nice 19, shared machine).", "",
             f"Reference (quick.toml, 5 mm deep, 1 thread): W = {ctx.refs['quick']['work']} J; "
             f"tiny bed: W = {ctx.refs['tiny']['work']} J.", "",
             "| kind | trials | failed | outcomes |", "| --- | --- | --- | --- |"]
    for kind in KINDS:
        if kind not in by_kind:
            continue
        c = by_kind[kind]
        nf = sum(1 for t in ctx.trials if t.kind == kind and t.failed)
        outs = ", ".join(f"{k} {v}" for k, v in sorted(c.items(), key=lambda x: -x[1]))
        lines.append(f"| {kind} | {sum(c.values())} | {nf} | {outs} |")
    lines += ["", "## Failures", ""]
    if not fails:
        lines.append("None.")
    for t in fails:
        lines += [f"- **{t.kind} / {t.name}**: {t.outcome}: {t.detail}",
                  f"  reproducer: `{t.reproducer}`" if t.reproducer else ""]
    (ctx.out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", required=True, help="the intrude binary")
    ap.add_argument("--out", required=True, help="directory of the trials (made)")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--parts", default="",
                    help="files only: some parts (" + ", ".join(damage.PARTS) +
                    "); the other trials of an earlier invocation on --out are kept")
    ap.add_argument("--bed-cache", default="/work/bedcache-new" if Path(
        "/work/bedcache-new").is_dir() else "",
                    help="a cache holding the quick bed, copied (never written)")
    ap.add_argument("--ref-bin", default="", help="another binary the reference is checked on")
    args = ap.parse_args()
    os.nice(19 - os.nice(0))
    started = time.time()
    ctx = Context(args)
    prepare(ctx, args)
    # Trials of other kinds from an earlier invocation on the same --out stay in the report.
    old = ctx.out / "results.json"
    if old.exists():
        for d in json.loads(old.read_text()):
            rerun = tuple(x for p in ctx.parts for x in damage.PARTS[p])
            if d["kind"] not in args.kinds.split(",") or (
                    rerun and d["kind"] == "files" and not d["name"].startswith(rerun)):
                t = lib.Trial(d["kind"], d["name"], d["reproducer"])
                ctx.trials.append(t.set(d["outcome"], d["failed"], d["detail"]))
    kinds = args.kinds.split(",")
    for k in kinds:
        if k not in KINDS:
            sys.exit(f"unknown kind {k!r}: one of {', '.join(KINDS)}")
    runs = {"configs": configs.config_trials, "extremes": configs.extreme_trials,
            "files": damage.file_trials, "kills": dynamics.kill_trials,
            "concurrent": dynamics.concurrent_trials}
    for k in KINDS:
        if k in kinds:
            runs[k](ctx)
            ctx.save()
    ctx.save()
    report(ctx, args, started)
    return 1 if any(t.failed for t in ctx.trials) else 0


if __name__ == "__main__":
    sys.exit(main())
