"""Triangulate the region between a fixed inner polygon and a farfield circle with gmsh."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from aero_opt.errors import MeshError


def triangulate_ring(inner: np.ndarray, inner_sizes: np.ndarray, center: tuple[float, float], radius: float,
                     outer_size: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Triangles between a closed polygon and a circle.

    The polygon's points are kept exactly (each polygon edge is one mesh edge);
    gmsh (Frontal-Delaunay) fills the ring with sizes interpolated from
    ``inner_sizes`` to ``outer_size``.

    Args:
        inner: ``(m, 2)`` closed polygon (last point joins the first).
        inner_sizes: ``(m,)`` target element size at each polygon point.
        center: Circle centre.
        radius: Circle radius.
        outer_size: Target element size on the circle.

    Returns:
        ``vertices (N, 2)``, ``triangles (T, 3)`` and ``inner_index (m,)``, the
        vertex index of each polygon point; farfield vertices are those at
        ``radius`` from ``center``.
    """
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 0)
        gmsh.option.setNumber("Mesh.RandomSeed", seed)
        gmsh.model.add("ring")
        geo = gmsh.model.geo
        pin = [geo.addPoint(x, y, 0.0, float(h)) for (x, y), h in zip(inner, inner_sizes)]
        lin = [geo.addLine(pin[k], pin[(k + 1) % len(pin)]) for k in range(len(pin))]
        n_out = max(8, int(np.ceil(2 * np.pi * radius / outer_size)))
        ang = np.linspace(0.0, 2 * np.pi, n_out, endpoint=False)
        pout = [geo.addPoint(center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), 0.0, outer_size) for a in ang]
        cen = geo.addPoint(center[0], center[1], 0.0, outer_size)
        lout = [geo.addCircleArc(pout[k], cen, pout[(k + 1) % n_out]) for k in range(n_out)]
        loop_in = geo.addCurveLoop(lin)
        loop_out = geo.addCurveLoop(lout)
        geo.addPlaneSurface([loop_out, loop_in])
        geo.synchronize()
        for ln in lin:
            gmsh.model.mesh.setTransfiniteCurve(ln, 2)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.model.mesh.generate(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        etypes, _, enodes = gmsh.model.mesh.getElements(2)
    finally:
        gmsh.finalize()
    xy = coords.reshape(-1, 3)[:, :2]
    index = np.full(int(tags.max()) + 1, -1)
    index[tags.astype(int)] = np.arange(len(tags))
    tris = [np.asarray(n, dtype=np.int64).reshape(-1, 3) for t, n in zip(etypes, enodes) if t == 2]
    if not tris:
        raise MeshError("gmsh produced no triangles")
    triangles = index[np.concatenate(tris)]
    used = np.unique(triangles)
    remap = np.full(len(xy), -1)
    remap[used] = np.arange(len(used))
    vertices = xy[used]
    triangles = remap[triangles]
    dist, inner_index = cKDTree(vertices).query(inner)
    if dist.max() > 1e-9:
        raise MeshError(f"gmsh moved an inner boundary point by {dist.max():.3g}")
    return vertices, triangles, inner_index
