#!/usr/bin/python3
"""check_module_deps.py on small made-up trees: a declared (transitive) include passes; an
undeclared include, an undeclared module directory, an unknown dependency and a cycle fail."""
import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import check_module_deps  # noqa: E402

CMAKE = """
function(intrude_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
endfunction()
intrude_module(core SOURCES src/intrude/core/a.cpp DEPS OpenMP::OpenMP_CXX)
intrude_module(sim SOURCES src/intrude/sim/w.cpp
               DEPS intrude_core)
# intrude_module(ignored DEPS intrude_nothing)
intrude_module(io SOURCES src/intrude/io/f.cpp DEPS intrude_sim fmt::fmt)
"""


class CheckModuleDeps(unittest.TestCase):
    def tree(self, cmake, files):
        d = pathlib.Path(self.enterContext(tempfile.TemporaryDirectory()))
        (d / "CMakeLists.txt").write_text(cmake)
        for path, text in files.items():
            (d / path).parent.mkdir(parents=True, exist_ok=True)
            (d / path).write_text(text)
        return check_module_deps.check(d)

    def test_declared_and_transitive_includes_pass(self):
        self.assertEqual(self.tree(CMAKE, {
            "src/intrude/core/a.hpp": '#include "intrude/core/b.hpp"\n',
            "src/intrude/sim/w.cpp": '#include "intrude/core/a.hpp"\n',
            "src/intrude/io/f.cpp": '#include <vector>\n#include "intrude/core/a.hpp"\n'
                                    '#include "intrude/sim/w.hpp"\n'}), [])

    def test_undeclared_include_fails_with_file_and_line(self):
        problems = self.tree(CMAKE, {"src/intrude/sim/w.cpp": '// x\n#include "intrude/io/f.hpp"\n'})
        self.assertEqual(len(problems), 1)
        self.assertIn("src/intrude/sim/w.cpp:2: module sim includes io", problems[0])

    def test_directory_that_is_not_a_module_fails(self):
        problems = self.tree(CMAKE, {"src/intrude/extra/x.cpp": "\n"})
        self.assertEqual(problems, ["src/intrude/extra: not a module of CMakeLists.txt"])

    def test_unknown_dependency_and_cycle_fail(self):
        self.assertIn("unknown module nothing",
                      self.tree(CMAKE + "intrude_module(x DEPS intrude_nothing)\n", {})[0])
        cyclic = CMAKE.replace("DEPS OpenMP::OpenMP_CXX", "DEPS intrude_io")
        self.assertIn("cycle", self.tree(cyclic, {})[0])


if __name__ == "__main__":
    unittest.main()
