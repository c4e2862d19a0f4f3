"""Losses of the paper's Eq. 4: L_dist (Eq. 5), L_reg (Eq. 13), L_dec (Eq. 14), L_z (Eq. 15), and Chamfer (Eq. 18)."""

from __future__ import annotations

from dataclasses import dataclass

import torch

Tensor = torch.Tensor


@dataclass(frozen=True)
class LossWeights:
    """Weights of Eq. 4 (paper Sec. III.D)."""

    dist: float = 3e3
    reg: float = 1e3
    dec: float = 1e-3
    z: float = 1e-4


def point_segment_sq_distance(points: Tensor, a: Tensor, b: Tensor) -> Tensor:
    """Squared distances from every point to every segment.

    Shapes:
        points: ``(..., P, 2)``; a, b: ``(..., E, 2)`` segment ends. Returns ``(..., E, P)``.
    """
    ab = (b - a).unsqueeze(-2)  # (..., E, 1, 2)
    ap = points.unsqueeze(-3) - a.unsqueeze(-2)  # (..., E, P, 2)
    t = ((ap * ab).sum(-1) / (ab * ab).sum(-1).clamp_min(1e-30)).clamp(0.0, 1.0)
    closest = a.unsqueeze(-2) + t.unsqueeze(-1) * ab
    return ((points.unsqueeze(-3) - closest) ** 2).sum(-1)


def distance_loss(surface: Tensor, targets: Tensor) -> Tensor:
    """Eq. 5: mean over surface vertices of the squared distance to the nearest target point, plus
    mean over surface edges of the squared distance of the nearest target point to the edge.

    Shapes:
        surface: ``(B, S, 2)`` decoded surface loop; targets: ``(B, P, 2)`` point clouds. Returns ``(B,)``.
    """
    d_vert = torch.cdist(surface, targets) ** 2  # (B, S, P)
    term1 = d_vert.min(dim=-1).values.mean(-1)
    nxt = torch.roll(surface, -1, dims=-2)
    d_edge = point_segment_sq_distance(targets, surface, nxt)  # (B, S, P)
    term2 = d_edge.min(dim=-1).values.mean(-1)
    return term1 + term2


def reg_loss(K: Tensor, vertices: Tensor) -> Tensor:
    """Eq. 13: ``||K v||^2`` per sample. vertices ``(B, N, 2)``, K sparse ``(R, 2N)``; returns ``(B,)``."""
    flat = vertices.reshape(vertices.shape[0], -1).T  # (2N, B)
    r = K @ flat
    return (r**2).sum(0)


def dec_loss(displacement: Tensor) -> Tensor:
    """Eq. 14: mean squared vertex displacement per sample; ``(B, N, 2)`` -> ``(B,)``."""
    return (displacement**2).sum(-1).mean(-1)


def z_loss(z: Tensor) -> Tensor:
    """Eq. 15: squared latent norm per sample; ``(B, d)`` -> ``(B,)``."""
    return (z**2).sum(-1)


def chamfer_distance(a: Tensor, b: Tensor) -> Tensor:
    """Eq. 18: symmetric mean squared nearest-neighbour distance; ``(..., n, 2)``, ``(..., m, 2)`` -> ``(...)``."""
    d = torch.cdist(a, b) ** 2
    return d.min(-1).values.mean(-1) + d.min(-2).values.mean(-1)
