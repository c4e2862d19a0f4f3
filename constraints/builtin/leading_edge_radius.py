"""``leading_edge_radius``: the leading-edge radius no less than a fraction of the initial one."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import leading_edge_radius


@register_constraint("leading_edge_radius")
class LeadingEdgeRadius(Constraint):
    """r_LE(opt) >= ratio * r_LE(init), r_LE the radius of the circle through the LE vertex and its neighbours."""

    params = {"ratio": 0.9}

    def validate(self) -> None:
        self._number("ratio", 0.0, 2.0)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        r0 = leading_edge_radius(ctx.initial).detach()
        return ((self.p["ratio"] * r0 - leading_edge_radius(ctx.surface)) / r0).reshape(1)
