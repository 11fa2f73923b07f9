#!/usr/bin/python3
"""Every include between modules is a declared dependency.

Reads the modules and their DEPS from the intrude_module(...) calls of the top-level
CMakeLists.txt, then every `#include "intrude/<module>/..."` in src/intrude/<module>/, and fails
(exit 1, one line per include) when the including module does not depend on the included one,
directly or through other modules. Also fails on a directory of src/intrude that is not a
module and on a dependency cycle.

Usage: check_module_deps.py [SOURCE_DIR]   (default: the repository this script is in)
"""
import pathlib
import re
import sys

MODULE_CALL = re.compile(r"intrude_module\((.*?)\)", re.S)
INCLUDE = re.compile(r'^\s*#\s*include\s+"intrude/([A-Za-z0-9_]+)/', re.M)
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".in"}


def declared_modules(cmake_text):
    """module name -> set of intrude modules it links directly."""
    modules = {}
    for call in MODULE_CALL.finditer(re.sub(r"#[^\n]*", "", cmake_text)):
        words = call.group(1).split()
        if not words or words[0] == "name":  # the function's own definition
            continue
        deps = set()
        if "DEPS" in words:
            for w in words[words.index("DEPS") + 1:]:
                if w == "SOURCES":
                    break
                if w.startswith("intrude_"):
                    deps.add(w[len("intrude_"):])
        modules[words[0]] = deps
    return modules


def closure(modules):
    """module -> every module it reaches; raises ValueError on a cycle."""
    reach, active = {}, set()

    def visit(m):
        if m in reach:
            return reach[m]
        if m in active:
            raise ValueError("dependency cycle through module '%s'" % m)
        active.add(m)
        r = set()
        for d in modules.get(m, ()):
            r |= {d} | visit(d)
        active.discard(m)
        reach[m] = r
        return r

    for m in modules:
        visit(m)
    return reach


def check(source_dir):
    source_dir = pathlib.Path(source_dir)
    modules = declared_modules((source_dir / "CMakeLists.txt").read_text())
    problems = []
    for m, deps in sorted(modules.items()):
        for d in sorted(deps - modules.keys()):
            problems.append("CMakeLists.txt: module %s depends on unknown module %s" % (m, d))
    try:
        reach = closure(modules)
    except ValueError as e:
        return ["CMakeLists.txt: %s" % e]
    src = source_dir / "src" / "intrude"
    module_dirs = sorted(p for p in src.iterdir() if p.is_dir()) if src.is_dir() else []
    for module_dir in module_dirs:
        m = module_dir.name
        if m not in modules:
            problems.append("src/intrude/%s: not a module of CMakeLists.txt" % m)
            continue
        for f in sorted(module_dir.rglob("*")):
            if f.suffix not in SOURCE_SUFFIXES or not f.is_file():
                continue
            text = f.read_text(errors="replace")
            for inc in INCLUDE.finditer(text):
                used = inc.group(1)
                if used == m or used in reach[m]:
                    continue
                line = text.count("\n", 0, inc.start()) + 1
                problems.append("%s:%d: module %s includes %s, which it does not depend on in "
                                "CMakeLists.txt" % (f.relative_to(source_dir), line, m, used))
    return problems


def main():
    source_dir = sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2]
    problems = check(source_dir)
    for p in problems:
        print(p)
    if problems:
        return 1
    print("module dependencies: every include between modules is declared")
    return 0


if __name__ == "__main__":
    sys.exit(main())
