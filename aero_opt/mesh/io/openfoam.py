"""Write a mesh as an OpenFOAM case (``constant/polyMesh`` plus a minimal ``system``)."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import DEFAULT_SPAN, PolyMesh, extrude

_BANNER = """/*--------------------------------*- C++ -*----------------------------------*\\
  =========                 |
  \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\\\    /   O peration     | Written by aero-opt
    \\\\  /    A nd           |
     \\\\/     M anipulation  |
\\*---------------------------------------------------------------------------*/
"""


def foam_header(cls: str, obj: str, location: str = "", note: str = "") -> str:
    """A FoamFile header for an ASCII dictionary or list file."""
    loc = f'    location    "{location}";\n' if location else ""
    nt = f'    note        "{note}";\n' if note else ""
    return (
        f"{_BANNER}FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       {cls};\n"
        f"{loc}{nt}    object      {obj};\n}}\n// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
    )


def _label_list(values: np.ndarray) -> str:
    return f"{len(values)}\n(\n" + "\n".join(map(str, values.tolist())) + "\n)\n"


def write_polymesh(poly: PolyMesh, folder: Path) -> None:
    """Write ``points``, ``faces``, ``owner``, ``neighbour`` and ``boundary`` into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    loc = "constant/polyMesh"
    pts = "\n".join(f"({x!r} {y!r} {z!r})" for x, y, z in poly.points.tolist())
    (folder / "points").write_text(foam_header("vectorField", "points", loc) + f"{len(poly.points)}\n(\n{pts}\n)\n")
    faces = "\n".join(f"{len(f)}({' '.join(map(str, f.tolist()))})" for f in poly.faces())
    (folder / "faces").write_text(foam_header("faceList", "faces", loc) + f"{poly.n_faces}\n(\n{faces}\n)\n")
    note = f"nPoints:{len(poly.points)}  nCells:{poly.n_cells}  nFaces:{poly.n_faces}  nInternalFaces:{poly.n_internal_faces}"
    (folder / "owner").write_text(foam_header("labelList", "owner", loc, note) + _label_list(poly.owner))
    (folder / "neighbour").write_text(foam_header("labelList", "neighbour", loc, note) + _label_list(poly.neighbour))
    body = f"{len(poly.patches)}\n(\n"
    for p in poly.patches:
        group = "\n        inGroups        1(wall);" if p.type == "wall" else ""
        body += f"    {p.name}\n    {{\n        type            {p.type};{group}\n        nFaces          {p.size};\n        startFace       {p.start};\n    }}\n"
    (folder / "boundary").write_text(foam_header("polyBoundaryMesh", "boundary", loc) + body + ")\n")


_CONTROL_DICT = """application     checkMesh;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
writeFormat     ascii;
writePrecision  12;
"""

_FV_SCHEMES = """ddtSchemes { default steadyState; }
gradSchemes { default Gauss linear; }
divSchemes { default none; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
"""

_FV_SOLUTION = "solvers {}\n"


def write_openfoam_case(mesh: Mesh, case: str | Path, span: float = DEFAULT_SPAN) -> Path:
    """Write ``mesh`` as an OpenFOAM case folder, replacing any mesh there atomically.

    The case has ``constant/polyMesh`` (one cell thick; patches ``airfoil``
    wall, ``farfield`` patch, ``frontAndBack`` empty) and a minimal ``system``
    so that ``checkMesh -case`` runs.
    """
    case = Path(case)
    case.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".polyMesh.", dir=case))
    try:
        write_polymesh(extrude(mesh, span), tmp)
        target = case / "constant" / "polyMesh"
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    system = case / "system"
    system.mkdir(exist_ok=True)
    for name, cls, body in (("controlDict", "dictionary", _CONTROL_DICT), ("fvSchemes", "dictionary", _FV_SCHEMES),
                            ("fvSolution", "dictionary", _FV_SOLUTION)):  # fmt: skip
        path = system / name
        if not path.exists():
            path.write_text(foam_header(cls, name, "system") + body)
    return case
