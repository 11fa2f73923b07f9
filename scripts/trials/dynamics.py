"""Kills with -9 at random moments (then the same command again: a bit-identical result, no
process left behind) and concurrent runs (one runs, the others wait or refuse; no mixed
files)."""

import shutil
import time
from pathlib import Path

import lib
from configs import judge, scene_base, scene_text
from damage import make_sweep, sweep_rows, sweep_template
from lib import Trial


def leftovers(d):
    time.sleep(0.5)
    return lib.processes_mentioning(str(d))


def kill_after(ctx, args, delay, watch=None):
    """Starts intrude, kills its process (not its group: children must go by themselves)
    with -9 after `delay` s or as soon as `watch()` is true; returns whether it was killed
    while still running."""
    p, cmd = ctx.runner.start(args)
    t0 = time.monotonic()
    while time.monotonic() - t0 < delay:
        if p.poll() is not None:
            return False
        if watch is not None and watch():
            break
        time.sleep(0.01)
    alive = p.poll() is None
    p.kill()
    p.communicate()
    return alive


def kill_trials(ctx):
    rng = ctx.rng("kills")
    quick_ref = ctx.refs["quick"]["force"]
    tiny_ref = ctx.refs["tiny"]["force"]
    # The moments of the kills: a random fraction of the wall time of an uninterrupted run of
    # the same kind on this machine (measured once here), so that a kill lands while it runs.
    plans = ([("bed preparation", "tiny", 0.3)] * 6 + [("intrusion", "quick", 0.5)] * 8 +
             [("checkpoint writing", "quick", 0.02)] * 4 +
             [("twice (bed, then intrusion)", "tiny2", 0.3)] * 2 + [("sweep", "sweep", 0.3)] * 5)
    span = {}
    for what, base, interval in plans:
        killed = False
        for attempt in range(4):  # again, earlier, when the run ended before the kill
            d = ctx.new_dir("kill")
            if base not in span:
                span[base] = calibrate(ctx, d.with_name(d.name + "-calibration"), base)
            delay = rng.uniform(0.05, 0.9 if attempt == 0 else 0.5) * span[base]
            if base == "sweep":
                killed = sweep_kill(ctx, d, delay, rng, last=attempt == 3)
            else:
                killed = run_kill(ctx, d, what, base, interval, delay, rng, tiny_ref, quick_ref,
                                  last=attempt == 3)
            if killed:
                break


def kill_doc(ctx, d, base, interval):
    cache = d / "cache" if base.startswith("tiny") else ctx.quick_cache
    doc = ctx.tiny_doc(cache=cache) if base.startswith("tiny") else ctx.quick_doc()
    doc["run"]["checkpoint_interval"] = interval
    return ctx.write_doc(d, doc)


def calibrate(ctx, d, base):
    if base == "sweep":
        (d / "cache").mkdir(parents=True)
        args = ["sweep", make_sweep(ctx, d, d / "cache"), "--out", d / "out", "--quiet"]
    else:
        args = ["run", kill_doc(ctx, d, base, 0.3), "--out", d / "out", "--quiet"]
    p = ctx.runner.run(args, timeout=900)
    print(f"kills: an uninterrupted {base} run takes {p.seconds:.1f} s here", flush=True)
    return max(p.seconds, 1.0)


def run_kill(ctx, d, what, base, interval, delay, rng, tiny_ref, quick_ref, last):
    cfg = kill_doc(ctx, d, base, interval)
    args = ["run", cfg, "--out", d / "out", "--quiet"]
    kills = 2 if base == "tiny2" else 1
    killed = 0
    for k in range(kills):
        if kill_after(ctx, args, delay if k == 0 else rng.uniform(0.1, 0.5) * delay):
            killed += 1
    if not killed and not last:
        return False
    left = leftovers(d)
    p = ctx.runner.run(args, timeout=900)
    t = Trial("kills", f"kill -9 during {what} after {delay:.2f} s" +
              (f" (x{killed})" if killed > 1 else ""),
              f"(kill -9 after {delay:.2f} s) " + lib.cmd_text(p.cmd))
    judge(ctx, t, p, d / "out", expect="same",
          ref=tiny_ref if base.startswith("tiny") else quick_ref)
    if not t.failed:
        if left:
            t.set("leftover-process", True, f"processes {left} after the kill")
        else:
            resumed = "resum" in p.stderr
            t.set(("resumed-identical" if resumed else "rerun-identical") if killed
                  else "finished-before-kill", False, p.last_stderr())
    ctx.add(t)
    return bool(killed)


def sweep_kill(ctx, d, delay, rng, last=True):
    tpl = sweep_template(ctx)
    ref = sweep_rows(tpl / "out")
    cache = d / "cache"
    cache.mkdir(parents=True)
    # A fresh cache: the sweep prepares its bed (some kills land there), then runs the cases.
    sw = make_sweep(ctx, d, cache)
    args = ["sweep", sw, "--out", d / "out", "--quiet"]
    killed = kill_after(ctx, args, delay)
    if not killed and not last:
        return False
    left = leftovers(d)
    for pid in left:
        lib.kill_group(pid)
    p = ctx.runner.run(args, timeout=900)
    t = Trial("kills", f"kill -9 of a sweep after {delay:.2f} s",
              f"(kill -9 after {delay:.2f} s) " + lib.cmd_text(p.cmd))
    if p.timed_out or p.sig or p.rc != 0:
        judge(ctx, t, p, d / "out", result=None)
        if not t.failed:
            t.set(f"exit-{p.rc}", True, p.last_stderr())
    elif left:
        t.set("leftover-process", True, f"processes {left} left after the kill")
    elif lib.tmp_leftovers(d / "out"):
        t.set("leftovers", True, str(lib.tmp_leftovers(d / "out")))
    elif sweep_rows(d / "out") != ref:
        t.set("silent-wrong", True, "sweep.csv differs from an uninterrupted sweep")
    else:
        t.set("resumed-identical" if killed else "finished-before-kill", False, "")
    ctx.add(t)
    return killed


def start_all(ctx, arglists, stagger=0.0):
    procs = []
    for a in arglists:
        procs.append((time.monotonic(),) + ctx.runner.start(a))
        if stagger:
            time.sleep(stagger)
    return [ctx.runner.finish(p, cmd, 900, t0) for t0, p, cmd in procs]


def concurrent_trials(ctx):
    rng = ctx.rng("concurrent")
    quick_ref = ctx.refs["quick"]["force"]
    tiny_ref = ctx.refs["tiny"]["force"]
    # A second config, for two configs on one directory: gap 3 d -> 4 d on the tiny bed.
    alt = ctx.tiny_doc()
    alt["intruders"]["gap_over_d"] = 3
    altd = ctx.work / "ref-alt"
    cfg_alt = ctx.write_doc(altd, alt)
    if not (altd / "out" / "force.csv").exists():
        ctx.runner.run(["run", cfg_alt, "--out", altd / "out", "--quiet"], timeout=600)
    alt_ref = lib.read_bytes(altd / "out" / "force.csv")
    plans = ([("same --out, same config", 2, "same")] * 4 +
             [("same --out, quick config", 2, "quick")] * 1 +
             [("same --out, two configs", 2, "two")] * 4 +
             [("three runs, same --out", 3, "same")] * 2 +
             [("same uncached bed, two --out", 2, "bed")] * 4 +
             [("same sweep directory", 2, "sweep")] * 3 +
             [("simulate, same --out", 2, "simulate")] * 3)
    for what, n, mode in plans:
        d = ctx.new_dir("conc")
        stagger = rng.choice([0.0, 0.02, 0.05])  # within the second a tiny run lasts
        if mode == "sweep":
            concurrent_sweep(ctx, d, stagger, what)
            continue
        if mode == "simulate":
            d.mkdir(parents=True)
            scene = d / "scene.toml"
            doc = scene_base(ctx)
            doc["simulation"]["duration"] = 3e-2  # long enough to overlap
            doc["simulation"]["output_interval"] = 1e-5
            scene.write_text(scene_text(doc))
            res = start_all(ctx, [["simulate", scene, "--out", d / "out"]] * n, stagger)
            judge_one_ran(ctx, Trial("concurrent", f"{what} (stagger {stagger} s)",
                                     lib.cmd_text(res[0].cmd) + " & (twice)"),
                          res, d / "out", None, "trajectory.csv")
            continue
        if mode == "bed":
            cache = d / "cache"
            cfg = ctx.write_doc(d, ctx.tiny_doc(cache=cache))
            res = start_all(ctx, [["run", cfg, "--out", d / f"out{i}"] for i in range(n)],
                            stagger)
            t = Trial("concurrent", f"{what} (stagger {stagger} s)",
                      lib.cmd_text(res[0].cmd) + " & (with out1)")
            bad = [r for r in res if r.rc != 0 or r.sig or r.timed_out]
            same = all(lib.read_bytes(d / f"out{i}" / "force.csv") == tiny_ref for i in range(n))
            prepared = sum("prepared in" in r.stdout for r in res)
            if bad:
                judge(ctx, t, bad[0], d / "out0", result=None)
                if not t.failed:
                    t.set(f"exit-{bad[0].rc}", True, bad[0].last_stderr())
            elif not same:
                t.set("silent-wrong", True, "a force.csv differs from the reference")
            elif prepared != 1:
                t.set("bed-prepared-twice", True, f"{prepared} runs prepared the bed")
            else:
                waited = any("waiting for the bed" in r.stderr for r in res)
                t.set("one-prepared-other-" + ("waited" if waited else "loaded"), False, "")
            ctx.add(t)
            continue
        cfgs = []
        for i in range(n):
            if mode == "two" and i == 1:
                cfgs.append((cfg_alt, alt_ref))
            elif mode == "quick":
                cfgs.append((ctx.write_doc(d, ctx.quick_doc(), f"c{i}.toml"), quick_ref))
            else:
                cfgs.append((ctx.write_doc(d, ctx.tiny_doc(), f"c{i}.toml"), tiny_ref))
        res = start_all(ctx, [["run", c, "--out", d / "out", "--quiet"] for c, _ in cfgs], stagger)
        t = Trial("concurrent", f"{what} (stagger {stagger} s)",
                  " & ".join(lib.cmd_text(r.cmd) for r in res))
        judge_one_ran(ctx, t, res, d / "out", [r for _, r in cfgs], "force.csv")


def judge_one_ran(ctx, t, res, out, refs, result):
    """One run ended with its result (or several, one after the other), the others refused
    with exit 2 and a message naming the directory; the files are those of one run."""
    for r in res:
        if r.timed_out or r.sig:
            judge(ctx, t, r, out, result=None)
            ctx.add(t)
            return
    ok = [i for i, r in enumerate(res) if r.rc == 0]
    refused = [i for i, r in enumerate(res) if r.rc == 2 and str(out) in r.stderr]
    other = [i for i in range(len(res)) if i not in ok and i not in refused]
    left = lib.tmp_leftovers(out)
    data = lib.read_bytes(out / result)
    if other:
        t.set("unexpected-exit", True, "; ".join(
            f"exit {res[i].rc}: {res[i].last_stderr()}" for i in other))
    elif not ok:
        t.set("none-ran", True, res[0].last_stderr())
    elif left:
        t.set("leftovers", True, str(left))
    elif refs is not None and data != refs[ok[-1]]:
        t.set("mixed-or-wrong", True, f"{result} is not that of the run that finished last")
    elif refs is None and (data is None or lib.nonfinite_in_csv(out / result)):
        t.set("mixed-or-wrong", True, f"{result} missing or not finite")
    elif len(ok) == len(res):
        t.set("all-ran" if refs is not None else "no-lock", refs is None,
              "every run wrote the same directory" + (
                  "" if refs is not None else " at the same time: no lock"))
    else:
        t.set("one-ran-others-refused", False, res[refused[0]].last_stderr())
    ctx.add(t)


def concurrent_sweep(ctx, d, stagger, what):
    tpl = sweep_template(ctx)
    ref = sweep_rows(tpl / "out")
    sw = make_sweep(ctx, d, ctx.tiny_cache)
    res = start_all(ctx, [["sweep", sw, "--out", d / "out", "--quiet"]] * 2, stagger)
    t = Trial("concurrent", f"{what} (stagger {stagger} s)", lib.cmd_text(res[0].cmd) + " & (twice)")
    for r in res:
        if r.timed_out or r.sig:
            judge(ctx, t, r, d / "out", result=None)
            ctx.add(t)
            return
    ok = [r for r in res if r.rc == 0]
    refused = [r for r in res if r.rc == 2]
    if not ok or len(ok) + len(refused) != len(res):
        t.set("unexpected-exit", True, "; ".join(f"exit {r.rc}: {r.last_stderr()}" for r in res))
    elif sweep_rows(d / "out") != ref:
        t.set("mixed-or-wrong", True, "sweep.csv differs")
    elif refused:
        t.set("one-ran-others-refused", False, refused[0].last_stderr())
    else:
        t.set("all-ran", False, "both ended with the same sweep.csv")
    ctx.add(t)
