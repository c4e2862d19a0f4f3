"""Map a converged cell solution from one mesh onto another (grid sequencing).

``run_cfd(initial_fields=...)`` needs one value per cell of the target mesh. Meshes
decoded from one template share its cell order, so their fields pass through as they
are; a different mesh (a refinement study: ``coarse`` -> ``default`` -> ``tm-a``) needs
the solution interpolated. The steady answer does not depend on the start, only the
number of iterations does, so nearest-cell-centre transfer is enough.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from aero_opt.errors import CFDError
from aero_opt.mesh.model import Mesh


def cell_centres(mesh: Mesh) -> np.ndarray:
    """``(C, 2)`` vertex-average centre of every cell."""
    sums = np.add.reduceat(mesh.vertices[mesh.cell_vertices], mesh.cell_offsets[:-1], axis=0)
    return sums / mesh.cell_sizes[:, None]


def map_cell_fields(source: Mesh, fields: dict[str, np.ndarray], target: Mesh, k: int = 4) -> dict[str, np.ndarray]:
    """Transfer cell fields from ``source`` to ``target`` by inverse-distance weighting.

    Args:
        source: Mesh the fields live on.
        fields: Cell fields by name, ``(C_s,)`` or ``(C_s, d)``.
        target: Mesh to map onto.
        k: Number of nearest source cell centres averaged per target cell.

    Returns:
        The same names with ``(C_t,)`` or ``(C_t, d)`` arrays.
    """
    src, dst = cell_centres(source), cell_centres(target)
    for name, values in fields.items():
        if len(values) != source.n_cells:
            raise CFDError(f"field '{name}' has {len(values)} values but the source mesh '{source.name}' has "
                           f"{source.n_cells} cells")  # fmt: skip
    k = max(1, min(k, source.n_cells))
    dist, idx = cKDTree(src).query(dst, k=k)
    dist, idx = dist.reshape(len(dst), k), idx.reshape(len(dst), k)
    w = 1.0 / np.maximum(dist, 1e-12)
    w /= w.sum(axis=1, keepdims=True)
    out = {}
    for name, values in fields.items():
        v = np.asarray(values, dtype=np.float64)
        gathered = v[idx]  # (C_t, k) or (C_t, k, d)
        out[name] = np.einsum("ck,ck...->c...", w, gathered)
    return out
