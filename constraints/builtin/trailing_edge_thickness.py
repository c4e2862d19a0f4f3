"""``trailing_edge_thickness``: thickness near the trailing edge within bounds (manufacturable edges)."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from aero_opt.errors import ConfigError
from constraints.geometry import thickness


@register_constraint("trailing_edge_thickness")
class TrailingEdgeThickness(Constraint):
    """``min`` <= t(x_te) <= ``max`` (chord fractions) at the station ``x`` (default 0.98 c)."""

    params = {"x": 0.98, "min": 0.002, "max": None}

    def validate(self) -> None:
        self._number("x", 0.8, 0.999)
        self._number("min", 0.0, 0.1)
        if self.p["max"] is not None and self._number("max", 0.0, 0.2) < self.p["min"]:
            raise ConfigError(f"constraint 'trailing_edge_thickness': max ({self.p['max']}) is below min ({self.p['min']})")

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        x = torch.tensor([self.p["x"]], dtype=ctx.surface.dtype, device=ctx.surface.device)
        t = thickness(ctx.surface, x)
        out = [self.p["min"] - t]
        if self.p["max"] is not None:
            out.append(t - self.p["max"])
        return torch.cat(out)
