"""Arc-length resampling of airfoil outlines and seeded random point clouds."""

from __future__ import annotations

from typing import Literal

import numpy as np

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.spline import OutlineSpline
from aero_opt.errors import ConfigError

Spacing = Literal["cosine", "uniform"]
SPACINGS = ("cosine", "uniform")


def _side_fractions(n: int, spacing: str) -> np.ndarray:
    k = np.linspace(0.0, 1.0, n)
    if spacing == "cosine":
        return 0.5 * (1.0 - np.cos(np.pi * k))
    return k


def check_spacing(spacing: str) -> None:
    if spacing not in SPACINGS:
        raise ConfigError(f"unknown spacing {spacing!r}; choose one of: {', '.join(SPACINGS)}")


def resample(airfoil: Airfoil, n: int, spacing: Spacing = "cosine") -> Airfoil:
    """Resample an outline to ``n`` points by arc length, in Selig order.

    Both trailing-edge ends and the leading edge are always sample points;
    ``cosine`` clusters points at the leading and trailing edges, ``uniform``
    spaces them equally along each surface.

    Args:
        airfoil: Ordered outline.
        n: Number of output points including both trailing-edge ends (>= 10).
        spacing: ``"cosine"`` or ``"uniform"``.

    Returns:
        A new :class:`Airfoil` with ``(n, 2)`` coordinates.
    """
    check_spacing(spacing)
    if not isinstance(n, (int, np.integer)) or n < 10:
        raise ConfigError(f"expected an integer number of points >= 10 (got {n!r})")
    spline = OutlineSpline(airfoil)
    s_le = spline.arc_length_of(spline.leading_edge_parameter())
    total = spline.length
    n_upper = (n + 2) // 2  # points TE..LE inclusive
    n_lower = n + 1 - n_upper  # points LE..TE inclusive
    s_upper = s_le * _side_fractions(n_upper, spacing)
    s_lower = s_le + (total - s_le) * _side_fractions(n_lower, spacing)
    s = np.concatenate([s_upper, s_lower[1:]])
    coords = spline.at_arc_length(s)
    if airfoil.is_closed:
        coords[-1] = coords[0]
    return Airfoil(name=airfoil.name, coords=coords)


def random_points(airfoil: Airfoil, n: int, seed: int = 0) -> np.ndarray:
    """A seeded, unordered point cloud of ``n`` points uniform in arc length.

    Returns:
        ``(n, 2)`` array in random order (no topology).
    """
    if not isinstance(n, (int, np.integer)) or n < 10:
        raise ConfigError(f"expected an integer number of points >= 10 (got {n!r})")
    rng = np.random.default_rng(seed)
    spline = OutlineSpline(airfoil)
    s = rng.uniform(0.0, spline.length, size=n)
    return spline.at_arc_length(s)


def random_subset(points: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """``n`` of the given points chosen without replacement, shuffled: ``(n, 2)``."""
    if n > len(points):
        raise ConfigError(f"cannot take {n} points from a set of {len(points)}")
    rng = np.random.default_rng(seed)
    return points[rng.choice(len(points), size=n, replace=False)]
