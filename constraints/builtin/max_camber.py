"""``max_camber``: the mean line's largest ordinate within a bound."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import camber, stations


@register_constraint("max_camber")
class MaxCamber(Constraint):
    """max_x |camber(x)| <= ``max`` (chord fraction)."""

    params = {"max": 0.04, "n_stations": 101}

    def validate(self) -> None:
        self._number("max", 0.0, 0.2)
        self._integer("n_stations", 10)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        x = stations(int(self.p["n_stations"]), ctx.surface.dtype, ctx.surface.device)
        return (camber(ctx.surface, x).abs().max() - self.p["max"]).reshape(1)
