"""``bounding`` (paper Eq. 23): every surface vertex at least as far from the chord line as initially."""

from __future__ import annotations

import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import stations, upper_lower


@register_constraint("bounding")
class Bounding(Constraint):
    """|y_i^opt| >= |y_i^init| - margin for every surface vertex i (vertex-to-vertex, as Eq. 23).

    The optimised airfoil contains the initial one: ADODG case 1's "thickness no less than the
    initial". (Eq. 23 as printed, max(|y_opt| - |y_init|, 0), would bound the shape from outside;
    the text and ADODG ask for this direction.) Penalty: mean of the squared violations (Eq. 23).

    Vertex to vertex compares ordinates at the vertices' own x, which may slide along the chord, and says
    nothing between vertices. With ``stations`` > 0 the sides are also compared at that many cosine-spaced
    chord stations (0.5 % to 99.5 % of the chord), on cubic splines through each loop's vertices: the
    design's upper side at or above the initial's, its lower side at or below, so the design contains the
    initial outline between the vertices too.
    """

    params = {"margin": 0.0, "stations": 0}

    def validate(self) -> None:
        self._number("margin", 0.0, 0.1)
        self._integer("stations", 0)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        at_vertices = ctx.initial[:, 1].abs() - ctx.surface[:, 1].abs() - self.p["margin"]
        n = self.p["stations"]
        if not n:
            return at_vertices
        x = stations(n, ctx.surface.dtype, ctx.surface.device)
        yu, yl = upper_lower(ctx.surface, x)
        with torch.no_grad():
            iu, il = upper_lower(ctx.initial, x)
        return torch.cat([at_vertices, iu - yu - self.p["margin"], yl - il - self.p["margin"]])
