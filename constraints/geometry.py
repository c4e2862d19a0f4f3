"""Differentiable airfoil geometry on a closed surface loop: sides, cubic splines, thickness, camber, area.

All functions take one loop ``(S, 2)`` (torch, any float dtype) and keep the autograd graph;
index choices (where the loop is split) are piecewise constant.
"""

from __future__ import annotations

import torch


def _split(surface: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Vertex indices of the upper and the lower side of the loop ``(S, 2)``, each from the leading edge (the
    vertex of smallest x) to the trailing edge (the vertex of largest x), both ends included."""
    n = surface.shape[0]
    x = surface[:, 0].detach()
    te, le = int(torch.argmax(x)), int(torch.argmin(x))
    a = torch.arange(te, te + ((le - te) % n) + 1, device=surface.device).flip(0) % n
    b = torch.arange(le, le + ((te - le) % n) + 1, device=surface.device) % n
    y = surface[:, 1].detach()
    return (a, b) if float(y[a].mean()) >= float(y[b].mean()) else (b, a)


def sides(surface: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Upper and lower sides ``(U, 2)``, ``(L, 2)``, each ordered by increasing x from the leading edge
    (the vertex of smallest x) to the trailing edge (the vertex of largest x)."""
    up, lo = _split(surface)
    return surface[up], surface[lo]


def side_signs(surface: torch.Tensor) -> torch.Tensor:
    """Which side each vertex of the loop ``(S, 2)`` lies on, ``(S,)`` in the loop's dtype: +1 upper, -1 lower,
    0 for the leading- and trailing-edge vertices, as :func:`sides` splits the loop."""
    up, lo = _split(surface)
    sign = torch.zeros(surface.shape[0], dtype=surface.dtype, device=surface.device)
    sign[up[1:-1]], sign[lo[1:-1]] = 1.0, -1.0
    return sign


def _strictly_increasing(pts: torch.Tensor) -> torch.Tensor:
    keep = [0]
    xs = pts[:, 0].detach()
    for i in range(1, len(pts)):
        if xs[i] > xs[keep[-1]] + 1e-9:
            keep.append(i)
    return pts[keep]


def cubic_spline(knots: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """Natural cubic spline through ``knots`` ``(K, 2)`` (increasing x; repeated x are dropped), at ``x`` ``(M,)``.

    Outside the knots the end cubic is extended. Differentiable in the knots and in ``x``.
    """
    k = _strictly_increasing(knots)
    xk, yk = k[:, 0], k[:, 1]
    n = len(xk)
    if n < 3:
        raise ValueError(f"a cubic spline needs at least 3 distinct knots (got {n})")
    h = xk[1:] - xk[:-1]
    # second derivatives m with m_0 = m_{n-1} = 0: tridiagonal system for the interior ones
    a = torch.zeros(n - 2, n - 2, dtype=k.dtype, device=k.device)
    idx = torch.arange(n - 2, device=k.device)
    a[idx, idx] = 2 * (h[:-1] + h[1:])
    a[idx[1:], idx[:-1]] = h[1:-1]
    a[idx[:-1], idx[1:]] = h[1:-1]
    rhs = 6 * ((yk[2:] - yk[1:-1]) / h[1:] - (yk[1:-1] - yk[:-2]) / h[:-1])
    zero = torch.zeros(1, dtype=k.dtype, device=k.device)
    m = torch.cat([zero, torch.linalg.solve(a, rhs), zero])
    i = torch.searchsorted(xk.detach().contiguous(), x.detach().contiguous()).clamp(1, n - 1) - 1
    t0, t1 = x - xk[i], xk[i + 1] - x
    hi = h[i]
    return (m[i] * t1**3 + m[i + 1] * t0**3) / (6 * hi) + (yk[i] / hi - m[i] * hi / 6) * t1 + (yk[i + 1] / hi - m[i + 1] * hi / 6) * t0


def stations(n: int = 101, dtype=torch.float64, device=None, lo: float = 0.005, hi: float = 0.995) -> torch.Tensor:
    """Cosine-clustered chord stations ``(n,)`` in ``[lo, hi]`` (dense near both edges)."""
    beta = torch.linspace(0.0, torch.pi, n, dtype=dtype, device=device)
    return lo + (hi - lo) * 0.5 * (1 - torch.cos(beta))


def upper_lower(surface: torch.Tensor, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """spline^+(x) and spline^-(x) of paper Eq. 24: the sides' ordinates at ``x`` ``(M,)``."""
    up, lo = sides(surface)
    return cubic_spline(up, x), cubic_spline(lo, x)


def thickness(surface: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """Thickness ``(M,)`` at chord stations ``x`` (upper minus lower ordinate)."""
    yu, yl = upper_lower(surface, x)
    return yu - yl


def camber(surface: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """Mean-line ordinate ``(M,)`` at ``x``."""
    yu, yl = upper_lower(surface, x)
    return 0.5 * (yu + yl)


def area(surface: torch.Tensor) -> torch.Tensor:
    """Enclosed area by the Shoelace formula (paper Eq. 25), whatever the loop orientation."""
    x, y = surface[:, 0], surface[:, 1]
    return 0.5 * (x * torch.roll(y, -1) - torch.roll(x, -1) * y).sum().abs()


def leading_edge_radius(surface: torch.Tensor) -> torch.Tensor:
    """Radius of the circle through the leading-edge vertex and its two neighbours."""
    n = surface.shape[0]
    le = int(torch.argmin(surface[:, 0].detach()))
    p0, p1, p2 = surface[(le - 1) % n], surface[le], surface[(le + 1) % n]
    a, b, c = (p1 - p0).norm(), (p2 - p1).norm(), (p2 - p0).norm()
    cross = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0])
    return a * b * c / (2 * cross.abs().clamp_min(1e-15))
