"""A region of surface displacement around a given shape: what a trust region and a study that continues
from a saved design keep the optimiser inside (built in code, not a YAML constraint)."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext


class SurfaceTrustRegion(Constraint):
    """Every surface vertex within ``radius`` chords of the centre shape's: ``|s_i - c_i| - radius <= 0``.

    Shapes: ``centre`` ``(S, 2)``; values ``(S,)``.
    """

    name = "trust_region"
    params = {"radius": 0.004}

    def __init__(self, centre: torch.Tensor, radius: float) -> None:
        super().__init__(radius=float(radius))
        self.centre = centre.detach().reshape(-1, 2).to(torch.float64)

    def validate(self) -> None:
        self._number("radius", 0.0)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        d = ctx.surface.reshape(-1, 2).to(torch.float64) - self.centre.to(ctx.surface.device)
        return torch.sqrt((d**2).sum(-1) + 1e-30) - self.p["radius"]
