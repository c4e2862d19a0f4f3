"""``symmetry`` (paper Eq. 26): upper and lower sides mirror each other about the chord line."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import stations, upper_lower


@register_constraint("symmetry")
class Symmetry(Constraint):
    """| |spline+(x)| - |spline-(x)| | <= tol at chord stations.

    Penalty: mean of (|spline+| - |spline-|)^2 over the stations (Eq. 26; zero only when symmetric).
    """

    params = {"tol": 1e-3, "n_stations": 101}

    def validate(self) -> None:
        self._number("tol", 0.0, 0.1)
        self._integer("n_stations", 10)

    def _diff(self, ctx: ConstraintContext) -> torch.Tensor:
        x = stations(int(self.p["n_stations"]), ctx.surface.dtype, ctx.surface.device)
        yu, yl = upper_lower(ctx.surface, x)
        return yu.abs() - yl.abs()

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        return self._diff(ctx).abs() - self.p["tol"]

    def penalty(self, ctx: ConstraintContext) -> torch.Tensor:
        return self._diff(ctx).pow(2).mean()
