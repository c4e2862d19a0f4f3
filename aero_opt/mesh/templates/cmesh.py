"""Structured quadrilateral C-mesh around NACA 0012 (like the paper's TM-A).

The inner boundary is the wake cut (lower branch), the airfoil (trailing edge,
lower surface, leading edge, upper surface, trailing edge) and the wake cut
(upper branch); the outer boundary is a half circle about the trailing edge
joined to straight lines and the outflow plane. Grid lines leave the wall
orthogonally (cubic Hermite curves) and are clustered geometrically from a
first cell height fit for low-Re RANS (y+ of order 1 at Re = 1e5).

The grid out to ``radius`` chords is the *inner block*, the part a mesh representation decodes on.
A ``farfield`` beyond it adds an *outer block* of straight grid lines (radial about the trailing
edge, vertical over the wake, and wake columns out to the new outflow plane) whose spacing continues
the inner block's growth. The inner block's vertices keep their numbers (they come first, in the
order of the inner block alone) and its cells come first, so a representation decodes the same
vertices whatever the farfield: the farfield can move without retraining anything on the template.
Transonic Euler drag needs the distance: on NACA 0012 at Mach 0.85 a farfield at 20 c costs
about 22 drag counts against 100 c (``benchmarks/results/farfield.md``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from aero_opt.errors import MeshError
from aero_opt.mesh.model import Mesh
from aero_opt.mesh.templates.grading import geometric
from aero_opt.mesh.templates.surface import surface_loop


@dataclass(frozen=True)
class CMeshSpec:
    """Size and grading of a C-mesh (lengths in chords)."""

    n_surface: int = 260  # airfoil surface vertices (closed loop)
    n_wake: int = 55  # wake-cut vertices behind the trailing edge
    n_normal: int = 78  # vertex rows from the wall to the farfield
    first_cell: float = 1.0e-4  # wall-normal height of the first cell
    radius: float = 20.0  # inner block: half-circle radius about the trailing edge
    wake_length: float = 20.0  # inner block: trailing edge to its outflow plane
    farfield: float = 100.0  # outer boundary (half circle and outflow plane) in chords from the trailing edge
    le_spacing: float = 1.5e-3  # target surface spacing at the leading edge
    te_spacing: float = 2.0e-3  # target surface spacing at the trailing edge
    surface_growth: float = 0.08  # surface spacing growth per unit arc length, relative
    max_wake_aspect: float = 150.0  # cap on streamwise/normal spacing of first wake cells
    te_blend: float = 0.1  # arc length over which wall normals turn to the wake-cut vertical
    wall_tangent: float = 0.25  # Hermite tangent at the wall, relative to the line's chord
    move_distance: float = 0.25  # deformation area: grid-line distance from the wall
    move_wake: float = 0.5  # deformation area length behind the trailing edge
    airfoil: str = "0012"


def _normals(points: np.ndarray) -> np.ndarray:
    """Unit normals to the left of an open polyline's direction, central differences ``(n, 2)``."""
    t = np.gradient(points, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return np.column_stack([-t[:, 1], t[:, 0]])


def build_cmesh(spec: CMeshSpec, name: str) -> Mesh:
    """Generate the C-mesh for ``spec``."""
    loop = surface_loop(spec.n_surface, spec.le_spacing, spec.te_spacing, spec.surface_growth, spec.airfoil)
    ns, nw, nj = spec.n_surface, spec.n_wake, spec.n_normal
    # C order along the inner boundary: TE, lower surface, LE, upper surface, TE.
    foil_c = np.vstack([loop[:1], loop[1:][::-1], loop[:1]])
    ds_te = 0.5 * (np.linalg.norm(foil_c[1] - foil_c[0]) + np.linalg.norm(foil_c[-2] - foil_c[-1]))
    wx = 1.0 + geometric(spec.wake_length, nw + 1, ds_te)
    wake = np.column_stack([wx[1:], np.zeros(nw)])
    inner = np.vstack([wake[::-1], foil_c, wake])
    ni = len(inner)
    i_te1, i_te2 = nw, nw + ns

    normals = np.empty_like(inner)
    normals[:i_te1] = (0.0, -1.0)
    normals[i_te2 + 1 :] = (0.0, 1.0)
    # The airfoil runs clockwise in C order, so the left normal points into the fluid.
    foil_n = _normals(foil_c)
    # Near the trailing edge the wall normals lean downstream and would cross the
    # wake lines; turn them smoothly towards the vertical of the wake cut.
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(foil_c, axis=0), axis=1))])
    to_te = np.minimum(arc, arc[-1] - arc)
    w = np.exp(-((to_te / spec.te_blend) ** 2))[:, None]
    vertical = np.where(np.arange(ns + 1)[:, None] < (ns + 1) / 2, [[0.0, -1.0]], [[0.0, 1.0]])
    foil_n = (1 - w) * foil_n + w * vertical
    foil_n /= np.linalg.norm(foil_n, axis=1, keepdims=True)
    normals[i_te1 : i_te2 + 1] = foil_n

    # Outer boundary: straight lines under/over the wake, half circle about (1, 0).
    outer = np.empty_like(inner)
    sigma = arc / arc[-1]
    # Farfield wake spacing starts at the half circle's spacing next to its end.
    ds_circle = np.pi * spec.radius * 0.5 * (sigma[1] + 1 - sigma[-2])
    ox = 1.0 + geometric(spec.wake_length, nw + 1, ds_circle)[1:]
    outer[:i_te1] = np.column_stack([ox[::-1], np.full(nw, -spec.radius)])
    outer[i_te2 + 1 :] = np.column_stack([ox, np.full(nw, spec.radius)])
    phi = -0.5 * np.pi - np.pi * sigma
    outer[i_te1 : i_te2 + 1] = np.column_stack([1.0 + spec.radius * np.cos(phi), spec.radius * np.sin(phi)])

    # First cell height: wall value, growing in the wake so that aspect ratios stay bounded.
    ds_stream = np.linalg.norm(np.gradient(inner, axis=0), axis=1)
    first = np.maximum(spec.first_cell, ds_stream / spec.max_wake_aspect)
    first[i_te1 : i_te2 + 1] = spec.first_cell

    grid = np.empty((nj, ni, 2))
    tau = np.linspace(0.0, 1.0, 801)[:, None]
    h00, h10, h01, h11 = 2 * tau**3 - 3 * tau**2 + 1, tau**3 - 2 * tau**2 + tau, -2 * tau**3 + 3 * tau**2, tau**3 - tau**2
    for i in range(ni):
        p, q, n = inner[i], outer[i], normals[i]
        chord = np.linalg.norm(q - p)
        curve = h00 * p + h10 * (spec.wall_tangent * chord * n) + h01 * q + h11 * (q - p)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
        sj = geometric(s[-1], nj, first[i])
        grid[:, i, 0] = np.interp(sj, s, curve[:, 0])
        grid[:, i, 1] = np.interp(sj, s, curve[:, 1])
    grid[0] = inner
    inner_block = np.zeros(grid.shape[:2], bool)
    inner_block[:] = True
    if spec.farfield > spec.radius:
        grid, inner_block, w = _outer_block(grid, spec)
        i_te1, i_te2 = i_te1 + w, i_te2 + w
    elif spec.farfield < spec.radius:
        raise MeshError(f"C-mesh farfield {spec.farfield:g} c lies inside its inner block ({spec.radius:g} c)")
    return _assemble(grid, inner_block, spec, name, i_te1, i_te2)


def _rows_for(length: float, first: float, ratio: float) -> int:
    """Fewest geometric intervals over ``length`` from ``first`` whose growth ratio is at most ``ratio``."""
    n = 1
    while first * n < length and first * (ratio ** n - 1) / (ratio - 1) < length:
        n += 1
    return n


def _outer_block(grid: np.ndarray, spec: CMeshSpec) -> tuple[np.ndarray, np.ndarray, int]:
    """The inner block ``(nj, ni, 2)`` grown out to ``spec.farfield``.

    Returns the full grid ``(nj + m, ni + 2 w, 2)``, the mask of the inner block's nodes in it and ``w``,
    the wake columns added at each end.
    """
    nj, ni, _ = grid.shape
    ext = spec.farfield - spec.radius
    # Rows: straight lines from the inner block's outer row, radial about (1, 0) on the half circle and
    # vertical over the wake, with the inner block's last wall-normal growth ratio.
    last = np.linalg.norm(grid[-1] - grid[-2], axis=1)
    ratio = max(float(np.median(last / np.linalg.norm(grid[-2] - grid[-3], axis=1))), 1.02)
    m = _rows_for(ext, float(np.median(last)), ratio)
    p = grid[-1]
    direction = p - np.array([1.0, 0.0])
    wake = np.abs(np.abs(p[:, 1]) - spec.radius) < 1e-9 * spec.radius
    direction[wake] = np.column_stack([np.zeros(wake.sum()), np.sign(p[wake, 1])])
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    rows = np.empty((m, ni, 2))
    for i in range(ni):
        t = geometric(ext, m + 1, last[i])[1:]
        rows[:, i] = p[i] + t[:, None] * direction[i]
    full = np.concatenate([grid, rows])
    # Wake columns beyond the inner block's outflow plane x = 1 + wake_length: vertical lines with the
    # end columns' y distribution, x growing with the wake cut's last ratio.
    dx = abs(grid[0, 0, 0] - grid[0, 1, 0])
    wratio = max(dx / abs(grid[0, 1, 0] - grid[0, 2, 0]), 1.02)
    x_end = 1.0 + spec.farfield
    w = _rows_for(x_end - full[0, 0, 0], dx, wratio)
    xs = full[0, 0, 0] + geometric(x_end - full[0, 0, 0], w + 1, dx)[1:]
    lower = np.stack([np.column_stack([np.full(len(full), x), full[:, 0, 1]]) for x in xs[::-1]], axis=1)
    upper = np.stack([np.column_stack([np.full(len(full), x), full[:, -1, 1]]) for x in xs], axis=1)
    out = np.concatenate([lower, full, upper], axis=1)
    mask = np.zeros(out.shape[:2], bool)
    mask[:nj, w : w + ni] = True
    return out, mask, w


def _assemble(grid: np.ndarray, inner_block: np.ndarray, spec: CMeshSpec, name: str, i_te1: int,
              i_te2: int) -> Mesh:  # fmt: skip
    nj, ni, _ = grid.shape
    gid = np.arange(nj * ni).reshape(nj, ni)
    # Merge the upper wake branch and second TE copy onto the lower branch at the wall row.
    gid[0, i_te2:] = gid[0, : i_te1 + 1][::-1]
    used = np.unique(gid)
    # The inner block's vertices first, in their row-major order, then the outer block's.
    outer = ~inner_block.reshape(-1)[used]
    used = np.concatenate([used[~outer], used[outer]])
    remap = np.full(nj * ni, -1)
    remap[used] = np.arange(len(used))
    vid = remap[gid]
    vertices = grid.reshape(-1, 2)[used]

    a, b = vid[:-1, :-1], vid[:-1, 1:]
    c, d = vid[1:, 1:], vid[1:, :-1]
    quads = np.stack([a, b, c, d], axis=-1).reshape(-1, 4)
    cell_inner = (inner_block[:-1, :-1] & inner_block[1:, 1:]).reshape(-1)
    quads = np.concatenate([quads[cell_inner], quads[~cell_inner]])

    # Selig order: TE, upper surface, LE, lower surface.
    surface = np.concatenate([[vid[0, i_te1]], vid[0, i_te1 + 1 : i_te2][::-1]])
    farfield = np.unique(np.concatenate([vid[-1], vid[:, 0], vid[:, -1]]))
    movable = np.zeros(len(vertices), bool)
    near = np.linalg.norm(grid - grid[:1], axis=-1) <= spec.move_distance
    in_x = grid[..., 0] <= 1.0 + spec.move_wake
    movable[vid[near & in_x]] = True
    movable[farfield] = False
    meta = {"generator": "cmesh", **asdict(spec)}
    return Mesh(vertices, quads.ravel(), np.arange(0, 4 * len(quads) + 1, 4), surface, farfield, movable, name, meta)
