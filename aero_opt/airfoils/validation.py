"""Checks on raw airfoil point sets; each failure names its source."""

from __future__ import annotations

import numpy as np

from aero_opt.errors import GeometryError

MIN_POINTS = 10


def check_points(points: np.ndarray, source: str) -> None:
    """Reject arrays that cannot be an airfoil outline or point cloud.

    Args:
        points: ``(n, 2)`` array.
        source: File or spec the points came from, used in messages.
    """
    if points.ndim != 2 or points.shape[1] != 2:
        raise GeometryError(f"{source}: expected an (n, 2) array of x y points (got shape {points.shape})")
    if points.shape[0] < MIN_POINTS:
        raise GeometryError(f"{source}: expected at least {MIN_POINTS} points (got {points.shape[0]})")
    bad = ~np.isfinite(points).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise GeometryError(f"{source}: point {i} is not finite ({float(points[i, 0])!r}, {float(points[i, 1])!r})")
    extent = np.ptp(points, axis=0)
    if extent[0] <= 1e-12 * max(1.0, float(np.abs(points).max())):
        raise GeometryError(f"{source}: zero chord (all x values equal {float(points[0, 0])!r})")


def _segments_cross(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """Proper intersection test of segment arrays ``a`` (k,2) against ``b`` (m,2)."""

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    A0, A1 = a0[:, None, :], a1[:, None, :]
    B0, B1 = b0[None, :, :], b1[None, :, :]
    d1 = orient(B0, B1, A0)
    d2 = orient(B0, B1, A1)
    d3 = orient(A0, A1, B0)
    d4 = orient(A0, A1, B1)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def self_intersections(loop: np.ndarray) -> list[tuple[int, int]]:
    """Pairs of non-adjacent segments of a closed loop that cross.

    Args:
        loop: ``(m, 2)`` closed polygon (last point joins the first).

    Returns:
        List of segment index pairs ``(i, j)``, ``i < j``.
    """
    p0 = loop
    p1 = np.roll(loop, -1, axis=0)
    m = len(loop)
    hits: list[tuple[int, int]] = []
    chunk = max(1, 2_000_000 // max(m, 1))
    for start in range(0, m, chunk):
        stop = min(m, start + chunk)
        cross = _segments_cross(p0[start:stop], p1[start:stop], p0, p1)
        for i, j in zip(*np.nonzero(cross)):
            i = int(i) + start
            j = int(j)
            if i < j and (j - i) % m not in (1, m - 1):
                hits.append((i, j))
    return hits


def check_outline(loop: np.ndarray, source: str, line_of: np.ndarray | None = None) -> None:
    """Reject a self-intersecting closed outline ``loop`` (n, 2).

    ``line_of`` (n,), when given, holds the file line of every point, so the error names the
    lines of the two crossing segments instead of their indices.
    """
    hits = self_intersections(loop)
    if not hits:
        return
    i, j = hits[0]

    def segment(k: int) -> str:
        label = f"segment {k}" if line_of is None else f"segment from line {line_of[k]}"
        return f"{label} ({loop[k, 0]:.6g}, {loop[k, 1]:.6g})"

    where = source if line_of is None else f"{source}:{line_of[j]}"
    raise GeometryError(f"{where}: the outline intersects itself: {segment(j)} crosses {segment(i)}")
