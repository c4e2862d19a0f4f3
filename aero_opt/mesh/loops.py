"""Orderings of a closed airfoil surface loop: its two sides, and Selig order."""

from __future__ import annotations

import numpy as np
import torch


def split_sides(surface: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex indices of the two sides of a closed loop ``(S, 2)``, split at the trailing and leading edges."""
    n = len(surface)
    te, le = int(np.argmax(surface[:, 0])), int(np.argmin(surface[:, 0]))
    a = np.arange(te, te + ((le - te) % n) + 1) % n
    b = np.arange(le, le + ((te - le) % n) + 1) % n
    return (a, b) if surface[a, 1].mean() >= surface[b, 1].mean() else (b, a)


def to_selig(surface: torch.Tensor) -> torch.Tensor | list[torch.Tensor]:
    """Closed surface loops ``(B, S, 2)`` -> Selig order: from the upper trailing-edge point over the
    upper surface to the leading edge and along the lower surface to the lower trailing-edge point.

    A sharp trailing edge (one vertex) is repeated at the end; a blunt one (two vertices joined by a
    mostly vertical base edge) is not. Returns a list of ``(P, 2)`` tensors (P may differ per loop).
    """
    out = []
    for s in surface:
        area = 0.5 * (s[:, 0] * torch.roll(s[:, 1], -1) - torch.roll(s[:, 0], -1) * s[:, 1]).sum()
        if float(area.detach()) < 0:
            s = torch.flip(s, dims=[0])  # counter-clockwise: upper surface from TE to LE first
        n, sd = len(s), s.detach()
        j = int(torch.argmax(sd[:, 0]))
        nxt, prv = (j + 1) % n, (j - 1) % n
        d_next, d_prev = (sd[nxt] - sd[j]).abs(), (sd[j] - sd[prv]).abs()
        if float(d_next[1]) > float(d_next[0]):  # j is the lower TE point, the next one the upper
            out.append(torch.roll(s, -nxt, dims=0))
        elif float(d_prev[1]) > float(d_prev[0]):  # j is the upper TE point
            out.append(torch.roll(s, -j, dims=0))
        else:
            r = torch.roll(s, -j, dims=0)
            out.append(torch.cat([r, r[:1]], dim=0))
    return out


def nearest_edge(points: np.ndarray, loop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point ``(P, 2)`` to the closed polygon ``loop`` ``(S, 2)`` and the index of the
    nearest edge (edge ``i`` joins vertex ``i`` to ``i + 1``): two ``(P,)`` arrays."""
    closed = np.vstack([loop, loop[:1]])
    best = np.full(len(points), np.inf)
    edge = np.zeros(len(points), dtype=int)
    for i, (a, b) in enumerate(zip(closed[:-1], closed[1:])):
        d = b - a
        t = np.clip(((points - a) @ d) / max(float(d @ d), 1e-30), 0.0, 1.0)
        dist = np.linalg.norm(points - (a + t[:, None] * d), axis=1)
        closer = dist < best
        best[closer], edge[closer] = dist[closer], i
    return best, edge


def distance_to_loop(points: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """Distance of each point ``(P, 2)`` to the closed polygon ``loop`` ``(S, 2)``: ``(P,)``."""
    return nearest_edge(points, loop)[0]


def protrusion(points: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """How far each point ``(P, 2)`` lies outside the closed polygon ``loop`` ``(S, 2)``: its distance to
    the polygon where it is outside, 0 inside, ``(P,)``. The containment check of a bounding constraint
    on a whole outline rather than on the template's vertices."""
    from matplotlib.path import Path as PolyPath

    inside = PolyPath(np.vstack([loop, loop[:1]])).contains_points(points, radius=0.0)
    return np.where(inside, 0.0, distance_to_loop(points, loop))


def enclose(loop: np.ndarray, points: np.ndarray, clearance: float = 1e-5, rounds: int = 100) -> np.ndarray:
    """``loop`` ``(S, 2)`` with vertices moved outward until every point ``(P, 2)`` lies inside it.

    Each round, every edge that has points outside it is moved along its outward normal by their largest
    protrusion plus ``clearance`` (both its vertices; a vertex of two such edges takes both moves), until
    no point is outside (at most ``rounds`` rounds). Only vertices next to an offending point move, each
    by about the protrusion it fixes: the containment repair of a bounding constraint, whose polygon
    (the CFD mesh's wall) must hold the whole initial outline, not only its vertices.
    """
    s = np.array(loop, dtype=float)
    n = len(s)
    sign = 1.0 if 0.5 * np.sum(s[:, 0] * np.roll(s[:, 1], -1) - np.roll(s[:, 0], -1) * s[:, 1]) > 0 else -1.0
    from matplotlib.path import Path as PolyPath

    for _ in range(rounds):
        dist, edge = nearest_edge(points, s)
        bad = ~PolyPath(np.vstack([s, s[:1]])).contains_points(points, radius=0.0) & (dist > 0)  # protrusion > 0
        if not bad.any():
            break
        d = np.roll(s, -1, axis=0) - s  # edge i: vertex i -> i + 1
        push = np.zeros(n)
        np.maximum.at(push, edge[bad], dist[bad] + clearance)
        normal = sign * np.stack([d[:, 1], -d[:, 0]], axis=1) / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-30)
        move = push[:, None] * normal
        s = s + move + np.roll(move, 1, axis=0)  # edge i moves vertices i and i + 1
    return s
