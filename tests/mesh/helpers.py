"""Small meshes with known geometry for the mesh tests."""

from __future__ import annotations

import numpy as np

from aero_opt.mesh.model import Mesh, mesh_from_cells


def annulus(ni: int = 40, nj: int = 10, noise: float = 0.0, seed: int = 0) -> Mesh:
    """Quad O-grid between circles r = 0.5 (the 'surface') and r = 5."""
    th = np.linspace(0, 2 * np.pi, ni, endpoint=False)
    r = np.geomspace(0.5, 5, nj)
    v = np.array([[rr * np.cos(t), rr * np.sin(t)] for rr in r for t in th])
    if noise:
        v[ni:-ni] += np.random.default_rng(seed).normal(scale=noise, size=v[ni:-ni].shape)
    cells = [[j * ni + i, j * ni + (i + 1) % ni, (j + 1) * ni + (i + 1) % ni, (j + 1) * ni + i]
             for j in range(nj - 1) for i in range(ni)]  # fmt: skip
    return mesh_from_cells(v, cells, surface=np.arange(ni), farfield=np.arange((nj - 1) * ni, nj * ni),
                           movable=np.ones(len(v), bool), name="annulus")  # fmt: skip


def folded(mesh: Mesh, count: int = 3, seed: int = 0) -> Mesh:
    """Push ``count`` interior vertices across a neighbour to fold cells."""
    rng = np.random.default_rng(seed)
    v = mesh.vertices.copy()
    inner = np.setdiff1d(np.flatnonzero(mesh.movable), np.concatenate([mesh.surface, mesh.farfield]))
    edges = mesh.edges
    for k in rng.choice(inner, size=count, replace=False):
        nbrs = np.concatenate([edges[edges[:, 0] == k, 1], edges[edges[:, 1] == k, 0]])
        v[k] = v[k] + 1.8 * (v[nbrs[0]] - v[k])
    return mesh.with_vertices(v, name=f"{mesh.name}-folded")
