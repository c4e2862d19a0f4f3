"""The layering of ``pyproject.toml``'s ``[tool.importlinter]`` contracts holds: the core never imports its
plug-ins, its layers import only downwards, and no files or packages import each other."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from tests.paths import ROOT


def _lint_imports() -> list[str]:
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    return [exe]


def test_import_contracts_hold():
    proc = subprocess.run([*_lint_imports(), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "Contracts: 3 kept, 0 broken." in proc.stdout


def test_a_forbidden_import_breaks_the_contract(tmp_path):
    """The check has teeth: a copy of the tree where the core imports a plug-in fails."""
    for pkg in ("aero_opt", "surrogates", "constraints"):
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("*.pt", "__pycache__", "*.sqlite"))
    shutil.copyfile(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    errors = tmp_path / "aero_opt" / "errors.py"
    errors.write_text(errors.read_text() + "\n\ndef _bad():\n    import surrogates.gcnn.model  # noqa: F401\n")
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    proc = subprocess.run([*_lint_imports(), "--no-cache"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300, env=env)  # fmt: skip
    assert proc.returncode != 0
    assert "aero_opt is not allowed to import surrogates" in proc.stdout
    assert "aero_opt.errors -> surrogates.gcnn.model" in proc.stdout
