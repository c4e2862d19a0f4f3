"""``area`` (paper Eq. 25): the enclosed area (Shoelace) no less than a fraction of the initial one."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import area


@register_constraint("area")
class Area(Constraint):
    """A_opt >= ratio * A_init; penalty ||max(ratio A_init - A_opt, 0)||^2 (Eq. 25)."""

    params = {"ratio": 1.0}

    def validate(self) -> None:
        self._number("ratio", 0.0, 2.0)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        return (self.p["ratio"] * area(ctx.initial).detach() - area(ctx.surface)).reshape(1)
