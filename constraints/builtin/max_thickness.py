"""``max_thickness`` (paper Eq. 24): the maximum thickness no less than a fraction of the initial one."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import stations, thickness


@register_constraint("max_thickness")
class MaxThickness(Constraint):
    """max_x t_opt(x) >= ratio * max_x t_init(x), thickness from cubic splines of both sides.

    The relaxed bounding constraint of Sec. IV.D.2: only the maximum thickness is held, so the
    thickness may move along the chord. Penalty: the squared shortfall.
    """

    params = {"ratio": 1.0, "n_stations": 201}

    def validate(self) -> None:
        self._number("ratio", 0.0, 2.0)
        self._integer("n_stations", 10)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        x = stations(self.p["n_stations"], ctx.surface.dtype, ctx.surface.device)
        t_opt = thickness(ctx.surface, x).max()
        t_init = thickness(ctx.initial, x).max().detach()
        return (self.p["ratio"] * t_init - t_opt).reshape(1)

