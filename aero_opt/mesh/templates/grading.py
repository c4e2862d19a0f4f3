"""1D point distributions used by the template generators."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def graded(length: float, n: int, spacing) -> np.ndarray:
    """``n`` points on ``[0, length]`` whose spacing follows ``spacing(s)`` up to one scale factor.

    Args:
        length: Interval length.
        n: Number of points, both ends included.
        spacing: Vectorised target spacing ``h(s) > 0``.

    Returns:
        ``(n,)`` increasing positions, first 0 and last ``length``.
    """
    s = np.linspace(0.0, length, 20001)
    xi = np.concatenate([[0.0], np.cumsum(0.5 * (1 / spacing(s[1:]) + 1 / spacing(s[:-1])) * np.diff(s))])
    out = np.interp(np.linspace(0.0, xi[-1], n), xi, s)
    out[0], out[-1] = 0.0, length
    return out


def geometric(length: float, n: int, first: float) -> np.ndarray:
    """``n`` points on ``[0, length]`` with first spacing ``first`` and a constant growth ratio.

    Returns:
        ``(n,)`` positions; if ``first`` is too large for a growing sequence the
        spacing is uniform.
    """
    segments = n - 1
    if first * segments >= length:
        return np.linspace(0.0, length, n)

    def total(r: float) -> float:
        return first * (r**segments - 1.0) / (r - 1.0) - length

    ratio = brentq(total, 1.0 + 1e-12, 10.0, xtol=1e-15)
    steps = first * ratio ** np.arange(segments)
    out = np.concatenate([[0.0], np.cumsum(steps)])
    out *= length / out[-1]
    return out


def growth_ratio(points: np.ndarray) -> float:
    """Largest ratio of consecutive spacings of a 1D distribution."""
    d = np.diff(points)
    return float(np.max(np.maximum(d[1:] / d[:-1], d[:-1] / d[1:])))
