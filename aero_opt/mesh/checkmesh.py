"""Run OpenFOAM's real ``checkMesh`` and parse its report into the Table 1 metrics."""

from __future__ import annotations

import re
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

from aero_opt.errors import CFDError
from aero_opt.mesh.io.openfoam import write_openfoam_case
from aero_opt.mesh.model import Mesh
from aero_opt.openfoam_env import run_openfoam

_NUM = r"([-+0-9.eE]+|nan|inf)"


@dataclass(frozen=True)
class CheckMeshReport:
    """What ``checkMesh`` printed, as numbers (absent counts are 0)."""

    mesh_ok: bool
    failed_checks: int
    E1: int
    E2: int
    E3: int
    E4: int
    Q1: float
    Q2: float
    Q3: float
    Q4: int
    max_aspect_ratio: float
    n_cells: int
    text: str

    def to_dict(self, with_text: bool = False) -> dict:
        d = asdict(self)
        if not with_text:
            d.pop("text")
        return d


def _find(pattern: str, text: str, default: str | None = None) -> str | None:
    m = re.search(pattern, text)
    return m.group(1) if m else default


def parse_checkmesh(text: str) -> CheckMeshReport:
    """Parse a checkMesh log (v1912 wording)."""
    if "Checking geometry" not in text:
        raise CFDError("checkMesh output has no geometry section; did it run?")
    failed = _find(r"Failed (\d+) mesh checks", text)
    q1 = _find(r"Max skewness = " + _NUM, text)
    q2 = _find(r"Mesh non-orthogonality Max: " + _NUM, text)
    q3 = _find(r"Mesh non-orthogonality Max: \S+ average: " + _NUM, text)
    ar = _find(r"Max aspect ratio = " + _NUM, text) or _find(r"Max aspect ratio: " + _NUM, text)
    if q1 is None or ar is None:
        raise CFDError("checkMesh output lacks the skewness or aspect-ratio line")
    return CheckMeshReport(
        mesh_ok="Mesh OK." in text,
        failed_checks=int(failed or 0),
        E1=int(_find(r"Number of negative volume cells: (\d+)", text, "0")),
        E2=int(_find(r"Error in face pyramids: (\d+) faces", text, "0")),
        E3=int(_find(r"(\d+) highly skew faces detected", text, "0")),
        E4=int(_find(r"Number of non-orthogonality errors: (\d+)", text, "0")),
        Q1=float(q1),
        Q2=float(q2) if q2 else 0.0,
        Q3=float(q3) if q3 else 0.0,
        Q4=int(_find(r"Number of severely non-orthogonal \(> [0-9.]+ degrees\) faces: (\d+)", text, "0")),
        max_aspect_ratio=float(ar),
        n_cells=int(_find(r"\n\s+cells:\s+(\d+)", text, "0")),
        text=text,
    )


def run_checkmesh(target: Mesh | str | Path, timeout: float = 600.0) -> CheckMeshReport:
    """Run ``checkMesh`` on an OpenFOAM case folder, or on a :class:`Mesh` written to a temporary case."""
    if isinstance(target, Mesh):
        with tempfile.TemporaryDirectory(prefix="aero-opt-checkmesh-") as tmp:
            write_openfoam_case(target, tmp)
            return parse_checkmesh(run_openfoam(["checkMesh"], Path(tmp), timeout=timeout))
    case = Path(target)
    if not (case / "constant" / "polyMesh" / "faces").exists():
        raise CFDError(f"{case}: not an OpenFOAM case (no constant/polyMesh/faces)")
    return parse_checkmesh(run_openfoam(["checkMesh"], case, timeout=timeout))
