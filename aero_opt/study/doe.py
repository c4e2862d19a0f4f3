"""A local design of experiments around each initial airfoil: the SBO loop's round 0.

Two kinds (``doe`` in the SBO YAML):

- ``latent``: random perturbations of the encoded latent code;
- ``bumps``: the initial outline thickened by random Hicks-Henne bumps (the classic shape
  perturbation of aerodynamic design), each encoded into a latent code. Near a thin baseline
  under a containing constraint (``bounding``) these are the feasible directions that change the
  shock, which random latent steps rarely find.

Either way each code is then moved into the feasible set of the study's geometric constraints by
Adam on their penalties alone (no surrogate is involved), so that the first surrogate has seen
real CFD of feasible shapes near the baseline before it is asked for gradients there.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.perturb import bump_variants
from aero_opt.constraint.base import ConstraintContext

DOE_KINDS = ("latent", "bumps")


def bump_designs(airfoil: Airfoil, n: int, height: float, seed: int = 0,
                 centres: tuple[float, float] = (0.2, 0.95)) -> list[Airfoil]:  # fmt: skip
    """``n`` thickened variants of ``airfoil``: one or two bumps, centres uniform in ``centres`` (x/c),
    heights uniform in [0.2, 1] x ``height`` (chords) (:func:`aero_opt.airfoils.perturb.bump_variants`)."""
    return [variant for _, variant in bump_variants(airfoil, n, height, seed, centres)]


def project_feasible(surface_fn: Callable[[torch.Tensor], torch.Tensor], z: torch.Tensor, initial: torch.Tensor,
                     terms: list, steps: int = 200, lr: float = 5e-3, tol: float = 1e-4) -> np.ndarray | None:  # fmt: skip
    """Penalty descent from ``z`` ``(d,)`` until every geometric constraint's max value is <= ``tol``.

    ``initial`` is the baseline surface ``(S, 2)`` the constraints compare with. Returns the feasible
    code, or None when it stays infeasible after ``steps`` steps. Aerodynamic constraints
    (``needs_prediction``) are left to the optimiser.
    """
    geo = [t for t in terms if not t.constraint.needs_prediction]
    surf = lambda z: surface_fn(z).reshape(-1, 2).to(torch.float64)
    z = z.detach().clone().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=lr)
    for _ in range(steps + 1):
        ctx = ConstraintContext(surface=surf(z), initial=initial)
        worst = max((float(t.constraint.values(ctx).detach().max()) for t in geo), default=-1.0)
        if worst <= tol:
            return z.detach().cpu().double().numpy()
        pen = sum(t.weight * t.constraint.penalty(ctx) for t in geo)
        opt.zero_grad()
        pen.backward()
        opt.step()
    return None


def feasible_perturbations(surface_fn: Callable[[torch.Tensor], torch.Tensor], z0: torch.Tensor, terms: list, n: int,
                           radius: float, seed: int = 0, steps: int = 200, lr: float = 5e-3,
                           tol: float = 1e-4) -> list[np.ndarray]:  # fmt: skip
    """Up to ``n`` latent codes ``(d,)``: z0 + radius * N(0, I), each projected by :func:`project_feasible`;
    codes that stay infeasible are dropped."""
    with torch.no_grad():
        initial = surface_fn(z0).reshape(-1, 2).to(torch.float64)
    g = torch.Generator().manual_seed(seed)
    out = []
    for _ in range(n):
        z = z0 + radius * torch.randn(z0.shape, generator=g).to(z0)
        zf = project_feasible(surface_fn, z, initial, terms, steps, lr, tol)
        if zf is not None:
            out.append(zf)
    return out


def feasible_bump_codes(model, airfoil: Airfoil, z0: torch.Tensor, terms: list, n: int, height: float, points: int,
                        seed: int = 0, settings=None, tol: float = 1e-3, centres: tuple[float, float] = (0.2, 0.95),
                        progress: bool = False, surface_fn=None) -> list[np.ndarray]:  # fmt: skip
    """Up to ``n`` codes ``(d,)`` of :func:`bump_designs` variants: each encoded from ``points`` surface points
    (seeded, with ``settings`` or a study's encoding settings), then projected by :func:`project_feasible`.

    The tolerance is looser than for latent steps (1e-3 c, about the encoder's own surface error): the
    projection from an encoded shape stalls a few 1e-4 c short for about half the designs (measured on
    NACA 0012), and a training sample does not need to be strictly feasible. Feasibility is that of
    ``surface_fn`` (a study's design surface; default the decoded surface ``model.surface``).
    """
    from tqdm.auto import tqdm

    from aero_opt.airfoils.sampling import random_points
    from aero_opt.representation import EncodeSettings

    surface_fn = surface_fn or model.surface
    with torch.no_grad():
        initial = surface_fn(z0).reshape(-1, 2).to(torch.float64)
    out = []
    for design in tqdm(bump_designs(airfoil, n, height, seed, centres), desc="encode bump designs", disable=not progress):
        enc = model.encode(random_points(design, points, seed=seed),
                           settings or EncodeSettings(init="nearest", seed=seed, post="none"))  # fmt: skip
        zf = project_feasible(surface_fn, enc.z.to(z0), initial, terms, tol=tol)
        if zf is not None:
            out.append(zf)
    return out
