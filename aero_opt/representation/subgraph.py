"""Vertex subsets on which the 4-layer graph network must run."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from aero_opt.mesh.model import Mesh


def adjacency(mesh: Mesh) -> sp.csr_matrix:
    e = mesh.edges
    n = mesh.n_vertices
    a = sp.coo_matrix((np.ones(2 * len(e)), (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))
    return a.tocsr()


def k_hop(mesh: Mesh, seeds: np.ndarray, hops: int) -> np.ndarray:
    """Sorted vertex indices within ``hops`` edges of ``seeds``."""
    a = adjacency(mesh)
    mask = np.zeros(mesh.n_vertices, bool)
    mask[seeds] = True
    frontier = mask.copy()
    for _ in range(hops):
        frontier = (a @ frontier.astype(float)) > 0
        frontier &= ~mask
        mask |= frontier
    return np.flatnonzero(mask)
