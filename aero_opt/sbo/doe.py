"""A local design of experiments around each initial airfoil: the SBO loop's round 0.

Random perturbations of the encoded latent code, each moved back into the feasible set of the
study's geometric constraints by Adam on their penalties alone (no surrogate is involved), so that
the first surrogate has seen real CFD of feasible shapes near the baseline before it is asked for
gradients there.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch

from constraints.base import ConstraintContext


def feasible_perturbations(surface_fn: Callable[[torch.Tensor], torch.Tensor], z0: torch.Tensor, terms: list, n: int,
                           radius: float, seed: int = 0, steps: int = 200, lr: float = 5e-3,
                           tol: float = 1e-4) -> list[np.ndarray]:  # fmt: skip
    """Up to ``n`` latent codes ``(d,)``: z0 + radius * N(0, I), then penalty descent until every geometric
    constraint's max value is <= ``tol``; codes that stay infeasible are dropped. Aerodynamic
    constraints (``needs_prediction``) are left to the optimiser."""
    geo = [t for t in terms if not t.constraint.needs_prediction]
    surf = lambda z: surface_fn(z).reshape(-1, 2).to(torch.float64)  # noqa: E731
    with torch.no_grad():
        initial = surf(z0)
    g = torch.Generator().manual_seed(seed)
    out = []
    for _ in range(n):
        z = (z0 + radius * torch.randn(z0.shape, generator=g).to(z0)).clone().requires_grad_(True)
        opt = torch.optim.Adam([z], lr=lr)
        for _ in range(steps + 1):
            ctx = ConstraintContext(surface=surf(z), initial=initial)
            worst = max((float(t.constraint.values(ctx).detach().max()) for t in geo), default=-1.0)
            if worst <= tol:
                out.append(z.detach().cpu().double().numpy())
                break
            pen = sum(t.weight * t.constraint.penalty(ctx) for t in geo)
            opt.zero_grad()
            pen.backward()
            opt.step()
    return out
