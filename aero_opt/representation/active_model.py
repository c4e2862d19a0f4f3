"""The Active Model layer (paper Eq. 16-17) and an exact solve of the same energy.

Both minimise L_reg = ||K v||^2 over the V^Com vertices while the airfoil, the
farfield and the frozen vertices stay where the decoder put them. With
A = K^T K, the implicit gradient flow of Eq. 16 is

    (A_mm + lambda I) v_m^t = lambda v_m^(t-1) - A_mf v_f,

each step inverted by a truncated Neumann series (Eq. 17), which converges for
lambda > ||A_mm||. ``step="scalar"`` is the paper's single lambda (1.01 times
the Gershgorin bound of A_mm; a power-iteration estimate from below made the
series diverge). Wall cells of 1e-4 c make that bound huge and the steps tiny
far from the wall, so the default ``step="jacobi"`` uses one lambda per degree
of freedom, Lambda = 1.01 diag(row sums of |A_mm|): the Neumann series of
(A + Lambda)^-1 = sum (-Lambda^-1 A)^n Lambda^-1 converges for the same reason,
and the flow is Jacobi-preconditioned. The step is applied in its equivalent increment form,
(A_mm + lambda I)(v^t - v^(t-1)) = -(A_mm v^(t-1) + A_mf v_f), so that a
truncated series still has the exact minimiser as its fixed point.
The exact variant solves A_mm v_m = -A_mf v_f with one sparse LU factorisation
per template, differentiable through the same factorisation.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import torch
from torch import nn

from aero_opt.mesh.model import Mesh
from aero_opt.representation.kmatrix import RegularisationMatrix, com_vertices

Tensor = torch.Tensor


def _to_torch_sparse(m: sp.spmatrix, dtype, device) -> Tensor:
    coo = m.tocoo()
    idx = torch.as_tensor(np.vstack([coo.row, coo.col]), dtype=torch.long)
    t = torch.sparse_coo_tensor(idx, torch.as_tensor(coo.data), coo.shape, dtype=dtype, device=device, check_invariants=False)
    return t.coalesce().to_sparse_csr()  # CSR products are about 15x faster than COO here (measured)


class _SparseMatmul(torch.autograd.Function):
    """``a @ x`` for a constant sparse ``a`` with the backward ``a^T @ g`` written out.

    torch's own backward of a CSR product is about 170x slower than the product here (measured:
    240 AM steps took 40 s backward against 0.23 s forward), so the AM layer would be unusable in
    a gradient pipeline without this.
    """

    @staticmethod
    def forward(ctx, a: Tensor, a_t: Tensor, x: Tensor) -> Tensor:  # noqa: D401 - autograd API
        ctx.a_t = a_t
        return a @ x

    @staticmethod
    def backward(ctx, grad: Tensor):
        return None, None, ctx.a_t @ grad


def _split(mesh: Mesh, k: RegularisationMatrix) -> tuple[np.ndarray, np.ndarray, sp.csr_matrix, sp.csr_matrix]:
    com = com_vertices(mesh)
    free = np.zeros(2 * mesh.n_vertices, bool)
    free[2 * com] = True
    free[2 * com + 1] = True
    m_idx, f_idx = np.flatnonzero(free), np.flatnonzero(~free)
    A = (k.K.T @ k.K).tocsr()
    return m_idx, f_idx, A[m_idx][:, m_idx].tocsr(), A[m_idx][:, f_idx].tocsr()


def gershgorin_bound(a: sp.spmatrix) -> float:
    """Upper bound of the spectral radius: the largest absolute row sum."""
    return float(np.abs(a).sum(axis=1).max())


class ActiveModelLayer(nn.Module):
    """Eq. 16-17 on batches of vertex positions ``(B, N, 2)`` (differentiable).

    Args:
        mesh: The template.
        k: Its regularisation matrix.
        iterations: Outer steps t (paper: 240 with L_reg training, > 8,000 without).
        neumann_terms: Terms of the series per step.
        lam: Step parameter lambda (default 1.01 times the Gershgorin bound of A_mm).
    """

    def __init__(self, mesh: Mesh, k: RegularisationMatrix, iterations: int = 240, neumann_terms: int = 4,
                 lam: float | None = None, step: str = "jacobi", dtype=torch.float32) -> None:  # fmt: skip
        super().__init__()
        m_idx, f_idx, a_mm, a_mf = _split(mesh, k)
        self.iterations = iterations
        self.neumann_terms = neumann_terms
        if step == "scalar":
            lam_vec = np.full(len(m_idx), float(lam if lam is not None else 1.01 * gershgorin_bound(a_mm)))
        elif step == "jacobi":
            lam_vec = 1.01 * np.asarray(np.abs(a_mm).sum(axis=1)).ravel()
        else:
            raise ValueError(f"unknown AM step '{step}'; choose one of: jacobi, scalar")
        self.lam = float(lam_vec.max())
        self.register_buffer("lam_vec", torch.as_tensor(lam_vec, dtype=dtype).unsqueeze(1))
        self.register_buffer("m_idx", torch.as_tensor(m_idx))
        self.register_buffer("f_idx", torch.as_tensor(f_idx))
        self._a_mm = _to_torch_sparse(a_mm, dtype, None)  # symmetric: its own transpose
        self._a_mf = _to_torch_sparse(a_mf, dtype, None)
        self._a_mf_t = _to_torch_sparse(a_mf.T.tocsr(), dtype, None)

    def _apply_inverse(self, x: Tensor) -> Tensor:
        # (A + L)^-1 x ~ sum_n (-L^-1 A)^n L^-1 x
        lam = self.lam_vec.to(x.dtype)
        term = x / lam
        acc = term
        for _ in range(self.neumann_terms - 1):
            term = -_SparseMatmul.apply(self._a_mm, self._a_mm, term) / lam
            acc = acc + term
        return acc

    def forward(self, vertices: Tensor) -> Tensor:
        b, n, _ = vertices.shape
        to = dict(device=vertices.device, dtype=vertices.dtype)
        self._a_mm, self._a_mf, self._a_mf_t = self._a_mm.to(**to), self._a_mf.to(**to), self._a_mf_t.to(**to)
        a_mm = self._a_mm
        flat = vertices.reshape(b, 2 * n).T  # (2N, B)
        vm, vf = flat[self.m_idx], flat[self.f_idx]
        rhs_fixed = _SparseMatmul.apply(self._a_mf, self._a_mf_t, vf)
        for _ in range(self.iterations):
            vm = vm - self._apply_inverse(_SparseMatmul.apply(a_mm, a_mm, vm) + rhs_fixed)
        out = flat.index_copy(0, self.m_idx, vm)
        return out.T.reshape(b, n, 2)


class _FactorSolve(torch.autograd.Function):
    @staticmethod
    def forward(ctx, rhs: Tensor, lu) -> Tensor:  # noqa: D401 - autograd API
        ctx.lu = lu
        out = lu.solve(rhs.detach().cpu().double().numpy())
        return torch.as_tensor(out, dtype=rhs.dtype, device=rhs.device)

    @staticmethod
    def backward(ctx, grad: Tensor):
        g = ctx.lu.solve(grad.detach().cpu().double().numpy())  # A_mm is symmetric
        return torch.as_tensor(g, dtype=grad.dtype, device=grad.device), None


class ExactEnergySolve(nn.Module):
    """The minimiser of ||K v||^2 over V^Com given the other vertices, by one sparse LU factorisation."""

    def __init__(self, mesh: Mesh, k: RegularisationMatrix, dtype=torch.float32) -> None:
        super().__init__()
        m_idx, f_idx, a_mm, a_mf = _split(mesh, k)
        self._lu = spla.splu(a_mm.tocsc())
        self.register_buffer("m_idx", torch.as_tensor(m_idx))
        self.register_buffer("f_idx", torch.as_tensor(f_idx))
        self._a_mf = _to_torch_sparse(a_mf, dtype, None)
        self._a_mf_t = _to_torch_sparse(a_mf.T.tocsr(), dtype, None)

    def forward(self, vertices: Tensor) -> Tensor:
        b, n, _ = vertices.shape
        to = dict(device=vertices.device, dtype=vertices.dtype)
        self._a_mf, self._a_mf_t = self._a_mf.to(**to), self._a_mf_t.to(**to)
        flat = vertices.reshape(b, 2 * n).T
        rhs = -_SparseMatmul.apply(self._a_mf, self._a_mf_t, flat[self.f_idx])
        vm = _FactorSolve.apply(rhs, self._lu)
        return flat.index_copy(0, self.m_idx, vm).T.reshape(b, n, 2)
