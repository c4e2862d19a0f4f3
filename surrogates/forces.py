"""Differentiable pressure forces on a closed 2D surface loop (inviscid Cd and Cl from Cp)."""

from __future__ import annotations

import math

import torch


def signed_area(surface: torch.Tensor) -> torch.Tensor:
    """Shoelace area of closed loops ``(B, S, 2)`` -> ``(B,)``; positive when counter-clockwise."""
    x, y = surface[..., 0], surface[..., 1]
    return 0.5 * (x * torch.roll(y, -1, dims=-1) - torch.roll(x, -1, dims=-1) * y).sum(-1)


def _edge_terms(surface: torch.Tensor, cp: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Per edge (edge i joins vertex i and i + 1): the outward normal times the edge length, ``n_x`` and
    ``n_y`` (whatever the loop's orientation), and the mean Cp of its two vertices; each ``(B, S)``."""
    t = torch.roll(surface, -1, dims=-2) - surface  # (B, S, 2)
    orient = torch.sign(signed_area(surface)).detach().unsqueeze(-1)  # (B, 1)
    return orient * t[..., 1], -orient * t[..., 0], 0.5 * (cp + torch.roll(cp, -1, dims=-1))


def pressure_force_coefficients(surface: torch.Tensor, cp: torch.Tensor, alpha_deg: float = 0.0,
                                chord: float = 1.0) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """Cd and Cl of the pressure force, C_F = -(1/c) * closed-loop integral of Cp n ds.

    Cp is linear along each edge (trapezoidal rule); n is the outward normal whatever
    the loop's orientation. Differentiable in both ``surface`` and ``cp``.

    Shapes:
        surface: ``(B, S, 2)`` ordered closed loop; cp: ``(B, S)``. Returns ``(B,)``, ``(B,)``.
    """
    nx, ny, cp_edge = _edge_terms(surface, cp)
    fx = -(cp_edge * nx).sum(-1) / chord
    fy = -(cp_edge * ny).sum(-1) / chord
    a = math.radians(alpha_deg)
    cd = fx * math.cos(a) + fy * math.sin(a)
    cl = -fx * math.sin(a) + fy * math.cos(a)
    return cd, cl


def edge_drag_contributions(surface: torch.Tensor, cp: torch.Tensor, alpha_deg: float = 0.0,
                            chord: float = 1.0) -> torch.Tensor:  # fmt: skip
    """The pressure drag of each edge (edge i joins vertex i and i + 1); they sum to the Cd of
    :func:`pressure_force_coefficients` (to rounding), so a Cd error can be traced along the surface.

    Shapes:
        surface: ``(B, S, 2)`` ordered closed loop; cp: ``(B, S)``. Returns ``(B, S)``.
    """
    nx, ny, cp_edge = _edge_terms(surface, cp)
    a = math.radians(alpha_deg)
    return -(cp_edge * (nx * math.cos(a) + ny * math.sin(a))) / chord
