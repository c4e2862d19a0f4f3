"""The template airfoil surface: NACA 0012 (paper Sec. III.D) sampled with graded spacing."""

from __future__ import annotations

import numpy as np

from aero_opt.airfoils import naca, resample
from aero_opt.airfoils.spline import OutlineSpline
from aero_opt.mesh.templates.grading import graded


def surface_loop(n: int, le_spacing: float, te_spacing: float, growth: float, airfoil: str = "0012") -> np.ndarray:
    """Closed airfoil loop in Selig order, ``(n, 2)``; point 0 is the trailing edge (1, 0).

    The spacing grows linearly with arc length (rate ``growth``) away from the
    targets ``le_spacing`` and ``te_spacing``, then the whole distribution is
    scaled to give exactly ``n`` points.
    """
    foil = resample(naca(airfoil, n_points=4001), 4001, "cosine")
    spline = OutlineSpline(foil)
    total = spline.length
    s_le = spline.arc_length_of(spline.leading_edge_parameter())

    def h(s: np.ndarray) -> np.ndarray:
        to_te = np.minimum(s, total - s)
        return np.minimum(le_spacing + growth * np.abs(s - s_le), te_spacing + growth * to_te)

    n_up = int(round(n * s_le / total))
    s_upper = graded(s_le, n_up + 1, h)
    s_lower = s_le + graded(total - s_le, n - n_up + 1, lambda s: h(s + s_le))
    loop = spline.at_arc_length(np.concatenate([s_upper, s_lower[1:-1]]))
    loop[0] = (1.0, 0.0)
    return loop
