"""Locate OpenFOAM (Debian's v1912 package) and run its utilities.

Debian's ``etc/bashrc`` is broken; setting ``WM_PROJECT_DIR`` is enough for the
binaries in ``/usr/bin`` to find their ``etc`` files.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from aero_opt.errors import CFDError

DEFAULT_PROJECT_DIR = "/usr/share/openfoam"


def _extra_bin_dirs(project_dir: str) -> list[str]:
    """OpenFOAM binary folders outside PATH (a source build or an unpacked package)."""
    return [str(p) for p in sorted(Path(project_dir).glob("platforms/*/bin")) if p.is_dir()]


def openfoam_env() -> dict[str, str]:
    """The process environment with ``WM_PROJECT_DIR`` set and OpenFOAM's binaries on PATH."""
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", DEFAULT_PROJECT_DIR)
    extra = _extra_bin_dirs(env["WM_PROJECT_DIR"])
    if extra:
        env["PATH"] = os.pathsep.join([*extra, env.get("PATH", "")])
    return env


def which(tool: str) -> str | None:
    """Path of an OpenFOAM tool, searching PATH and the project's platform folders."""
    return shutil.which(tool, path=openfoam_env()["PATH"])


def openfoam_available() -> bool:
    """True when ``checkMesh`` can be found and the project folder exists."""
    return which("checkMesh") is not None and Path(openfoam_env()["WM_PROJECT_DIR"]).is_dir()


def run_openfoam(args: list[str], case: Path, timeout: float = 3600.0) -> str:
    """Run an OpenFOAM utility in ``case`` and return its standard output.

    Raises:
        CFDError: if OpenFOAM is missing, times out, or exits non-zero.
    """
    if which(args[0]) is None:
        raise CFDError(f"OpenFOAM tool '{args[0]}' not found (install it: apt-get install -y openfoam)")
    try:
        proc = subprocess.run(
            [*args, "-case", str(case)], capture_output=True, text=True, env=openfoam_env(), timeout=timeout, check=False
        )
    except subprocess.TimeoutExpired:
        raise CFDError(f"{args[0]} on {case} timed out after {timeout:.0f} s") from None
    if proc.returncode != 0:
        tail = (proc.stdout + proc.stderr).strip().splitlines()[-8:]
        raise CFDError(f"{args[0]} failed on {case} (exit {proc.returncode}): " + " | ".join(tail))
    return proc.stdout


def with_parent_death_signal(cmd: list[str]) -> list[str]:
    """``cmd`` wrapped so that Linux kills it when the process that started it dies.

    A solver started by a dataset worker must not keep a core busy after the worker is gone
    (SIGTERM or ``kill -9`` of the build). Uses util-linux ``setpriv --pdeathsig`` (exec-based,
    safe from threads); where it is missing the command runs unwrapped.
    """
    setpriv = shutil.which("setpriv")
    return [setpriv, "--pdeathsig", "KILL", "--", *cmd] if setpriv else list(cmd)


def die_with_parent() -> None:
    """Pool-worker initializer: SIGKILL this worker when the process that created the pool dies."""
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass
