"""Hybrid template: quadrilateral wall layers plus gmsh triangles (like the paper's TM-B).

The layers are marched from the wall along smoothed vertex normals; near the
sharp trailing edge the normals are relaxed so that the layer fans around it
instead of folding. Gmsh fills the ring between the last layer and a farfield
circle with triangles.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from aero_opt.mesh.model import Mesh, mesh_from_cells
from aero_opt.mesh.templates.gmsh_fill import triangulate_ring
from aero_opt.mesh.templates.grading import geometric
from aero_opt.mesh.templates.surface import surface_loop


@dataclass(frozen=True)
class HybridSpec:
    """Sizes of the hybrid template (lengths in chords)."""

    n_surface: int = 240
    le_spacing: float = 2.0e-3
    te_spacing: float = 2.0e-3
    surface_growth: float = 0.1
    n_layers: int = 24
    first_cell: float = 1.0e-4
    layer_thickness: float = 0.02
    te_first_cell: float = 8.0e-4  # first layer height at the trailing-edge point
    te_first_width: float = 0.02  # arc length over which it relaxes to first_cell
    te_relax: float = 0.06  # arc length over which normals are smoothed at the trailing edge
    radius: float = 20.0  # farfield circle about (0.5, 0)
    outer_size: float = 3.0
    move_radius: float = 1.5  # deformation area: within this distance of mid-chord
    airfoil: str = "0012"


def _vertex_normals(loop: np.ndarray) -> np.ndarray:
    """Outward unit normals ``(m, 2)`` of a counter-clockwise closed loop (edge-normal average)."""
    e = np.roll(loop, -1, axis=0) - loop
    en = np.column_stack([e[:, 1], -e[:, 0]])
    en /= np.linalg.norm(en, axis=1, keepdims=True)
    n = en + np.roll(en, 1, axis=0)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _relaxed_normals(loop: np.ndarray, te_relax: float, iterations: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Normals ``(m, 2)`` smoothed near the trailing edge, and arc distance to it ``(m,)``."""
    n = _vertex_normals(loop)
    seg = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg[1:])])
    to_te = np.minimum(arc, arc[-1] + seg[0] - arc)
    w = 0.5 * np.exp(-((to_te / te_relax) ** 2))[:, None]
    for _ in range(iterations):
        avg = 0.5 * (np.roll(n, 1, axis=0) + np.roll(n, -1, axis=0))
        n = (1 - w) * n + w * avg
        n /= np.linalg.norm(n, axis=1, keepdims=True)
    return n, to_te


def build_hybrid(spec: HybridSpec, name: str) -> Mesh:
    """Quad wall layers and triangles beyond them."""
    loop = surface_loop(spec.n_surface, spec.le_spacing, spec.te_spacing, spec.surface_growth, spec.airfoil)
    m = len(loop)
    normals, to_te = _relaxed_normals(loop, spec.te_relax)
    # At the sharp trailing edge the layer cells fan out; thicker first layers
    # there keep the fan cells from degenerating into skewed slivers.
    w = np.exp(-((to_te / spec.te_first_width) ** 2))
    first = spec.first_cell + (spec.te_first_cell - spec.first_cell) * w
    heights = np.stack([geometric(spec.layer_thickness, spec.n_layers + 1, f) for f in first], axis=1)
    layers = loop[None] + heights[:, :, None] * normals[None]  # (L+1, m, 2)
    outer = layers[-1]
    seg = np.linalg.norm(outer - np.roll(outer, 1, axis=0), axis=1)
    sizes = 0.5 * (seg + np.roll(seg, -1))
    tri_v, tris, outer_idx = triangulate_ring(outer, sizes, (0.5, 0.0), spec.radius, spec.outer_size)

    n_quad_v = spec.n_layers * m  # layers 0..L-1; layer L is shared with the triangles
    quad_ids = np.arange(n_quad_v).reshape(spec.n_layers, m)
    ids = np.vstack([quad_ids, n_quad_v + outer_idx[None]])
    vertices = np.vstack([layers[:-1].reshape(-1, 2), tri_v])
    a, b = ids[:-1], np.roll(ids[:-1], -1, axis=1)
    c, d = np.roll(ids[1:], -1, axis=1), ids[1:]
    quads = np.stack([a, b, c, d], axis=-1).reshape(-1, 4)
    cells = list(quads) + list(tris + n_quad_v)

    r = np.linalg.norm(tri_v - (0.5, 0.0), axis=1)
    farfield = n_quad_v + np.flatnonzero(np.abs(r - spec.radius) < 1e-6 * spec.radius)
    movable = np.linalg.norm(vertices - (0.5, 0.0), axis=1) < spec.move_radius
    movable[farfield] = False
    meta = {"generator": "hybrid", **asdict(spec)}
    return mesh_from_cells(vertices, cells, surface=np.arange(m), farfield=farfield, movable=movable, name=name, meta=meta)
