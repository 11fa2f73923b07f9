"""Shared parts of the trials: running intrude with a timeout in its own process group,
classifying what came out, writing TOML, damaging files, comparing results.

Everything is deterministic given the seed of the trial generator (random.Random instances
are passed in); only the moments of the kills depend on the machine's speed.
"""

import json
import math
import os
import re
import shutil
import signal
import struct
import subprocess
import time
import zlib
from pathlib import Path

# Messages that betray an internal failure instead of a diagnosis made for the user.
INTERNAL_TEXTS = [
    "vector::reserve", "vector::_M", "bad_alloc", "basic_string", "std::", "stoi", "stod",
    "json.exception", "[json.exception", "parse_error", "terminate called", "Segmentation",
    "Assertion", "assert", "out_of_range", "nlohmann", "toml::", "what():", "length_error",
]

SEAL_MAGIC = None  # read from a sealed file: the 8 bytes before the length and the crc
SEAL_TRAILER = 24  # u64 magic, u64 content length, u32 crc32, u32 zero


class Trial:
    """One trial: what was run, what was expected, what came out."""

    def __init__(self, kind, name, reproducer=""):
        self.kind = kind
        self.name = name
        self.reproducer = reproducer
        self.outcome = None  # outcome class (a short word)
        self.failed = False
        self.detail = ""

    def set(self, outcome, failed=False, detail=""):
        self.outcome = outcome
        self.failed = failed
        self.detail = detail
        return self

    def as_dict(self):
        return {"kind": self.kind, "name": self.name, "outcome": self.outcome,
                "failed": self.failed, "detail": self.detail, "reproducer": self.reproducer}


class Proc:
    """The result of one run of intrude."""

    def __init__(self, cmd, rc, sig, timed_out, stdout, stderr, seconds):
        self.cmd = cmd
        self.rc = rc
        self.sig = sig
        self.timed_out = timed_out
        self.stdout = stdout
        self.stderr = stderr
        self.seconds = seconds

    @property
    def progressed(self):
        return "ETA" in self.stderr

    def last_stderr(self, n=300):
        text = self.stderr.replace("\r", "\n").strip().splitlines()
        text = [t for t in text if "ETA" not in t]
        return (text[-1] if text else "")[:n]


def shell_quote(a):
    a = str(a)
    if a and all(c.isalnum() or c in "/._-=+,:@" for c in a):
        return a
    return "'" + a.replace("'", "'\\''") + "'"


def cmd_text(cmd):
    return " ".join(shell_quote(c) for c in cmd)


class Runner:
    """Runs intrude (niced through the harness's own nice value) with a private cache home."""

    def __init__(self, binary, home):
        self.binary = str(binary)
        self.env = dict(os.environ)
        # A cache_dir of "" falls back to these: keep it away from the user's cache.
        self.env["XDG_CACHE_HOME"] = str(Path(home) / "xdg-cache")
        self.env["HOME"] = str(Path(home) / "home")
        Path(self.env["HOME"]).mkdir(parents=True, exist_ok=True)

    def start(self, args, cwd=None):
        cmd = [self.binary] + [str(a) for a in args]
        return subprocess.Popen(cmd, cwd=cwd, env=self.env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, start_new_session=True), cmd

    def finish(self, p, cmd, timeout, t0):
        timed_out = False
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            kill_group(p.pid)
            out, err = p.communicate()
        rc = p.returncode
        sig = -rc if rc is not None and rc < 0 else 0
        if timed_out:
            sig = 0
        return Proc(cmd, rc, sig, timed_out, out.decode("utf-8", "replace"),
                    err.decode("utf-8", "replace"), time.monotonic() - t0)

    def run(self, args, timeout=60, cwd=None):
        t0 = time.monotonic()
        p, cmd = self.start(args, cwd)
        return self.finish(p, cmd, timeout, t0)


def kill_group(pid):
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def processes_mentioning(text):
    """Process ids whose command line contains `text` (leftovers of a killed run)."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            cmdline = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode("utf-8", "replace")
            stat = (d / "stat").read_text()
        except OSError:
            continue
        if text in cmdline and ") Z " not in stat:
            found.append(int(d.name))
    return found


# ---------- TOML ----------

class Raw:
    """A value written into the TOML text as it is (wrong types, garbage, big integers)."""

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


def toml_value(v):
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_text(doc):
    """doc: {key: value} at top level, {table: {key: value}}, {table: [ {..}, .. ]} (arrays of
    tables, with nested arrays of tables one level deep)."""
    lines = []
    for k, v in doc.items():
        if not isinstance(v, (dict, list)) or (isinstance(v, list) and not all(
                isinstance(x, dict) for x in v)) or (isinstance(v, list) and not v):
            lines.append(f"{k} = {toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            for kk, vv in v.items():
                lines.append(f"{kk} = {toml_value(vv)}")
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for item in v:
                lines.append(f"\n[[{k}]]")
                subs = []
                for kk, vv in item.items():
                    if isinstance(vv, list) and vv and all(isinstance(x, dict) for x in vv):
                        subs.append((kk, vv))
                    else:
                        lines.append(f"{kk} = {toml_value(vv)}")
                for kk, vv in subs:
                    for sub in vv:
                        lines.append(f"\n[[{k}.{kk}]]")
                        for a, b in sub.items():
                            lines.append(f"{a} = {toml_value(b)}")
    return "\n".join(lines) + "\n"


def deep_copy(doc):
    return json.loads(json.dumps(doc, default=lambda o: {"__raw__": o.text}),
                      object_hook=lambda d: Raw(d["__raw__"]) if "__raw__" in d else d)


# ---------- damage ----------

def seal_content_length(data):
    """Length of the content of a sealed file (without the trailer), or None if not sealed."""
    if len(data) < SEAL_TRAILER:
        return None
    length, = struct.unpack_from("<Q", data, len(data) - 16)
    return length if length == len(data) - SEAL_TRAILER else None


def reseal(data, content_len):
    """Recomputes the trailer over the (forged) content: damage the checksum cannot see."""
    content = data[:content_len]
    trailer = bytearray(data[content_len:content_len + SEAL_TRAILER])
    struct.pack_into("<Q", trailer, 8, len(content))
    struct.pack_into("<I", trailer, 16, zlib.crc32(content) & 0xFFFFFFFF)
    struct.pack_into("<I", trailer, 20, 0)
    return content + bytes(trailer)


def damage_bytes(data, how, rng):
    """Returns (damaged bytes, description)."""
    n = len(data)
    clen = seal_content_length(data)
    if how == "flip":
        at = rng.randrange(n)
        bit = rng.randrange(8)
        b = bytearray(data)
        b[at] ^= 1 << bit
        return bytes(b), f"bit {bit} of byte {at} of {n} flipped"
    if how == "truncate":
        cut = rng.randrange(1, n)
        return data[:cut], f"truncated to {cut} of {n} bytes"
    if how == "truncate-trailer":
        return data[:n - rng.randrange(1, SEAL_TRAILER)], "part of the last 24 bytes cut"
    if how == "empty":
        return b"", "emptied"
    if how == "garbage":
        return bytes(rng.randrange(256) for _ in range(min(n, 4096))), "random bytes"
    if how == "garbage-same-size":
        return rng.randbytes(n), f"{n} random bytes (same size)"
    if how == "zero-block":
        at = rng.randrange(n)
        ln = min(n - at, rng.choice([8, 64, 4096]))
        b = bytearray(data)
        b[at:at + ln] = bytes(ln)
        return bytes(b), f"{ln} bytes zeroed at {at}"
    if how == "append":
        return data + rng.randbytes(rng.choice([1, 8, 100])), "bytes appended"
    if how == "swap-halves":
        return data[n // 2:] + data[:n // 2], "halves swapped"
    if how == "forge-nan":  # 8 bytes of 0xFF in the content, checksum recomputed
        if clen is None or clen < 16:
            return None, "not sealed"
        at = rng.randrange(clen - 8)
        b = bytearray(data)
        b[at:at + 8] = b"\xff" * 8
        return reseal(bytes(b), clen), f"8 bytes 0xFF at {at} of {clen}, checksum recomputed"
    if how == "forge-ones":  # 4 bytes 0xFF (an index 0xFFFFFFFF), checksum recomputed
        if clen is None or clen < 16:
            return None, "not sealed"
        at = rng.randrange(clen - 4)
        b = bytearray(data)
        b[at:at + 4] = b"\xff" * 4
        return reseal(bytes(b), clen), f"4 bytes 0xFF at {at} of {clen}, checksum recomputed"
    raise ValueError(how)


def damage_file(path, how, rng):
    data = Path(path).read_bytes()
    new, desc = damage_bytes(data, how, rng)
    if new is None:
        return None
    Path(path).write_bytes(new)
    return desc


# ---------- outputs ----------

def files_under(d):
    d = Path(d)
    if not d.exists():
        return []
    return sorted(str(p.relative_to(d)) for p in d.rglob("*") if p.is_file())


def tmp_leftovers(d):
    return [f for f in files_under(d) if ".tmp" in Path(f).name or ".reuse." in f]


def wrote_something(d):
    """Files a rejected run left (the lock file of the directory aside)."""
    return [f for f in files_under(d) if Path(f).name != ".lock"]


def read_bytes(p):
    try:
        return Path(p).read_bytes()
    except OSError:
        return None


def summary_work(d):
    try:
        s = json.loads((Path(d) / "summary.json").read_text())
        return s.get("work_J")
    except (OSError, ValueError):
        return None


def nonfinite_in_csv(p):
    try:
        text = Path(p).read_text()
    except OSError:
        return False
    low = text.lower()
    return "nan" in low or "inf" in low


def copy_tree(src, dst):
    if Path(dst).exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst)


ANY_KEY = re.compile(r"\b[a-z_]+(\[\d+\])?\.[a-z_]+(\[\d+\])? = ")


def names(message, *candidates):
    """Whether the message names one of the candidates (a text or a compiled pattern)."""
    return any(c.search(message) if isinstance(c, re.Pattern) else c and str(c) in message
               for c in candidates)


def internal_text(message):
    return next((t for t in INTERNAL_TEXTS if t in message), None)
