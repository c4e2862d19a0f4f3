"""``bounding`` (paper Eq. 23): every surface vertex at least as far from the chord line as initially."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint


@register_constraint("bounding")
class Bounding(Constraint):
    """|y_i^opt| >= |y_i^init| - margin for every surface vertex i (vertex-to-vertex, as Eq. 23).

    The optimised airfoil contains the initial one: ADODG case 1's "thickness no less than the
    initial". (Eq. 23 as printed, max(|y_opt| - |y_init|, 0), would bound the shape from outside;
    the text and ADODG ask for this direction.) Penalty: mean of the squared violations (Eq. 23).
    """

    params = {"margin": 0.0}

    def validate(self) -> None:
        self._number("margin", 0.0, 0.1)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        return ctx.initial[:, 1].abs() - ctx.surface[:, 1].abs() - self.p["margin"]
