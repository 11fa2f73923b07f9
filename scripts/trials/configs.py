"""Mutated configs, scenes and command lines; extreme values."""

import math
import re
from pathlib import Path

import lib
from lib import Raw, Trial

RUN_SECTIONS = ["particles", "container", "walls", "intruders", "bed", "run", "rft", "output"]


def judge(ctx, t, p, out, mention=(), expect="any", ref=None, result="force.csv",
          allow_cap=False, reject_within=None):
    """Classifies one run. expect: "reject" (exit 2 required), "same" (exit 0 with the
    reference result), "any" (a clear rejection, a clean error or a finite result)."""
    out = Path(out)
    msg = p.stderr
    short = p.last_stderr()
    if p.timed_out:
        if allow_cap and p.progressed:
            return t.set("capped", False, f"still working after {p.seconds:.0f} s (progress)")
        return t.set("hang", True, f"no end after {p.seconds:.0f} s; stderr: {short}")
    if p.sig:
        return t.set("crash", True, f"signal {p.sig}; stderr: {short}")
    left = lib.tmp_leftovers(out)
    bad_text = lib.internal_text(msg)
    if p.rc == 2:
        wrote = lib.wrote_something(out)
        if bad_text:
            return t.set("rejected-internal", True, f"internal text {bad_text!r}: {short}")
        if wrote:
            return t.set("rejected-wrote", True, f"left {wrote[:5]}: {short}")
        if mention and not lib.names(msg, *mention):
            return t.set("rejected-unclear", True, f"does not name {getattr(mention[0], 'pattern', mention[0])!r}: {short}")
        if expect == "same":
            return t.set("rejected-valid", True, short)
        if reject_within and p.seconds > reject_within:
            return t.set("rejected-late", True, f"after {p.seconds:.0f} s: {short}")
        return t.set("rejected", False, short)
    if p.rc == 1:
        if bad_text:
            return t.set("error-internal", True, f"internal text {bad_text!r}: {short}")
        if left:
            return t.set("error-leftovers", True, f"left {left}: {short}")
        if expect in ("reject", "same"):
            return t.set("error-not-rejected", True, f"exit 1 instead of 2: {short}")
        if not msg.strip():
            return t.set("error-silent", True, "exit 1 without a message")
        return t.set("error", False, short)
    if p.rc == 0:
        if expect == "reject":
            return t.set("accepted-bad", True, f"exit 0; stdout: {p.stdout.strip()[-200:]}")
        if left:
            return t.set("accepted-leftovers", True, f"left {left}")
        rfile = out / result if result else None
        if rfile is not None and result and not rfile.exists() and not list(out.glob(result)):
            return t.set("accepted-no-result", True, f"no {result} in {out}")
        files = sorted(out.glob(result)) if result else []
        if any(lib.nonfinite_in_csv(f) for f in files if f.suffix == ".csv"):
            return t.set("accepted-nonfinite", True, f"nan/inf in {result}")
        if ref is not None:
            same = lib.read_bytes(out / result) == ref
            if same:
                return t.set("same", False, "")
            if expect == "same":
                return t.set("silent-wrong", True,
                             f"exit 0, {result} differs from the reference (W = "
                             f"{lib.summary_work(out)} J)")
            return t.set("accepted-differs", False, "")
        return t.set("accepted", False, "")
    return t.set(f"exit-{p.rc}", True, short)


def schema(ctx):
    """(section, key, type, flags) of every key in docs/config.md's tables."""
    keys = []
    section = None
    for line in (ctx.repo / "docs" / "config.md").read_text().splitlines():
        m = re.match(r"## \[(\w+)\]$", line)
        if m:
            section = m.group(1)
            continue
        if line.startswith("## "):
            section = None
        m = re.match(r"\| `(\w+)` \| ([^|]+) \| [^|]* \| [^|]* \| [^|]* \| ([^|]*) \|", line)
        if section in RUN_SECTIONS and m:
            keys.append((section, m.group(1), m.group(2).strip(), m.group(3).strip()))
    return keys


def bad_values(typ):
    """Values that break the key's type or range; (label, value, must_reject)."""
    common = [("string", "abc", True), ("table", Raw("{ a = 1 }"), True)]
    if typ == "number":
        return common + [("nan", float("nan"), True), ("inf", float("inf"), True),
                         ("-inf", float("-inf"), True), ("bool", True, True),
                         ("array", [1.0], True), ("negative", -1.0, False), ("zero", 0.0, False),
                         ("huge", 1e308, False), ("tiny", 1e-300, False),
                         ("int-overflow", Raw("99999999999999999999"), True),
                         ("empty-string", "", True)]
    if typ == "integer":
        return common + [("fraction", 1.5, True), ("negative", -1, False),
                         ("nan", float("nan"), True), ("string-number", "3", True),
                         ("big", 10 ** 18, False), ("int-overflow", Raw("1" + "0" * 25), True)]
    if typ.startswith("[number, number]") or typ.startswith("[integer, integer]"):
        return common + [("empty", [], True), ("one", [1], True), ("three", [1, 2, 3], True),
                         ("nan-element", [float("nan"), 0.05], True),
                         ("inf-element", [0.05, float("inf")], True),
                         ("nested", [[1, 2], [3, 4]], True), ("negative", [-1, 0.1], False),
                         ("strings", ["a", "b"], True), ("scalar", 0.1, True)]
    if typ.startswith("[number, ...]"):
        return common + [("nan-element", [float("nan")], True), ("negative", [-1.0], False),
                         ("mixed", Raw('[1.0, "a"]'), True), ("scalar", 0.01, True),
                         ("inf-element", [float("inf")], True), ("nested", [[0.01]], True)]
    if typ == "boolean":
        return common + [("int", 1, True), ("yes", Raw('"yes"'), True), ("nan", float("nan"), True)]
    if typ == "choice":
        return [("unknown", "bogus", True), ("empty", "", True), ("int", 1, True),
                ("case", "SQUARE", True), ("array", ["square"], True)]
    if typ == "string":
        return [("int", 1, True), ("array", [], True), ("bool", False, True)]
    return common


def typo(key, rng):
    k = list(key)
    i = rng.randrange(len(k))
    choice = rng.randrange(3)
    if choice == 0 and len(k) > 3:
        del k[i]
    elif choice == 1 and i + 1 < len(k):
        k[i], k[i + 1] = k[i + 1], k[i]
    else:
        k.insert(i, "x")
    s = "".join(k)
    return s if s != key else key + "s"


def base_for(ctx, section, flags):
    """Keys that change the bed are tried on the tiny bed (a new tiny bed is cheap); the
    others on the tiny bed as well, so that an accepted run costs a second."""
    return ctx.tiny_doc()


def key_trials(ctx, rng):
    out = []
    keys = schema(ctx)
    all_names = {f"{s}.{k}" for s, k, _, _ in keys}
    for section, key, typ, flags in keys:
        full = f"{section}.{key}"
        values = bad_values(typ)
        # Every value that must be refused; two of those that may be accepted (an accepted
        # one may prepare a new bed).
        loose = [v for v in values if not v[2]]
        keep = set(id(v) for v in rng.sample(loose, min(2, len(loose))))
        for label, value, must in values:
            if not must and id((label, value, must)) not in keep and (label, value, must) not in [
                    v for v in values if id(v) in keep]:
                continue
            # A TOML syntax error names the file and the line; a value that breaks a rule
            # between keys is named by the rule's first key.
            mention = ["config.toml"] if label == "int-overflow" else [full] if must else [
                lib.ANY_KEY]
            out.append((f"{full}={label}", section, key, value,
                        "reject" if must else "any", mention))
        # A typo of the key, and the key in another table.
        wrong = typo(key, rng)
        if f"{section}.{wrong}" not in all_names:
            out.append((f"typo {section}.{wrong}", section, wrong, 1.0, "reject",
                        [f"{section}.{wrong}", wrong]))
        other = rng.choice([s for s in RUN_SECTIONS if s != section])
        if f"{other}.{key}" not in all_names:
            out.append((f"{full} moved to [{other}]", other, key, 1.0, "reject",
                        [f"{other}.{key}"]))
    return out


def config_trials(ctx):
    rng = ctx.rng("configs")
    n0 = len(ctx.trials)
    # 1. every key of the schema with values that break its type or range
    for name, section, key, value, expect, mention in key_trials(ctx, rng):
        doc = ctx.tiny_doc()
        doc.setdefault(section, {})[key] = value
        if section == "intruders" and key == "gap":  # gap and gap_over_d are alternatives
            doc["intruders"].pop("gap_over_d", None)
        d = ctx.new_dir("cfg")
        cfg = ctx.write_doc(d, doc)
        out = d / "out"
        p = ctx.runner.run(["run", cfg, "--out", out], timeout=40)
        t = Trial("configs", name, lib.cmd_text(p.cmd))
        ctx.add(judge(ctx, t, p, out, mention=mention, expect=expect, allow_cap=True))
    # 2. the same keys through --set, with odd values
    set_values = ["nan", "inf", "-1", "1e999", "abc", "[1, 2", "[]", "true", "{a = 1}", "0x10",
                  "1_000", "+inf", "\"\"", "1e-320", "3 # comment", ""]
    for section, key, typ, flags in rng.sample(schema(ctx), 40):
        v = rng.choice(set_values)
        full = f"{section}.{key}"
        # A value may be valid TOML of another meaning (1_000 is 1000): then a rule between
        # keys may name another key first.
        run_trial_args(ctx, f"--set {full}={v!r}", ctx.tiny_doc(),
                       ["--set", f"{full}={v}"], mention=[full, lib.ANY_KEY], expect="any")
    # 3. whole-file mutations
    text_trials(ctx, rng)
    # 4. the command line
    cli_trials(ctx, rng)
    # 5. neutral changes: the reference result, bit for bit
    neutral_trials(ctx)
    # 6. [[intruders]] bodies and motion
    body_trials(ctx, rng)
    # 7. scenes of intrude simulate
    scene_trials(ctx, rng)
    print(f"configs: {len(ctx.trials) - n0} trials", flush=True)


def run_trial_args(ctx, name, doc, extra, mention=(), expect="any", ref=None, kind="configs",
                   cmd="run", timeout=60, text=None, result="force.csv", reject_within=None):
    d = ctx.new_dir(kind[:4])
    if text is not None:
        d.mkdir(parents=True)
        cfg = d / "config.toml"
        cfg.write_bytes(text if isinstance(text, bytes) else text.encode())
    else:
        cfg = ctx.write_doc(d, doc)
    out = d / "out"
    # Without --quiet: the progress line tells a long run (capped) from a hung one.
    args = [cmd, cfg, "--out", out] + extra
    p = ctx.runner.run(args, timeout=timeout)
    t = Trial(kind, name, lib.cmd_text(p.cmd))
    ctx.add(judge(ctx, t, p, out, mention=mention, expect=expect, ref=ref, result=result,
                  allow_cap=expect == "any", reject_within=reject_within))
    return t


def text_trials(ctx, rng):
    tiny = lib.toml_text(ctx.tiny_doc())
    cfgname = "config.toml"
    cases = [
        ("duplicate key", tiny.replace("diameter = 0.006", "diameter = 0.006\ndiameter = 0.007"),
         [cfgname, "diameter"]),
        ("duplicate table", tiny + "\n[particles]\ndensity = 1000\n", [cfgname, "particles"]),
        ("unclosed bracket", tiny.replace("[container]", "[container"), [cfgname]),
        ("unclosed array", tiny.replace("size = [0.042, 0.042]", "size = [0.042, 0.042"),
         [cfgname]),
        ("unclosed string", tiny.replace('"square"', '"square'), [cfgname]),
        ("missing value", tiny.replace("fill_height = 0.03", "fill_height ="), [cfgname]),
        ("binary garbage", bytes(rng.randrange(256) for _ in range(300)), [cfgname]),
        ("NUL bytes", tiny.replace("seed = 1", "seed = 1\0"), [cfgname]),
        ("invalid UTF-8", tiny.encode() + b"\n# \xff\xfe\n", [cfgname]),
        ("table as value", tiny.replace("[output]", "output = 3\n[outputs]"), ["output"]),
        ("simulation table", tiny + "\nsimulation = 3\n", ["simulation"]),
        ("top-level key", "diameter = 0.006\n" + tiny, ["diameter"]),
        ("array of tables for particles",
         tiny.replace("[particles]", "[[particles]]"), ["particles"]),
        ("intruder typo table", tiny.replace("[intruders]", "[intruder]"), ["intruder"]),
        ("both intruder forms", tiny + '\n[[intruders]]\nshape = "sphere"\nradius = 0.005\n'
         'depth = 0.002\nvelocity = [0, 0, -1]\n', ["intruders"]),
        ("dotted keys", tiny.replace("[particles]\ndiameter = 0.006",
                                     "[particles]\ndiameter.x = 0.006"), ["diameter"]),
        ("10 MB value", tiny.replace('shape = "square"', 'shape = "' + "q" * 10_000_000 + '"'),
         ["intruders.shape"]),
        ("long key", tiny.replace("seed = 1", "seed = 1\n" + "k" * 5000 + " = 1"), ["bed."]),
        ("gap and gap_over_d disagree", tiny.replace("gap_over_d = 2", "gap_over_d = 2\ngap = 0.02"),
         ["intruders.gap"]),
        ("diameter with bounds", tiny.replace("diameter = 0.006",
                                              "diameter = 0.006\ndiameter_min = 0.005"),
         ["particles.diameter"]),
        ("min over max", tiny.replace("diameter = 0.006",
                                      "diameter_min = 0.007\ndiameter_max = 0.005"),
         ["particles.diameter_m"]),
        ("rods outside", tiny.replace("gap_over_d = 2", "gap_over_d = 20"),
         ["intruders.gap_over_d"]),
        ("depth past the floor", tiny.replace("depth = 0.004", "depth = 0.03"),
         ["intruders.depth"]),
        ("length past the wall", tiny.replace("length = 0.024", "length = 0.05"),
         ["intruders.length"]),
        ("container smaller than 4 d", tiny.replace("size = [0.042, 0.042]", "size = [0.02, 0.042]"),
         ["container.size"]),
        ("time step over Rayleigh", tiny.replace("threads = 1", "threads = 1\ntimestep = 1e-3"),
         ["run.timestep"]),
        ("speed past half the skin", tiny.replace("depth = 0.004", "depth = 0.004\nspeed = 200"),
         ["intruders.speed"]),
        ("settle interval past max", tiny.replace("seed = 1",
                                                  "seed = 1\nsettle_check_interval = 10"),
         ["bed.settle_check_interval"]),
        ("deposit with packing", tiny.replace("seed = 1",
                                              'seed = 1\nmethod = "deposit"\npacking_fraction = 0.6'),
         ["bed.packing_fraction"]),
        ("replicate too fine", tiny.replace("seed = 1", "seed = 1\nreplicate = [4, 4]"),
         ["bed.replicate"]),
        ("wall margin past the bed", tiny.replace("seed = 1", "seed = 1\nwall_margin_over_d = 10"),
         ["bed.wall_margin_over_d"]),
        ("compact below insertion",
         tiny.replace("seed = 1", "seed = 1\ncompact_packing_fraction = 0.2"),
         ["bed.compact_packing_fraction"]),
        ("empty array of depths", tiny.replace("snapshots = false",
                                               "snapshots = true\nsnapshot_depths = []"), None),
        ("CRLF line ends", tiny.replace("\n", "\r\n"), None),
        ("UTF-8 BOM", "\ufeff" + tiny, None),
    ]
    for name, text, mention in cases:
        expect = "any" if mention is None else "reject"
        if mention and "." in mention[0]:  # a rule between keys: another may be named first
            mention = mention + [lib.ANY_KEY]
        if name in ("dotted keys",):
            expect = "any"
        run_trial_args(ctx, f"text: {name}", None, [], mention=mention or (), expect=expect,
                       text=text)
    # Whole tables left out: the defaults apply (a bigger container is capped, not finished).
    for section in ["particles", "container", "intruders", "bed", "run", "output"]:
        doc = ctx.tiny_doc()
        doc.pop(section)
        if section == "bed":
            doc["bed"] = {"cache_dir": str(ctx.tiny_cache)}
        run_trial_args(ctx, f"missing [{section}]", doc, [], expect="any", timeout=45)


def cli_trials(ctx, rng):
    d = ctx.new_dir("cli")
    d.mkdir(parents=True)
    cfg = ctx.write_doc(d, ctx.tiny_doc())
    empty = d / "empty.toml"
    empty.write_text("")
    afile = d / "a-file"
    afile.write_text("x")
    ro = d / "readonly"
    ro.mkdir()
    ro.chmod(0o500)
    out = d / "out"
    B = [
        ("no arguments", [], []),
        ("unknown subcommand", ["frobnicate"], ["frobnicate"]),
        ("subcommand typo", ["rn", cfg], ["rn"]),
        ("run without config", ["run"], ["config"]),
        ("unknown flag", ["run", cfg, "--bogus"], ["--bogus"]),
        ("unknown short flag", ["run", cfg, "-x"], ["-x"]),
        ("two configs", ["run", cfg, cfg], [str(cfg)]),
        ("--set without value", ["run", cfg, "--set"], ["--set"]),
        ("--set without =", ["run", cfg, "--set", "particles.diameter"], ["particles.diameter"]),
        ("--set =1", ["run", cfg, "--set", "=1"], ["=1"]),
        ("--set .diameter=1", ["run", cfg, "--set", ".diameter=1"], [".diameter"]),
        ("--set particles.=1", ["run", cfg, "--set", "particles.=1"], ["particles."]),
        ("--set section only", ["run", cfg, "--set", "particles=1"], ["particles"]),
        ("--set three parts", ["run", cfg, "--set", "a.b.c=1"], ["a.b.c"]),
        ("--set unknown section", ["run", cfg, "--set", "particle.diameter=0.006"],
         ["particle"]),
        ("--set unknown key", ["run", cfg, "--set", "particles.diamter=0.006"], ["diamter"]),
        ("--set empty value", ["run", cfg, "--set", "particles.diameter="],
         ["particles.diameter"]),
        ("--set two lines", ["run", cfg, "--set", "particles.diameter=0.006\n0.007"],
         ["particles.diameter"]),
        ("--set nan", ["run", cfg, "--set", "particles.density=nan"], ["particles.density"]),
        ("--set 1e999", ["run", cfg, "--set", "particles.density=1e999"],
         ["particles.density"]),
        ("--set open array", ["run", cfg, "--set", "container.size=[0.1,"], ["container.size"]),
        ("--set 100 kB value", ["run", cfg, "--set", "intruders.shape=" + "s" * 100_000],
         ["intruders.shape"]),
        ("--set unicode key", ["run", cfg, "--set", "partícles.diameter=1"], ["part"]),
        ("--set array index on rods", ["run", cfg, "--set", "intruders[0].depth=0.01"],
         ["intruders"]),
        ("--set index out of range", ["run", cfg, "--set", "intruders[5].depth=0.01"],
         ["intruders"]),
        ("--set negative index", ["run", cfg, "--set", "intruders[-1].depth=0.01"],
         ["intruders"]),
        ("config missing", ["run", d / "nope.toml"], ["nope.toml"]),
        ("config is a directory", ["run", d], [str(d)]),
        ("config is /dev/null", ["run", "/dev/null"], None),
        ("--out is a file", ["run", cfg, "--out", afile], ["a-file"]),
        ("--out read-only", ["run", cfg, "--out", ro / "x"], ["readonly"]),
        ("--out empty", ["run", cfg, "--out", ""], None),
        ("simulate missing", ["simulate", d / "nope.toml"], ["nope.toml"]),
        ("simulate a directory", ["simulate", d], [str(d)]),
        ("simulate a run config", ["simulate", cfg], None),
        ("simulate empty scene", ["simulate", empty, "--out", out / "s"], None),
        ("sweep missing", ["sweep", d / "nope.toml"], ["nope.toml"]),
        ("sweep a directory", ["sweep", d], [str(d)]),
        ("sweep a run config", ["sweep", cfg, "--out", out / "sw"], None),
        ("sweep --reuse missing", ["sweep", cfg, "--reuse", d / "nope"], ["nope"]),
        ("analyze missing", ["analyze", d / "nope"], ["nope"]),
        ("analyze empty dir", ["analyze", ro], ["readonly"]),
        ("analyze a file", ["analyze", afile], ["a-file"]),
        ("rft without zeta", ["rft", cfg, "--out", out / "rft"], ["rft"]),
        ("rft nan zeta", ["rft", cfg, "--set", "rft.zeta=nan", "--out", out / "rft2"],
         ["rft.zeta"]),
        ("--version", ["--version"], None),
        ("--help", ["--help"], None),
        ("run --help", ["run", "--help"], None),
    ]
    for name, args, mention in B:
        p = ctx.runner.run(args, timeout=60, cwd=d)
        t = Trial("configs", f"cli: {name}", f"cd {d} && " + lib.cmd_text(p.cmd))
        if name in ("--version", "--help", "run --help"):
            ok = p.rc == 0 and not p.sig
            ctx.add(t.set("help" if ok else f"exit-{p.rc}", not ok, p.last_stderr()))
            continue
        expect = "reject" if mention is not None else "any"
        ctx.add(judge(ctx, t, p, out, mention=mention or (), expect=expect, result=None,
                      allow_cap=True))
    ro.chmod(0o700)


def neutral_trials(ctx):
    """Changes that must not change the result: the quick reference, bit for bit."""
    ref = ctx.refs["quick"]["force"]
    tiny_ref = ctx.refs["tiny"]["force"]
    qtext = lib.toml_text(ctx.quick_doc(snapshots=True))
    cases = [
        ("2 threads", ctx.quick_doc(snapshots=True), ["--set", "run.threads=2"], ref),
        ("checkpoint every 0.2 s", ctx.quick_doc(snapshots=True),
         ["--set", "run.checkpoint_interval=0.2"], ref),
        ("no snapshots", ctx.quick_doc(), [], ref),
        ("diameter as 6e-3", None, [], ref,
         qtext.replace("diameter = 0.006", "diameter = 6e-3")),
        ("gap_over_d as 3.0", None, [], ref, qtext.replace("gap_over_d = 3", "gap_over_d = 3.0")),
        ("gap in metres", None, [], ref,
         qtext.replace("gap_over_d = 3", "gap = 0.018000000000000002")),
        ("comments and blank lines", None, [], ref,
         "# a comment\n\n" + qtext.replace("\n[", "\n# x\n\n[")),
        ("tables reordered", None, [], ref,
         "\n".join(reversed(qtext.strip().split("\n\n"))) + "\n"),
        ("defaults spelled out", None,
         ["--set", "particles.density=1100", "--set", "intruders.speed=1",
          "--set", "bed.wall_margin_over_d=3"], ref, qtext),
        ("--set override of the file", ctx.quick_doc(depth=0.01, snapshots=True),
         ["--set", "intruders.depth=0.005"], ref),
        ("tiny, 2 threads", ctx.tiny_doc(), ["--set", "run.threads=2"], tiny_ref),
        ("tiny, CRLF", None, [], tiny_ref, lib.toml_text(ctx.tiny_doc()).replace("\n", "\r\n")),
    ]
    for c in cases:
        name, doc, extra, r = c[:4]
        text = c[4] if len(c) > 4 else None
        run_trial_args(ctx, f"neutral: {name}", doc, extra, expect="same", ref=r, text=text,
                       timeout=300)


def body_doc(ctx, body, duration=None):
    doc = ctx.tiny_doc()
    doc.pop("intruders")
    if duration:
        doc["run"]["duration"] = duration
    doc["intruders"] = [body]
    return doc


def base_body():
    return {"name": "box", "shape": "box", "size": [0.01, 0.01, 0.01],
            "position": [0.021, 0.021, 0.0005], "velocity": [0.0, 0.0, -1.0], "depth": 0.003}


def body_trials(ctx, rng):
    mutations = [
        ("shape", "blob"), ("shape", 3), ("size", [0.01, 0.01]), ("size", [0.01, -0.01, 0.01]),
        ("size", [float("nan"), 0.01, 0.01]), ("size", [1.0, 1.0, 1.0]),
        ("position", [0.5, 0.5, 0.0005]), ("position", [0.021, 0.021]),
        ("position", [0.021, 0.021, -0.05]), ("position", [float("inf"), 0.021, 0.0005]),
        ("velocity", [0.0, 0.0, float("nan")]), ("velocity", [0.0, 0.0, -1e6]),
        ("velocity", [0.0, 0.0, 0.0]), ("angular_velocity", [0.0, 0.0, 1e9]),
        ("orientation", [0.0, 0.0, 0.0, 90.0]), ("orientation", [1.0, 0.0, 0.0]),
        ("depth", -0.01), ("depth", float("nan")), ("name", "bad name/../x"), ("name", ""),
        ("radius", 0.01), ("motion", "teleport"), ("motion", "servo"), ("motion", "free"),
        ("mass", -1.0), ("density", 0.0), ("youngs_modulus", float("inf")),
        ("friction", -0.5), ("restitution", 2.0), ("poisson_ratio", 0.5),
        ("segments", [{"duration": 0.001, "velocity": [0.0, 0.0, -1.0]},
                      {"duration": -1.0, "velocity": [0.0, 0.0, -1.0]}]),
        ("segments", [{"duration": 0.0, "velocity": [0.0, 0.0, -1.0]},
                      {"duration": 0.01, "velocity": [0.0, 0.0, -1.0]}]),
        ("servo_force", 1.0), ("table", "nope.csv"), ("mesh", "nope.stl"),
        ("inertia", [1.0, 1.0]), ("translation_axis", [0.0, 0.0, 0.0]),
        ("bogus_key", 1.0),
    ]
    for key, value in mutations:
        body = base_body()
        body[key] = value
        name = f"[[intruders]] {key}={lib.toml_value(value)[:40]}"
        run_trial_args(ctx, name, body_doc(ctx, body), [], mention=[key], expect="any",
                       result="bodies/*.csv")
    # Two bodies: same name, overlapping
    b0, b1 = base_body(), base_body()
    doc = body_doc(ctx, b0)
    doc["intruders"].append(b1)
    run_trial_args(ctx, "[[intruders]] two with one name", doc, [], mention=["name"],
                   expect="reject", result="bodies/*.csv")
    b1 = dict(base_body(), name="box2")
    doc = body_doc(ctx, b0)
    doc["intruders"].append(b1)
    run_trial_args(ctx, "[[intruders]] two in one place", doc, [], mention=["intruders"],
                   expect="reject", result="bodies/*.csv")
    body = base_body()
    body.pop("depth")
    run_trial_args(ctx, "[[intruders]] no depth, no duration", body_doc(ctx, body), [],
                   mention=["depth", "duration"], expect="reject", result="bodies/*.csv")


def scene_base(ctx):
    return {
        "simulation": {"duration": 3e-4, "timestep": 1e-7, "gravity": [0.0, 0.0, 0.0],
                       "output_interval": 1e-6},
        "materials": {"steel": {"density": 7850.0, "youngs_modulus": 2.08e11,
                                "poisson_ratio": 0.3}},
        "interactions": [{"materials": ["steel", "steel"], "restitution": 0.9, "friction": 0.3}],
        "particles": [{"material": "steel", "radius": 0.01, "position": [0.0, 0.0, 0.0101],
                       "velocity": [0.0, 0.0, -1.0], "angular_velocity": [0.0, 0.0, 0.0]},
                      {"material": "steel", "radius": 0.01, "position": [0.05, 0.0, 0.0101],
                       "velocity": [0.0, 0.0, -1.0], "angular_velocity": [0.0, 0.0, 0.0]}],
        "planes": [{"material": "steel", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}],
    }


def scene_text(doc):
    # materials.steel is a nested table
    d = dict(doc)
    mats = d.pop("materials")
    text = lib.toml_text(d)
    for name, m in mats.items():
        text += f"\n[materials.{name}]\n" + "".join(
            f"{k} = {lib.toml_value(v)}\n" for k, v in m.items())
    return text


def scene_trials(ctx, rng):
    nan, inf = float("nan"), float("inf")
    targets = [
        ("simulation", None, "duration", [nan, -1.0, 0.0, 1e300, "x"]),
        ("simulation", None, "timestep", [nan, 0.0, -1e-7, 1e-300, 1.0, [1e-7]]),
        ("simulation", None, "gravity", [[nan, 0.0, 0.0], [0.0, 0.0], [0.0, 0.0, inf], "down"]),
        ("simulation", None, "output_interval", [0.0, nan, 1e-9, 1.0, -1.0]),
        ("materials.steel", None, "density", [nan, 0.0, -1.0, 1e308, 1e-300]),
        ("materials.steel", None, "youngs_modulus", [0.0, inf, -1.0, 1e30]),
        ("materials.steel", None, "poisson_ratio", [0.5, -1.0, nan]),
        ("interactions", 0, "restitution", [0.0, 1.5, nan, -0.1]),
        ("interactions", 0, "friction", [-1.0, nan, inf]),
        ("interactions", 0, "materials", [["steel"], ["steel", "glass"], [], "steel"]),
        ("particles", 0, "material", ["glass", 1, ""]),
        ("particles", 0, "radius", [0.0, -0.01, nan, 1e300, 1e-300]),
        ("particles", 0, "position", [[nan, 0.0, 0.0101], [0.0, 0.0], [0.05, 0.0, 0.0101],
                                      [0.0, 0.0, inf], [0.0, 0.0, -0.5]]),
        ("particles", 0, "velocity", [[nan, 0.0, 0.0], [0.0, 0.0, -inf], [0.0, 0.0, -1e4], [1.0]]),
        ("particles", 0, "angular_velocity", [[0.0, nan, 0.0], [0.0, 0.0, 1e30]]),
        ("planes", 0, "normal", [[nan, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0], [0.0, 0.0, inf]]),
        ("planes", 0, "point", [[nan, 0.0, 0.0], [0.0, 0.0]]),
        ("planes", 0, "velocity", [[0.0, 0.0, nan], [0.0, 0.0, 1.0]]),
        ("planes", 0, "material", ["glass"]),
        ("particles", 0, "bogus", [1.0]),
        ("simulation", None, "bogus", [1.0]),
    ]
    for table, index, key, values in targets:
        for v in values:
            doc = lib.deep_copy(scene_base(ctx))
            if table.startswith("materials."):
                doc["materials"][table.split(".")[1]][key] = v
            elif index is None:
                doc[table][key] = v
            else:
                doc[table][index][key] = v
            name = f"scene {table}.{key}={lib.toml_value(v)[:40]}"
            run_trial_args(ctx, name, None, [], mention=[key], expect="any", cmd="simulate",
                           text=scene_text(doc), result="trajectory.csv", timeout=120)
    doc = scene_base(ctx)
    doc["particles"].append(dict(doc["particles"][0]))
    run_trial_args(ctx, "scene two grains in one place", None, [], mention=["particles"],
                   expect="reject", cmd="simulate", text=scene_text(doc),
                   result="trajectory.csv")
    doc = scene_base(ctx)
    doc.pop("planes")
    doc.pop("particles")
    run_trial_args(ctx, "scene without particles", None, [], mention=["particles"],
                   expect="any", cmd="simulate", text=scene_text(doc), result="trajectory.csv")
    # A scene that runs away (density 1e-300: the first contact's acceleration is infinite).
    doc = scene_base(ctx)
    doc["materials"]["light"] = {"density": 1e-300, "youngs_modulus": 2.08e11,
                                 "poisson_ratio": 0.3}
    doc["interactions"].append({"materials": ["light", "steel"], "restitution": 0.9,
                                "friction": 0.3})
    doc["particles"][0]["material"] = "light"
    run_trial_args(ctx, "scene runs away", None, [], expect="any", cmd="simulate",
                   text=scene_text(doc), result="trajectory.csv")


def extreme_trials(ctx):
    """Values past the limits: refused before any work (fast, with the estimate), or run
    cheaply to a sound end."""
    E = [
        ("container [60, 50] m", {"container": {"size": [60.0, 50.0]}}, ["container", "grains"]),
        ("container [1e308, 1e308]", {"container": {"size": [1e308, 1e308]}}, ["container"]),
        ("container [inf, 0.05]", {"container": {"size": [float("inf"), 0.05]}}, ["container"]),
        ("fill_height 1e308", {"container": {"fill_height": 1e308}}, ["container.fill_height"]),
        ("fill_height 100 m", {"container": {"fill_height": 100.0}}, ["grains", "steps"]),
        ("diameter 1e-5", {"particles": {"diameter": 1e-5}}, ["grains", "particles"]),
        ("particle_count 1e8", {"bed": {"particle_count": 100000000}}, ["grains", "particle"]),
        ("particle_count 1e8 + 1", {"bed": {"particle_count": 100000001}},
         ["bed.particle_count"]),
        ("run.timestep 1e-300", {"run": {"timestep": 1e-300}}, ["steps", "run.timestep"]),
        ("run.timestep 1e-9", {"run": {"timestep": 1e-9}}, ["steps", "run.timestep"]),
        ("intruders.speed 1e-9", {"intruders": {"speed": 1e-9}}, ["steps", "intruders.speed"]),
        ("intruders.speed 1e6", {"intruders": {"speed": 1e6}}, ["intruders.speed"]),
        ("intruders.speed 300", {"intruders": {"speed": 300.0}}, ["intruders.speed"]),
        ("start_clearance 1e6", {"intruders": {"start_clearance": 1e6}},
         ["steps", "start_clearance"]),
        ("settle_check_interval 1e6", {"bed": {"settle_check_interval": 1e6}},
         ["bed.settle_check_interval"]),
        ("max_settle_time 1e9", {"bed": {"max_settle_time": 1e9}}, ["steps", "max_settle_time"]),
        ("wall_margin_over_d 10", {"bed": {"wall_margin_over_d": 10.0}},
         ["bed.wall_margin_over_d"]),
        ("snapshot_depths [nan]", {"output": {"snapshot_depths": [float("nan")], "snapshots": True}},
         ["output.snapshot_depths"]),
        ("output_every 1e8", {"run": {"output_every": 100000000}}, None),
        ("threads 1024", {"run": {"threads": 1024}}, None),
        ("container at 4 d", {"container": {"size": [0.024, 0.024]},
                              "intruders": {"gap_over_d": 0.5, "length": 0.01,
                                            "width": 0.003}}, None),
        ("run.duration 1e9 with a body", "body-duration", ["steps", "run.duration"]),
        ("snapshot_depths 10000 entries",
         {"output": {"snapshots": True, "snapshot_depths": [i * 1e-6 for i in range(10000)]}},
         None),
    ]
    for name, change, mention in E:
        if change == "body-duration":
            body = base_body()
            body.pop("depth")
            doc = body_doc(ctx, body, duration=1e9)
        else:
            doc = ctx.tiny_doc()
            for section, kv in change.items():
                doc.setdefault(section, {}).update(kv)
        expect = "reject" if mention else "any"
        result = "bodies/*.csv" if change == "body-duration" else "force.csv"
        run_trial_args(ctx, f"extreme: {name}", doc, [], mention=mention or (), expect=expect,
                       kind="extremes", timeout=120, result=result,
                       reject_within=20 if mention else None)
    # simulate: a step that would take years
    doc = scene_base(ctx)
    doc["simulation"]["timestep"] = 1e-300
    run_trial_args(ctx, "extreme: simulation.timestep 1e-300", None, [],
                   mention=["simulation.timestep"], expect="reject", cmd="simulate",
                   text=scene_text(doc), kind="extremes", result="trajectory.csv",
                   reject_within=20)
    doc = scene_base(ctx)
    doc["simulation"]["duration"] = 1e6
    run_trial_args(ctx, "extreme: simulation.duration 1e6", None, [],
                   mention=["simulation.duration"], expect="reject", cmd="simulate",
                   text=scene_text(doc), kind="extremes", result="trajectory.csv",
                   reject_within=20)
