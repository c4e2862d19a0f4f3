"""``lift``: a minimum or a target lift coefficient (needs a surrogate that predicts Cl)."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from aero_opt.errors import ConfigError


@register_constraint("lift")
class Lift(Constraint):
    """Cl >= ``min``, or |Cl - ``target``| <= ``tol`` when a target is given."""

    params = {"min": None, "target": None, "tol": 0.01}
    needs_prediction = True

    def validate(self) -> None:
        if (self.p["min"] is None) == (self.p["target"] is None):
            raise ConfigError("constraint 'lift': give exactly one of min or target")
        for key in ("min", "target"):
            if self.p[key] is not None:
                self._number(key, -3.0, 3.0)
        self._number("tol", 0.0, 1.0)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        if ctx.prediction is None:
            raise ConfigError("constraint 'lift' needs the surrogate's Cl, but no prediction was given")
        cl = ctx.prediction.cl.reshape(-1)[0]
        if self.p["target"] is not None:
            return ((cl - self.p["target"]).abs() - self.p["tol"]).reshape(1)
        return (self.p["min"] - cl).reshape(1)
