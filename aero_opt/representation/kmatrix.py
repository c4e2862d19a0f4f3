"""The sparse regularisation matrix K of the paper's Eq. 13 (L_reg = ||K v||^2).

For every vertex i of V^Com (movable, not on the airfoil or the in/outflow
boundary) and every pair (r, t) of its neighbours that is not collinear in the
template, a skewed coordinate system is built from the template edges
(Eq. 6). The finite-difference perturbations are sampled along the deformed
edges, Delta r+ = eps (v_r - v_i) / |v^_r - v^_i| and Delta t+ likewise (Eq. 12);
the negative ones are Delta r+ and Delta t+ rotated: Delta r- = R(pi - a) Delta t+,
Delta t- = R(pi + a) Delta r+, with the template angle a between the axes and
the edge normalisers frozen at the template.

With this sampling the mixed derivative of Eq. 10 vanishes identically and
every second- and fourth-order difference is a multiple of the mismatches
m_r = Delta r+ + Delta r- and m_t = Delta t+ + Delta t-, so
F_ib = -c(eps) (m_r + m_t) with c(eps) = 1/eps^2 + 2/eps^4 (Appendix B). We drop
the constant and keep, per (i, b), the 2-vector

    F_ib = (I + R(pi + a)) (v_r - v_i) / L_r + (I + R(pi - a)) (v_t - v_i) / L_t,

which is zero on the template, under translation, rotation and uniform
scaling, and grows with any change of edge-length ratios or angles. Rows are
weighted by 1 / sqrt(|V^Com| B_i) so that ||K v||^2 is Eq. 11's average.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from aero_opt.mesh.model import Mesh

_COLLINEAR_SIN = 1e-3


def _rot(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(k, 2, 2)``."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


@dataclass(frozen=True)
class RegularisationMatrix:
    """K as a sparse ``(2B, 2N)`` matrix acting on vertex positions flattened as (x0, y0, x1, y1, ...).

    Attributes:
        K: scipy CSR matrix.
        vertex_of_row: ``(2B,)`` the V^Com vertex each row belongs to.
        n_systems: B, the number of coordinate systems.
    """

    K: sp.csr_matrix
    vertex_of_row: np.ndarray
    n_systems: int

    def energy(self, vertices: np.ndarray) -> float:
        """L_reg = ||K v||^2 for positions ``(N, 2)``."""
        r = self.K @ np.asarray(vertices, dtype=float).reshape(-1)
        return float(r @ r)

    def to_torch(self, dtype=None, device=None):
        """K as a torch sparse CSR tensor."""
        import torch

        coo = self.K.tocoo()
        idx = torch.as_tensor(np.vstack([coo.row, coo.col]), dtype=torch.long)
        t = torch.sparse_coo_tensor(idx, torch.as_tensor(coo.data), coo.shape, dtype=dtype or torch.float64,
                                    device=device, check_invariants=False)  # fmt: skip
        return t.coalesce().to_sparse_csr()


def neighbour_lists(mesh: Mesh) -> list[np.ndarray]:
    """Neighbours of every vertex along mesh edges."""
    e = mesh.edges
    both = np.concatenate([e, e[:, ::-1]])
    order = np.argsort(both[:, 0], kind="stable")
    both = both[order]
    counts = np.bincount(both[:, 0], minlength=mesh.n_vertices)
    return np.split(both[:, 1], np.cumsum(counts)[:-1])


def com_vertices(mesh: Mesh) -> np.ndarray:
    """V^Com: movable vertices that are neither on the airfoil nor on the farfield."""
    mask = mesh.movable.copy()
    mask[mesh.surface] = False
    mask[mesh.farfield] = False
    return np.flatnonzero(mask)


def build_k_matrix(mesh: Mesh) -> RegularisationMatrix:
    """Assemble K for a template mesh (any polygon cells, any number of neighbours)."""
    v = mesh.vertices
    nbrs = neighbour_lists(mesh)
    com = com_vertices(mesh)
    ii, rr, tt = [], [], []
    for i in com:
        nb = nbrs[i]
        k = len(nb)
        a, b = np.triu_indices(k, 1)
        ii.append(np.full(len(a), i))
        rr.append(nb[a])
        tt.append(nb[b])
    i_idx = np.concatenate(ii)
    r_idx = np.concatenate(rr)
    t_idx = np.concatenate(tt)
    dr = v[r_idx] - v[i_idx]
    dt = v[t_idx] - v[i_idx]
    lr = np.linalg.norm(dr, axis=1)
    lt = np.linalg.norm(dt, axis=1)
    cross = dr[:, 0] * dt[:, 1] - dr[:, 1] * dt[:, 0]
    dot = np.einsum("ij,ij->i", dr, dt)
    keep = np.abs(cross) / (lr * lt) > _COLLINEAR_SIN
    i_idx, r_idx, t_idx, lr, lt = i_idx[keep], r_idx[keep], t_idx[keep], lr[keep], lt[keep]
    alpha = np.arctan2(cross[keep], dot[keep])  # signed angle from r to t
    n_sys = len(i_idx)
    per_vertex = np.bincount(i_idx, minlength=mesh.n_vertices)
    w = 1.0 / np.sqrt(len(com) * per_vertex[i_idx])
    eye = np.eye(2)[None]
    cr = (eye + _rot(np.pi + alpha)) / lr[:, None, None] * w[:, None, None]  # (B, 2, 2) acting on (v_r - v_i)
    ct = (eye + _rot(np.pi - alpha)) / lt[:, None, None] * w[:, None, None]
    rows, cols, vals = [], [], []
    sys_rows = 2 * np.arange(n_sys)
    for comp in range(2):  # output component
        row = sys_rows + comp
        for d in range(2):  # input component
            for coef, idx, sign in ((cr, r_idx, 1.0), (ct, t_idx, 1.0), (cr, i_idx, -1.0), (ct, i_idx, -1.0)):
                rows.append(row)
                cols.append(2 * idx + d)
                vals.append(sign * coef[:, comp, d])
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(2 * n_sys, 2 * mesh.n_vertices))  # fmt: skip
    K.sum_duplicates()
    return RegularisationMatrix(K=K, vertex_of_row=np.repeat(i_idx, 2), n_systems=n_sys)
