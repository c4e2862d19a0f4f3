"""Gmsh triangular template meshes like the paper's TM-D1 and TM-D2 (Fig. 11)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from aero_opt.mesh.model import Mesh, mesh_from_cells
from aero_opt.mesh.templates.gmsh_fill import triangulate_ring
from aero_opt.mesh.templates.surface import surface_loop


@dataclass(frozen=True)
class TriSpec:
    """Sizes of a triangular template (lengths in chords)."""

    n_surface: int = 60
    le_spacing: float = 0.01
    te_spacing: float = 0.02
    surface_growth: float = 0.3
    radius: float = 3.0  # farfield circle about (0.5, 0)
    outer_size: float = 1.0
    airfoil: str = "0012"


def build_triangular(spec: TriSpec, name: str) -> Mesh:
    """All cells are triangles; every vertex but the farfield circle is movable."""
    loop = surface_loop(spec.n_surface, spec.le_spacing, spec.te_spacing, spec.surface_growth, spec.airfoil)
    seg = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1)
    sizes = 0.5 * (seg + np.roll(seg, -1))
    vertices, tris, surf = triangulate_ring(loop, sizes, (0.5, 0.0), spec.radius, spec.outer_size)
    r = np.linalg.norm(vertices - (0.5, 0.0), axis=1)
    farfield = np.flatnonzero(np.abs(r - spec.radius) < 1e-6 * spec.radius)
    movable = np.ones(len(vertices), bool)
    movable[farfield] = False
    meta = {"generator": "gmsh-triangular", **asdict(spec)}
    return mesh_from_cells(vertices, tris, surface=surf, farfield=farfield, movable=movable, name=name, meta=meta)
