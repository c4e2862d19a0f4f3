"""``min_thickness``: thickness at given chord stations no less than given values (or the initial ones)."""

from __future__ import annotations

import torch

from aero_opt.config_utils import is_number
from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from aero_opt.errors import ConfigError
from constraints.geometry import thickness


@register_constraint("min_thickness")
class MinThickness(Constraint):
    """t_opt(x_k) >= t_k at stations ``x`` (e.g. a spar at 0.25 c and 0.7 c).

    ``values`` gives the t_k (chord fractions); when omitted the initial thickness there is used.
    """

    params = {"x": [0.25, 0.7], "values": None}

    def validate(self) -> None:
        xs = self.p["x"]
        if not isinstance(xs, list) or not xs or not all(is_number(v) and 0 < v < 1 for v in xs):
            raise ConfigError(f"constraint 'min_thickness': expected x as a list of chord stations in (0, 1) (got {xs!r})")
        t = self.p["values"]
        if t is not None and (not isinstance(t, list) or len(t) != len(xs) or not all(is_number(v) and v >= 0 for v in t)):
            raise ConfigError(f"constraint 'min_thickness': expected values as {len(xs)} non-negative numbers (got {t!r})")

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        x = torch.tensor(self.p["x"], dtype=ctx.surface.dtype, device=ctx.surface.device)
        if self.p["values"] is None:
            target = thickness(ctx.initial, x).detach()
        else:
            target = torch.tensor(self.p["values"], dtype=ctx.surface.dtype, device=ctx.surface.device)
        return target - thickness(ctx.surface, x)
