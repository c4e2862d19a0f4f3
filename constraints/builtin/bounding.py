"""``bounding`` (paper Eq. 23): every surface vertex at least as far from the chord line as initially."""

from __future__ import annotations

import numpy as np
import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import register_constraint
from constraints.geometry import side_signs, stations, upper_lower


@register_constraint("bounding")
class Bounding(Constraint):
    """Every surface vertex i at least as far out as initially: y_i^opt >= y_i^init - margin on the upper
    side, y_i^opt <= y_i^init + margin on the lower (vertex-to-vertex, as Eq. 23).

    Eq. 23 compares |y|: the same wherever a vertex lies on its own side of the chord line, as on every
    symmetric airfoil. On a cambered one the lower side can lie above the chord line (or the upper below):
    there |y_opt| >= |y_init| would ask for the vertex to move *into* the airfoil, so each vertex is compared
    on its side, taken from the initial loop (the leading- and trailing-edge vertices, on the chord line,
    keep Eq. 23's |y|).

    The optimised airfoil contains the initial one: ADODG case 1's "thickness no less than the
    initial". (Eq. 23 as printed, max(|y_opt| - |y_init|, 0), would bound the shape from outside;
    the text and ADODG ask for this direction.) Penalty: mean of the squared violations (Eq. 23).

    Vertex to vertex compares ordinates at the vertices' own x, which may slide along the chord, and says
    nothing between vertices. With ``stations`` > 0 the sides are also compared at that many cosine-spaced
    chord stations (0.5 % to 99.5 % of the chord), on cubic splines through each loop's vertices: the
    design's upper side at or above the initial's, its lower side at or below, so the design contains the
    initial outline between the vertices too.

    With ``contain: true`` the study repairs the optimum before meshing it (:meth:`repair`): vertices next to
    any point of the initial airfoil's dense outline that lies outside the optimised polygon move outward
    until none does, so the CFD mesh's wall holds the whole initial outline (ADODG's check), not only its
    vertices to the optimiser's feasibility tolerance.
    """

    params = {"margin": 0.0, "stations": 0, "contain": False}
    revision = 2  # 2: each vertex on its own side (1: Eq. 23's |y| everywhere)

    def validate(self) -> None:
        from aero_opt.errors import ConfigError

        self._number("margin", 0.0, 0.1)
        self._integer("stations", 0)
        if not isinstance(self.p["contain"], bool):
            raise ConfigError(f"constraint 'bounding': expected true or false for contain (got {self.p['contain']!r})")

    def repair(self, surface: np.ndarray, outline: np.ndarray) -> np.ndarray:
        if not self.p["contain"]:
            return surface
        from aero_opt.mesh.loops import enclose

        return enclose(surface, outline)

    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        side = side_signs(ctx.initial)
        outward = torch.where(side == 0, ctx.initial[:, 1].abs() - ctx.surface[:, 1].abs(),
                              side * (ctx.initial[:, 1] - ctx.surface[:, 1]))  # fmt: skip
        at_vertices = outward - self.p["margin"]
        n = self.p["stations"]
        if not n:
            return at_vertices
        x = stations(n, ctx.surface.dtype, ctx.surface.device)
        yu, yl = upper_lower(ctx.surface, x)
        with torch.no_grad():
            iu, il = upper_lower(ctx.initial, x)
        return torch.cat([at_vertices, iu - yu - self.p["margin"], yl - il - self.p["margin"]])
