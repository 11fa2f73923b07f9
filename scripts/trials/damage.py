"""Damaged files: cached beds, bed .partial files, intrusion and body checkpoints, snapshots,
summaries of sweep cases, meshes and motion tables. Each must be detected (named, set aside,
rebuilt or rerun) or be harmless: the run ends with the reference result either way."""

import shutil
import struct
import time
from pathlib import Path

import lib
from configs import base_body, body_doc, judge
from lib import Trial

RAW = ["flip", "flip", "truncate", "truncate-trailer", "empty", "garbage", "garbage-same-size",
       "zero-block", "append", "swap-halves"]
FORGED = ["forge-nan", "forge-nan", "forge-ones"]


def judge_damaged(ctx, t, p, out, ref, damaged_path, result="force.csv", set_aside_dir=None):
    """Exit 0 with the reference result; 'detected' if the damaged file was named."""
    judge(ctx, t, p, out, expect="same", ref=ref, result=result)
    if t.failed:
        return t
    named = str(damaged_path) in p.stderr or Path(damaged_path).name in p.stderr
    aside = list(Path(set_aside_dir or Path(damaged_path).parent).glob(
        Path(damaged_path).name + ".bad-*"))
    if named:
        t.set("detected" + ("+set-aside" if aside else ""), False, p.last_stderr())
    else:
        t.set("harmless", False, "")
    return t


def wait_for(path_glob, proc, timeout):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if list(path_glob()):
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def killed_template(ctx, name, args, find, timeout=600):
    """Starts a run and kills it with -9 as soon as `find()` lists a file: a half-done state
    to damage. Returns True on success."""
    for _ in range(3):
        p, cmd = ctx.runner.start(args)
        ok = wait_for(find, p, timeout)
        time.sleep(0.1)
        lib.kill_group(p.pid)
        p.communicate()
        if ok and list(find()):
            return True
    print(f"files: could not catch a {name} (the run ended first)", flush=True)
    return False


# The parts of the file trials, by the first words of their trials' names.
PARTS = {"beds": ("cached bed", "bed metadata"), "partial": ("bed .partial",),
         "checkpoint": ("intrusion checkpoint",), "bodies": ("body checkpoint",),
         "snapshots": ("snapshot",), "sweep": ("sweep case",), "meshes": ("mesh",),
         "tables": ("motion table",)}


def file_trials(ctx):
    parts = ctx.parts or list(PARTS)
    if parts != list(PARTS):
        for part in parts:  # only these: the other parts' seeds stay as in a whole run
            {"snapshots": snap_trials, "sweep": sweep_summary_trials, "meshes": mesh_trials,
             "tables": table_trials}[part](ctx, ctx.rng(f"files-{part}"))
        return
    rng = ctx.rng("files")
    tiny_ref = ctx.refs["tiny"]["force"]
    quick_ref = ctx.refs["quick"]["force"]
    n0 = len(ctx.trials)

    # 1. the tiny cached bed and its metadata
    bed = next(ctx.tiny_cache.glob("*.bed"))
    for how in RAW + FORGED + ["forge-nan", "forge-ones"]:
        d = ctx.new_dir("bed")
        cache = d / "cache"
        shutil.copytree(ctx.tiny_cache, cache)
        target = cache / bed.name
        desc = lib.damage_file(target, how, rng)
        cfg = ctx.write_doc(d, ctx.tiny_doc(cache=cache))
        p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
        t = Trial("files", f"cached bed: {desc}", f"(damage {target}) " + lib.cmd_text(p.cmd))
        ctx.add(judge_damaged(ctx, t, p, d / "out", tiny_ref, target))
    meta = bed.with_suffix(".json")
    text = meta.read_text()
    metas = [("particles = 5", text.replace('"particles": 281', '"particles": 5')),
             ("invalid JSON", text[: len(text) // 2]), ("empty", ""), ("null", "null"),
             ("format 2", text.replace('"format": 3', '"format": 2')),
             ("other seed", text.replace('"seed": 1', '"seed": 2')),
             ("deleted", None)]
    for name, new in metas:
        d = ctx.new_dir("meta")
        cache = d / "cache"
        shutil.copytree(ctx.tiny_cache, cache)
        target = cache / meta.name
        if new is None:
            target.unlink()
        else:
            target.write_text(new)
        cfg = ctx.write_doc(d, ctx.tiny_doc(cache=cache))
        p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
        t = Trial("files", f"bed metadata: {name}", f"(edit {target}) " + lib.cmd_text(p.cmd))
        ctx.add(judge_damaged(ctx, t, p, d / "out", tiny_ref, target))

    # 2. a bed .partial of a killed preparation
    tpl = ctx.work / "tpl-partial"
    if tpl.exists():
        shutil.rmtree(tpl)
    doc = ctx.tiny_doc(cache=tpl / "cache")
    doc["run"]["checkpoint_interval"] = 0.3
    cfg = ctx.write_doc(tpl, doc)
    if killed_template(ctx, "bed .partial", ["run", cfg, "--out", tpl / "out", "--quiet"],
                       lambda: (tpl / "cache").glob("*.partial")):
        partial = next((tpl / "cache").glob("*.partial"))
        for how in ["flip", "flip", "truncate", "empty", "garbage", "zero-block", "append",
                    "forge-nan", "forge-nan", "forge-ones"]:
            d = ctx.new_dir("partial")
            shutil.copytree(tpl, d)
            target = d / "cache" / partial.name
            desc = lib.damage_file(target, how, rng)
            doc = ctx.tiny_doc(cache=d / "cache")
            doc["run"]["checkpoint_interval"] = 0.3
            cfg = ctx.write_doc(d, doc)
            p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
            t = Trial("files", f"bed .partial: {desc}", f"(damage {target}) " + lib.cmd_text(p.cmd))
            ctx.add(judge_damaged(ctx, t, p, d / "out", tiny_ref, target))

    # 3. an intrusion checkpoint of the quick case
    tpl = ctx.work / "tpl-ckpt"
    if tpl.exists():
        shutil.rmtree(tpl)
    doc = ctx.quick_doc()
    doc["run"]["checkpoint_interval"] = 0.3
    cfg = ctx.write_doc(tpl, doc)
    if killed_template(ctx, "intrusion checkpoint", ["run", cfg, "--out", tpl / "out", "--quiet"],
                       lambda: (tpl / "out").glob("intrusion.checkpoint")):
        for how in RAW + FORGED + ["forge-nan", "forge-ones", "forge-ones"]:
            d = ctx.new_dir("ckpt")
            shutil.copytree(tpl, d)
            target = d / "out" / "intrusion.checkpoint"
            desc = lib.damage_file(target, how, rng)
            cfg = ctx.write_doc(d, doc)
            p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
            t = Trial("files", f"intrusion checkpoint: {desc}",
                      f"(damage {target}) " + lib.cmd_text(p.cmd))
            ctx.add(judge_damaged(ctx, t, p, d / "out", quick_ref, target))

    # 4. a body checkpoint
    body = base_body()
    body["velocity"] = [0.0, 0.0, -0.2]
    bdoc = body_doc(ctx, body)
    bdoc["run"]["checkpoint_interval"] = 0.2
    refd = ctx.work / "ref-body"
    if not (refd / "out" / "summary.json").exists():
        cfg = ctx.write_doc(refd, bdoc)
        ctx.runner.run(["run", cfg, "--out", refd / "out", "--quiet"], timeout=600)
    body_ref = lib.read_bytes(refd / "out" / "bodies" / "box.csv")
    tpl = ctx.work / "tpl-bodyckpt"
    if tpl.exists():
        shutil.rmtree(tpl)
    cfg = ctx.write_doc(tpl, bdoc)
    if body_ref and killed_template(ctx, "body checkpoint",
                                    ["run", cfg, "--out", tpl / "out", "--quiet"],
                                    lambda: (tpl / "out").glob("bodies.checkpoint")):
        for how in ["flip", "truncate", "garbage", "zero-block", "forge-nan", "forge-ones"]:
            d = ctx.new_dir("bckpt")
            shutil.copytree(tpl, d)
            target = d / "out" / "bodies.checkpoint"
            desc = lib.damage_file(target, how, rng)
            cfg = ctx.write_doc(d, bdoc)
            p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
            t = Trial("files", f"body checkpoint: {desc}",
                      f"(damage {target}) " + lib.cmd_text(p.cmd))
            ctx.add(judge_damaged(ctx, t, p, d / "out", body_ref, target,
                                  result="bodies/box.csv"))

    # 5. snapshots read by intrude analyze
    snap_trials(ctx, ctx.rng("files-snapshots"))
    # 6. summaries of sweep cases
    sweep_summary_trials(ctx, ctx.rng("files-sweep"))
    # 7. meshes and motion tables
    mesh_trials(ctx, ctx.rng("files-meshes"))
    table_trials(ctx, ctx.rng("files-tables"))
    print(f"files: {len(ctx.trials) - n0} trials", flush=True)


def analysis_outputs(d, before):
    return {f: (Path(d) / f).read_bytes() for f in lib.files_under(d) if f not in before}


def snap_trials(ctx, rng):
    src = ctx.refs["quick"]["dir"]
    pristine = ctx.work / "snap-pristine"
    lib.copy_tree(src, pristine)
    before = set(lib.files_under(pristine))
    p = ctx.runner.run(["analyze", pristine, "--quiet"], timeout=300)
    ref_out = analysis_outputs(pristine, before)
    if p.rc != 0:
        print(f"files: analyze of the reference failed: {p.stderr}", flush=True)
        return
    snaps = sorted((src / "snapshots").glob("*.snap"))
    for i, how in enumerate(["flip", "flip", "truncate", "empty", "garbage", "zero-block",
                             "append", "forge-nan", "forge-ones", "forge-nan", "truncate",
                             "swap-halves"]):
        snap = snaps[i % len(snaps)]
        d = ctx.new_dir("snap")
        lib.copy_tree(src, d)
        target = d / "snapshots" / snap.name
        desc = lib.damage_file(target, how, rng)
        p = ctx.runner.run(["analyze", d, "--quiet"], timeout=300)
        t = Trial("files", f"snapshot {snap.name}: {desc}", f"(damage {target}) " +
                  lib.cmd_text(p.cmd))
        if p.timed_out or p.sig:
            judge(ctx, t, p, d, result=None)
        elif p.rc == 0:
            same = analysis_outputs(d, before) == ref_out
            t.set("harmless" if same else "silent-wrong", not same,
                  "" if same else "analysis differs from that of the intact snapshot")
        elif p.rc in (1, 2):
            named = snap.name in p.stderr
            bad = lib.internal_text(p.stderr)
            t.set("detected" if named and not bad else "error-unclear", not named or bool(bad),
                  p.last_stderr())
        else:
            t.set(f"exit-{p.rc}", True, p.last_stderr())
        ctx.add(t)


def sweep_doc(ctx, cache):
    return {"base": "base.toml", "threads": 1, "threads_per_case": 1,
            "vary": {"intruders.gap_over_d": [1, 2]}}


def make_sweep(ctx, d, cache):
    d.mkdir(parents=True, exist_ok=True)
    ctx.write_doc(d, ctx.tiny_doc(cache=cache), "base.toml")
    s = sweep_doc(ctx, cache)
    text = "".join(f"{k} = {lib.toml_value(v)}\n" for k, v in s.items() if k != "vary")
    text += "[vary]\n" + "".join(f'"{k}" = {lib.toml_value(v)}\n' for k, v in s["vary"].items())
    (d / "sweep.toml").write_text(text)
    return d / "sweep.toml"


def sweep_rows(d):
    """sweep.csv without the columns of wall time and speed (they differ from run to run)."""
    p = Path(d) / "sweep.csv"
    if not p.exists():
        return None
    rows = [r.split(",") for r in p.read_text().strip().splitlines()]
    keep = [i for i, h in enumerate(rows[0]) if "time" not in h and "per_s" not in h
            and "steps_per" not in h]
    return [[r[i] for i in keep if i < len(r)] for r in rows]


def sweep_template(ctx):
    tpl = ctx.work / "tpl-sweep"
    if not (tpl / "out" / "sweep.csv").exists():
        if tpl.exists():
            shutil.rmtree(tpl)
        sw = make_sweep(ctx, tpl, ctx.tiny_cache)
        p = ctx.runner.run(["sweep", sw, "--out", tpl / "out", "--quiet"], timeout=900)
        if p.rc != 0:
            print(f"sweep template failed: {p.stderr}", flush=True)
            return None
    return tpl


def sweep_summary_trials(ctx, rng):
    tpl = sweep_template(ctx)
    if tpl is None:
        return
    ref_rows = sweep_rows(tpl / "out")
    cases = sorted(p.parent for p in (tpl / "out" / "cases").glob("*/summary.json"))
    text = cases[0].joinpath("summary.json").read_text()
    variants = [
        ("truncated", text[: len(text) // 3]), ("empty", ""), ("{}", "{}\n"),
        ("binary", "\x00\x01\x02\xff"), ("null work", text.replace('"work_J": ', '"work_J": null, "x": ', 1)),
        ("work as a string", text.replace('"work_J": ', '"work_J": "1", "y": ', 1)),
        ("NaN token", text.replace('"work_J": ', '"work_J": NaN, "z": ', 1)),
        ("no work", "\n".join(l for l in text.splitlines() if '"work_J"' not in l)),
        ("a directory", None), ("the other case's", "OTHER"), ("null", "null"),
        ("array", "[1, 2]"),
    ]
    for name, new in variants:
        for collect in (False, True) if name in ("truncated", "{}") else (False,):
            d = ctx.new_dir("sweep")
            lib.copy_tree(tpl, d)
            case = d / "out" / "cases" / cases[0].name
            target = case / "summary.json"
            if new is None:
                target.unlink()
                target.mkdir()
            elif new == "OTHER":
                shutil.copy(d / "out" / "cases" / cases[1].name / "summary.json", target)
            else:
                target.write_text(new)
            (d / "out" / "sweep.csv").unlink()
            sw = make_sweep(ctx, d, ctx.tiny_cache)
            args = ["sweep", sw, "--out", d / "out", "--quiet"] + (["--collect"] if collect else [])
            p = ctx.runner.run(args, timeout=600)
            t = Trial("files", f"sweep case summary.json: {name}{' (--collect)' if collect else ''}",
                      f"(edit {target}) " + lib.cmd_text(p.cmd))
            if p.timed_out or p.sig:
                judge(ctx, t, p, d / "out", result=None)
            elif p.rc != 0:
                t.set(f"exit-{p.rc}", True, p.last_stderr())
            else:
                rows = sweep_rows(d / "out")
                named = cases[0].name in p.stderr or "summary.json" in p.stderr
                if collect:
                    # The damaged case is left out (named), the other collected.
                    good = rows is not None and len(rows) == 2 and rows[1] in ref_rows
                    t.set("named+others-collected" if good and named else "collect-wrong",
                          not (good and named), p.last_stderr())
                elif rows == ref_rows:
                    t.set("rerun-same" if named else "same", False, p.last_stderr())
                else:
                    t.set("silent-wrong", True, f"sweep.csv differs: {rows} vs {ref_rows}")
            ctx.add(t)


def box_stl(size):
    """A binary STL of a box with edges `size` (mm), centred on the origin."""
    h = [s / 2 for s in size]
    v = [(x, y, z) for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])]
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    out = bytearray(b"intrude trials box".ljust(80, b" "))
    out += struct.pack("<I", len(faces))
    for f in faces:
        a, b, c = (v[i] for i in f)
        u = [b[k] - a[k] for k in range(3)]
        w = [c[k] - a[k] for k in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        out += struct.pack("<3f", *n) + struct.pack("<3f", *a) + struct.pack("<3f", *b) + \
            struct.pack("<3f", *c) + b"\0\0"
    return bytes(out), v, faces


def box_obj(v, faces):
    return "".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(
        f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)


def mesh_body(name):
    return {"name": "box", "shape": "mesh", "mesh": name, "scale": 0.001,
            "position": [0.021, 0.021, 0.0005], "velocity": [0.0, 0.0, -1.0], "depth": 0.003}


def mesh_trials(ctx, rng):
    stl, v, faces = box_stl([10.0, 10.0, 10.0])
    obj = box_obj(v, faces).encode()
    refs = {}
    for name, data in (("box.stl", stl), ("box.obj", obj)):
        d = ctx.work / f"ref-{name}"
        d.mkdir(parents=True, exist_ok=True)
        (d / name).write_bytes(data)
        cfg = ctx.write_doc(d, body_doc(ctx, mesh_body(name)))
        if not (d / "out" / "summary.json").exists():
            p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
            if p.rc != 0:
                print(f"mesh reference {name} failed: {p.stderr}", flush=True)
        refs[name] = lib.read_bytes(d / "out" / "bodies" / "box.csv")
    nan = struct.pack("<f", float("nan"))
    stl_edits = [
        ("header byte", lambda b: b[:5] + b"X" + b[6:]),
        ("triangle count +1", lambda b: b[:80] + struct.pack("<I", 13) + b[84:]),
        ("triangle count 1e9", lambda b: b[:80] + struct.pack("<I", 10 ** 9) + b[84:]),
        ("triangle count 0", lambda b: b[:80] + struct.pack("<I", 0) + b[84:]),
        ("NaN vertex", lambda b: b[:84 + 12] + nan + b[84 + 16:]),
        ("truncated", lambda b: b[: len(b) - 30]), ("empty", lambda b: b""),
        ("garbage", lambda b: rng.randbytes(len(b))), ("zeroed triangles", lambda b: b[:84] + bytes(len(b) - 84)),
        ("huge vertex", lambda b: b[:84 + 12] + struct.pack("<f", 3e38) + b[84 + 16:]),
        ("ASCII 'solid' garbage", lambda b: b"solid x\nfacet normal a b c\n"),
    ]
    obj_text = obj.decode()
    obj_edits = [
        ("index out of range", obj_text.replace("f 1 2 4", "f 1 2 99")),
        ("index 0", obj_text.replace("f 1 2 4", "f 0 2 4")),
        ("nan vertex", obj_text.replace("v -5.0", "v nan", 1)),
        ("text vertex", obj_text.replace("v -5.0", "v abc", 1)),
        ("no faces", "".join(l + "\n" for l in obj_text.splitlines() if l.startswith("v"))),
        ("truncated mid-line", obj_text[: len(obj_text) - 5]),
        ("negative index", obj_text.replace("f 1 2 4", "f -1 -2 -3")),
    ]
    for name, data_list in (("box.stl", [(n, f(stl)) for n, f in stl_edits]),
                            ("box.obj", [(n, t.encode()) for n, t in obj_edits])):
        for label, data in data_list:
            d = ctx.new_dir("mesh")
            d.mkdir(parents=True)
            (d / name).write_bytes(data)
            cfg = ctx.write_doc(d, body_doc(ctx, mesh_body(name)))
            p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
            t = Trial("files", f"mesh {name}: {label}", lib.cmd_text(p.cmd))
            judge_mesh(ctx, t, p, d, refs[name], name)
            ctx.add(t)


def judge_mesh(ctx, t, p, d, ref, name):
    judge(ctx, t, p, d / "out", mention=[name], expect="any", ref=ref, result="bodies/box.csv")
    if t.failed:
        return
    if t.outcome == "rejected":
        t.set("detected", False, t.detail)
    elif t.outcome == "same":
        t.set("harmless", False, "")
    elif t.outcome == "accepted-differs":
        # A damaged file whose content is still a valid mesh or table moves the body
        # differently: reported for review, not a silent failure of a check.
        t.set("valid-content-differs", False, "the damaged file still parses; result differs")


def table_trials(ctx, rng):
    good = "t,x,y,z\n0,0,0,0\n0.02,0,0,-0.02\n"
    body = base_body()
    body.pop("velocity")
    body["motion"] = "table"
    body["table"] = "path.csv"
    # A table body needs a duration (it may never reach its depth).
    d = ctx.work / "ref-table"
    d.mkdir(parents=True, exist_ok=True)
    (d / "path.csv").write_text(good)
    cfg = ctx.write_doc(d, body_doc(ctx, body, duration=0.02))
    if not (d / "out" / "summary.json").exists():
        p = ctx.runner.run(["run", cfg, "--out", d / "out", "--quiet"], timeout=300)
        if p.rc != 0:
            print(f"table reference failed: {p.stderr}", flush=True)
    ref = lib.read_bytes(d / "out" / "bodies" / "box.csv")
    edits = [
        ("no header", "0,0,0,0\n0.02,0,0,-0.02\n"), ("text value", good.replace("-0.02", "abc")),
        ("nan", good.replace("-0.02", "nan")), ("time backwards", "t,x,y,z\n0.02,0,0,0\n0,0,0,-0.02\n"),
        ("empty", ""), ("truncated row", good[:-6]), ("extra column", good.replace("0,0,0,0", "0,0,0,0,1")),
        ("a jump past the skin", "t,x,y,z\n0,0,0,0\n0.00001,0,0,-0.02\n"),
        ("binary", "\x00\xff\x10" * 50), ("one row", "t,x,y,z\n0,0,0,0\n"),
    ]
    for label, text in edits:
        dd = ctx.new_dir("table")
        dd.mkdir(parents=True)
        (dd / "path.csv").write_text(text)
        cfg = ctx.write_doc(dd, body_doc(ctx, body, duration=0.02))
        p = ctx.runner.run(["run", cfg, "--out", dd / "out", "--quiet"], timeout=300)
        t = Trial("files", f"motion table: {label}", lib.cmd_text(p.cmd))
        judge_mesh(ctx, t, p, dd, ref, "path.csv")
        ctx.add(t)
