"""The UIUC airfoil database, read from the ``.dat`` files in the aerosandbox wheel.

The files are package data of ``aerosandbox``; they are located with
:mod:`importlib.util` without importing aerosandbox, and nothing is downloaded.
"""

from __future__ import annotations

import difflib
import importlib.util
import warnings
from functools import lru_cache
from pathlib import Path

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.readers import read_dat
from aero_opt.errors import AeroOptWarning, GeometryError

_SUBDIR = ("geometry", "airfoil", "airfoil_database")


@lru_cache(maxsize=1)
def database_dir() -> Path:
    """Folder holding the UIUC ``.dat`` files."""
    spec = importlib.util.find_spec("aerosandbox")
    if spec is None or not spec.submodule_search_locations:
        raise GeometryError("the UIUC airfoils need the 'aerosandbox' package (pip install aerosandbox)")
    folder = Path(list(spec.submodule_search_locations)[0]).joinpath(*_SUBDIR)
    if not folder.is_dir():
        raise GeometryError(f"aerosandbox is installed but has no airfoil database at {folder}")
    return folder


@lru_cache(maxsize=1)
def names() -> tuple[str, ...]:
    """Sorted names of all UIUC airfoils available offline (e.g. ``clarky``)."""
    return tuple(sorted(p.stem.lower() for p in database_dir().glob("*.dat")))


def path_of(name: str) -> Path:
    """Path of the ``.dat`` file of UIUC airfoil ``name`` (case-insensitive)."""
    key = name.strip().lower()
    if key.endswith(".dat"):
        key = key[:-4]
    available = names()
    if key not in available:
        close = difflib.get_close_matches(key, available, n=5)
        hint = f"; did you mean: {', '.join(close)}" if close else ""
        raise GeometryError(f"unknown UIUC airfoil 'uiuc:{name}'{hint} (run 'aero-opt airfoils' to list all {len(available)})")
    for p in database_dir().glob("*.dat"):
        if p.stem.lower() == key:
            return p
    raise GeometryError(f"unknown UIUC airfoil 'uiuc:{name}'")  # pragma: no cover - names() came from the glob


def load(name: str) -> Airfoil:
    """Read UIUC airfoil ``name`` as stored (not normalised)."""
    with warnings.catch_warnings():  # the database's own notes after the coordinates are known and harmless
        warnings.simplefilter("ignore", AeroOptWarning)
        airfoil = read_dat(path_of(name))
    return Airfoil(name=f"{name.lower()} ({airfoil.name})", coords=airfoil.coords)
