"""Differentiable (torch) versions of what NeuralFoil does before its network: normalise the
airfoil (LE at the origin, TE at (1, 0)) and fit 8+8 Kulfan/CST weights, a leading-edge weight and
the trailing-edge thickness by linear least squares.

They follow the published algorithm of AeroSandbox's ``Airfoil.normalize`` and
``get_kulfan_parameters(method="least_squares")`` step for step, so that the same coordinates give
the same parameters; the index choices (LE point, upper/lower split) are piecewise constant.
"""

from __future__ import annotations

import math

import torch

N_WEIGHTS = 8


def normalize(coords: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Selig coordinates ``(P, 2)`` -> normalised coordinates, rotation angle (deg) and scale factor."""
    te = 0.5 * (coords[0] + coords[-1])
    dist = (coords - te).norm(dim=-1)
    le = int(torch.argmax(dist))
    c = coords - coords[le]
    scale = 1.0 / dist[le]
    c = c * scale
    te = 0.5 * (c[0] + c[-1])
    angle = -torch.atan2(te[1], te[0])
    cos, sin = torch.cos(angle), torch.sin(angle)
    rot = torch.stack([c[:, 0] * cos - c[:, 1] * sin, c[:, 0] * sin + c[:, 1] * cos], dim=-1)
    return rot, torch.rad2deg(angle), scale


def kulfan_parameters(coords: torch.Tensor, n1: float = 0.5, n2: float = 1.0) -> dict[str, torch.Tensor]:
    """Least-squares Kulfan parameters of normalised Selig coordinates ``(P, 2)``.

    Returns ``upper_weights`` and ``lower_weights`` ``(8,)``, ``leading_edge_weight`` and
    ``TE_thickness`` (scalars); a negative TE thickness is refitted with it fixed at zero.
    """
    x, y = coords[:, 0], coords[:, 1]
    le = int(torch.argmin(x))
    is_upper = (torch.arange(len(x), device=x.device) <= le).unsqueeze(-1)
    n = N_WEIGHTS - 1
    positive = x > 0
    # x**0.5 has an infinite slope at the leading edge (x = 0 exactly after normalising): value 0, slope taken as 0
    cls = torch.where(positive, torch.where(positive, x, torch.ones_like(x)) ** n1, torch.zeros_like(x)) * (1 - x) ** n2
    bern = torch.stack([math.comb(n, i) * _pow(x, i) * _pow(1 - x, n - i) for i in range(N_WEIGHTS)], dim=-1)
    cs = cls.unsqueeze(-1) * bern
    zeros = torch.zeros_like(cs)
    lem = x * torch.clamp(1 - x, min=0) ** (N_WEIGHTS + 0.5)
    te_row = torch.where(is_upper.squeeze(-1), x / 2, -x / 2)
    a = torch.cat([torch.where(is_upper, zeros, cs), torch.where(is_upper, cs, zeros), lem.unsqueeze(-1),
                   te_row.unsqueeze(-1)], dim=-1)  # fmt: skip
    sol = _lstsq(a, y)
    if float(sol[-1].detach()) < 0:
        sol = torch.cat([_lstsq(a[:, :-1], y), torch.zeros(1, dtype=y.dtype, device=y.device)])
    return {"lower_weights": sol[:N_WEIGHTS], "upper_weights": sol[N_WEIGHTS : 2 * N_WEIGHTS],
            "leading_edge_weight": sol[2 * N_WEIGHTS], "TE_thickness": sol[2 * N_WEIGHTS + 1]}  # fmt: skip


def _pow(x: torch.Tensor, k: int) -> torch.Tensor:
    return torch.ones_like(x) if k == 0 else x**k


def _lstsq(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Least squares of a tall full-rank ``a`` by the reduced QR factorisation (differentiable)."""
    q, r = torch.linalg.qr(a, mode="reduced")
    return torch.linalg.solve_triangular(r, (q.transpose(-1, -2) @ b).unsqueeze(-1), upper=True).squeeze(-1)
