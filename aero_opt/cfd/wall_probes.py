"""Wall pressure sampled while the solver runs, so that a settled run's Cp is the same average as its Cd.

A run's Cd is the verdict's average over its last window (a limit cycle's mean, a projection), not the last
iteration's value. Its surface pressure must be that average too, or a surrogate that integrates Cp to
Cd learns two different flows for one sample. An OpenFOAM ``probes`` function object samples ``p`` at the
centres of the wall faces' owner cells (the cells the snapshot's surface pressure is read from) every
:data:`EVERY` iterations into ``postProcessing/wallProbes/<start>/p``; :func:`window_mean` averages the
rows of the last window.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import DEFAULT_SPAN, extrude

#: Sampling interval of the wall pressure, iterations (the stop rule's trend reads Cd at this spacing too).
EVERY = 50
NAME = "wallProbes"


def owner_centres(mesh: Mesh) -> np.ndarray:
    """Centres ``(F, 3)`` of the owner cells of the wall faces, in the order of ``extrude(mesh).side_faces``,
    at mid-span (a probe there lies inside its cell: the centroid of a convex cell)."""
    _, owners = extrude(mesh).side_faces("airfoil")
    xy = np.array([mesh.vertices[mesh.cell(int(c))].mean(axis=0) for c in owners])
    return np.column_stack([xy, np.full(len(xy), 0.5 * DEFAULT_SPAN)])


def probes_function(mesh: Mesh) -> str:
    """The ``controlDict`` function object that samples ``p`` at :func:`owner_centres` every :data:`EVERY`
    iterations."""
    pts = "\n".join(f"            ({x:.12g} {y:.12g} {z:.12g})" for x, y, z in owner_centres(mesh))
    return (f"{NAME}\n    {{\n        type            probes;\n        libs            (\"libsampling.so\");\n"
            f"        writeControl    timeStep;\n        writeInterval   {EVERY};\n        fields          (p);\n"
            f"        probeLocations\n        (\n{pts}\n        );\n    }}")  # fmt: skip


def read_probes(case: Path, field: str = "p") -> tuple[np.ndarray, np.ndarray]:
    """Iterations ``(T,)`` and sampled values ``(T, F)`` of ``field`` (every start time's file, in order;
    empty arrays when there are none)."""
    rows: list[list[float]] = []
    for start in sorted((case / "postProcessing" / NAME).glob("*"), key=lambda p: float(p.name)):
        path = start / field
        if not path.is_file():
            continue
        for line in path.read_text().splitlines():
            if line.strip() and not line.lstrip().startswith("#"):
                rows.append([float(v) for v in line.split()])
    if not rows or len({len(r) for r in rows}) != 1:
        return np.zeros(0), np.zeros((0, 0))
    a = np.asarray(rows)
    return a[:, 0], a[:, 1:]


def window_mean(case: Path, last: int, window: int, n_faces: int) -> tuple[np.ndarray, int] | None:
    """Mean ``(F,)`` of the wall pressure samples over iterations ``(last - window, last]`` and how many
    samples it holds; ``None`` without samples there, or when the file does not hold ``n_faces`` probes."""
    it, values = read_probes(case)
    if values.ndim != 2 or values.shape[1] != n_faces:
        return None
    keep = (it > last - window) & (it <= last)
    if not keep.any():
        return None
    return values[keep].mean(axis=0), int(keep.sum())
