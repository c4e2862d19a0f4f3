"""Read what OpenFOAM writes: ASCII volume fields, forceCoeffs histories, log residuals."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from aero_opt.errors import CFDError


def time_dirs(case: Path) -> list[tuple[float, Path]]:
    """Numeric time folders of a case, sorted by time."""
    out = []
    for p in case.iterdir():
        if p.is_dir():
            try:
                out.append((float(p.name), p))
            except ValueError:
                continue
    return sorted(out)


def read_internal_field(path: Path, n_cells: int) -> np.ndarray:
    """``internalField`` of an ASCII volScalarField ``(C,)`` or volVectorField ``(C, 3)``."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise CFDError(f"{path}: cannot read field ({exc.strerror})") from None
    m = re.search(r"internalField\s+uniform\s+(\([^)]*\)|[-+0-9.eE]+)\s*;", text)
    if m:
        val = m.group(1)
        if val.startswith("("):
            vec = np.array(val.strip("()").split(), dtype=float)
            return np.tile(vec, (n_cells, 1))
        return np.full(n_cells, float(val))
    m = re.search(r"internalField\s+nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\(", text)
    if not m:
        raise CFDError(f"{path}: no ASCII internalField found")
    kind, count = m.group(1), int(m.group(2))
    body = text[m.end():]
    end = body.index("\n)")
    raw = body[:end]
    if kind == "vector":
        raw = raw.replace("(", " ").replace(")", " ")
    vals = np.array(raw.split(), dtype=float)
    vals = vals.reshape(count, 3) if kind == "vector" else vals
    if count != n_cells:
        raise CFDError(f"{path}: field has {count} values but the mesh has {n_cells} cells")
    return vals


def write_internal_field(path: Path, values: np.ndarray) -> None:
    """Replace the ``internalField`` of an ASCII field file with the cell values ``(C,)`` or ``(C, 3)``."""
    text = path.read_text()
    vals = np.asarray(values, dtype=float)
    if vals.ndim == 1:
        body = "\n".join(f"{v:.10g}" for v in vals)
        entry = f"internalField   nonuniform List<scalar> {len(vals)}\n(\n{body}\n)\n;"
    else:
        body = "\n".join(f"({a:.10g} {b:.10g} {c:.10g})" for a, b, c in vals[:, :3])
        entry = f"internalField   nonuniform List<vector> {len(vals)}\n(\n{body}\n)\n;"
    new, n = re.subn(r"internalField\s+uniform[^;]*;", lambda _m: entry, text, count=1)
    if n != 1:
        raise CFDError(f"{path}: no uniform internalField to replace")
    path.write_text(new)


class ForceCoefficientTail:
    """Incremental reader of a running case's forceCoeffs output: each :meth:`read` parses only the
    lines written since the last one (re-parsing a 50,000-line file every second cost a good part of a core)."""

    def __init__(self, case: Path) -> None:
        self.case = Path(case)
        self._offsets: dict[Path, int] = {}
        self._names: list[str] | None = None
        self._rows: list[list[float]] = []

    def _files(self) -> list[Path]:
        root = self.case / "postProcessing" / "forceCoeffs"
        files = sorted(root.glob("*/coefficient*.dat"), key=lambda p: float(p.parent.name))
        return files + sorted(root.glob("*/forceCoeffs*.dat"), key=lambda p: float(p.parent.name))

    def read(self) -> dict[str, np.ndarray]:
        for f in self._files():
            start = self._offsets.get(f, 0)
            try:
                with open(f, "rb") as fh:
                    fh.seek(start)
                    chunk = fh.read()
            except OSError:
                continue
            end = chunk.rfind(b"\n") + 1  # only complete lines; a half-written one waits for the next read
            self._offsets[f] = start + end
            for line in chunk[:end].decode(errors="replace").splitlines():
                if line.startswith("#"):
                    parts = line[1:].split()
                    if parts and parts[0] == "Time":
                        self._names = parts
                    continue
                vals = line.split()
                if self._names and len(vals) == len(self._names):
                    try:
                        self._rows.append([float(v) for v in vals])
                    except ValueError:
                        continue
        if not self._names or not self._rows:
            return {}
        arr = np.array(self._rows)
        return {n: arr[:, k] for k, n in enumerate(self._names)}


def read_force_coefficients(case: Path) -> dict[str, np.ndarray]:
    """Concatenated ``forceCoeffs`` history: arrays keyed ``Time``, ``Cd``, ``Cl``, ``Cm``, ..."""
    files = sorted((case / "postProcessing" / "forceCoeffs").glob("*/coefficient*.dat"),
                   key=lambda p: float(p.parent.name))  # fmt: skip
    files += sorted((case / "postProcessing" / "forceCoeffs").glob("*/forceCoeffs*.dat"),
                    key=lambda p: float(p.parent.name))  # fmt: skip
    names: list[str] | None = None
    rows: list[list[float]] = []
    for f in files:
        for line in f.read_text().splitlines():
            if line.startswith("#"):
                parts = line[1:].split()
                if parts and parts[0] == "Time":
                    names = parts
                continue
            vals = line.split()
            if names and len(vals) == len(names):
                try:
                    rows.append([float(v) for v in vals])
                except ValueError:
                    continue  # a half-written last line
    if not names or not rows:
        return {}
    arr = np.array(rows)
    return {n: arr[:, k] for k, n in enumerate(names)}


_RES = re.compile(r"Solving for (\w+), Initial residual = ([-+0-9.eE]+|nan)")


def read_residuals(log: str) -> dict[str, list[float]]:
    """First initial residual of each solved field per iteration, from a solver log."""
    out: dict[str, list[float]] = {}
    for block in re.split(r"(?m)^Time = ", log)[1:]:
        seen: set[str] = set()
        for name, val in _RES.findall(block):
            if name not in seen:
                out.setdefault(name, []).append(float(val))
                seen.add(name)
    return out


def openfoam_build(log: str) -> str:
    """The OpenFOAM build string from a log header (e.g. ``OPENFOAM=1912``)."""
    m = re.search(r"Build\s*:\s*(.+)", log)
    return m.group(1).strip() if m else "unknown"


def latest_fields(case: Path, names: list[str], n_cells: int) -> tuple[float, dict[str, np.ndarray]] | None:
    """The last written solution of a case (time > 0): ``(time, {name: cell values})``, or None.

    A time folder is used only when every field in ``names`` is in it (a run killed while writing leaves
    a partial folder, which is skipped for the previous one).
    """
    for t, folder in reversed(time_dirs(case) if case.is_dir() else []):
        if t > 0 and all((folder / n).is_file() for n in names):
            try:
                return t, {n: read_internal_field(folder / n, n_cells) for n in names}
            except CFDError:
                continue
    return None
