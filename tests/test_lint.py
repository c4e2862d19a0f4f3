"""No name is used that is not defined: pyflakes over the packages, the benchmarks and the tests (a name
imported only inside one function and used in another fails at run time, often deep in a long run)."""

from __future__ import annotations

import subprocess
import sys

from tests.paths import ROOT

#: pyflakes messages that are bugs at run time (unused imports and the like are left to review).
BUGS = ("undefined name", "undefined local variable", "may be undefined", "referenced before assignment")


def _flakes(*paths) -> list[str]:
    proc = subprocess.run([sys.executable, "-m", "pyflakes", *map(str, paths)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert "No module named pyflakes" not in proc.stderr, "pyflakes is not installed: make install"
    return [line for line in proc.stdout.splitlines() if any(b in line for b in BUGS)]


def test_no_undefined_names():
    bad = _flakes("aero_opt", "surrogates", "constraints", "benchmarks", "tests")
    assert not bad, "\n".join(bad)


def test_the_check_sees_an_undefined_name(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from math import pi\n\n\ndef g():\n    return pi\n")
    assert any("undefined name 'pi'" in line for line in _flakes(f))
