"""A cubic spline through an airfoil's ordered outline, with an arc-length table."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

if TYPE_CHECKING:
    from aero_opt.airfoils.airfoil import Airfoil

_DENSE = 20001


class OutlineSpline:
    """Cubic spline through an ordered outline, with an arc-length table.

    The spline parameter is the cumulative chord length of the input points;
    the trailing-edge corner sits at the two ends, so it stays sharp.
    """

    def __init__(self, airfoil: Airfoil) -> None:
        pts = airfoil.coords
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        keep = np.concatenate([[True], seg > 1e-14])
        pts = pts[keep]
        t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        self._spline = CubicSpline(t, pts, axis=0)
        self.t_max = float(t[-1])
        self._te = 0.5 * (pts[0] + pts[-1])
        tt = np.linspace(0.0, self.t_max, _DENSE)
        dense = self._spline(tt)
        self._t_table = tt
        self._s_table = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])

    @property
    def length(self) -> float:
        """Total arc length of the outline."""
        return float(self._s_table[-1])

    def point(self, t: float | np.ndarray) -> np.ndarray:
        """Outline point(s) at spline parameter ``t``: ``(2,)`` or ``(k, 2)``."""
        return self._spline(t)

    def at_arc_length(self, s: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``s`` (k,) from the upper trailing edge: ``(k, 2)``."""
        return self._spline(np.interp(s, self._s_table, self._t_table))

    def arc_length_of(self, t: float) -> float:
        return float(np.interp(t, self._t_table, self._s_table))

    def leading_edge_parameter(self) -> float:
        """Spline parameter of the point farthest from the trailing-edge midpoint."""
        tt = self._t_table
        d = np.linalg.norm(self._spline(tt) - self._te, axis=1)
        k = int(np.argmax(d))
        lo, hi = tt[max(k - 2, 0)], tt[min(k + 2, len(tt) - 1)]
        res = minimize_scalar(
            lambda t: -float(np.linalg.norm(self._spline(t) - self._te)),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12},
        )
        return float(res.x)
