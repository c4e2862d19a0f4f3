"""Mirror symmetry about the chord line: at alpha 0 the mirrored airfoil has the same drag and pressure.

The mirror of a closed surface loop is ``(x, -y)`` with the loop order reversed (so the orientation,
and which way the outward normal points, stay the same); vertex 0 (the trailing edge) stays first.
Training uses it to double the data; prediction averages the network over a surface and its mirror,
which makes the surrogate exactly equivariant: mirrored input, mirrored Cp, the same Cd, opposite Cl.
"""

from __future__ import annotations

import torch


def mirror_index(n: int, device: torch.device | str | None = None) -> torch.Tensor:
    """Index ``(n,)`` of the mirrored loop: vertex i of the mirror is vertex ``(n - i) % n`` of the original.

    The map is its own inverse, so the same index takes per-vertex values back.
    """
    return (-torch.arange(n, device=device)) % n


def mirror_surface(surface: torch.Tensor) -> torch.Tensor:
    """Shapes: surface ``(B, S, 2)`` -> the mirrored loops ``(B, S, 2)``."""
    idx = mirror_index(surface.shape[1], surface.device)
    return surface[:, idx] * torch.tensor([1.0, -1.0], dtype=surface.dtype, device=surface.device)


def symmetrized(net: torch.nn.Module, surface: torch.Tensor) -> torch.Tensor:
    """The mean of ``net`` on the surface and (mapped back) on its mirror; valid at alpha 0 only.

    Shapes:
        surface: ``(B, S, 2)`` -> per-vertex values ``(B, S)``.
    """
    b = surface.shape[0]
    out = net(torch.cat([surface, mirror_surface(surface)]))  # one batch: batch norm is in eval mode
    return 0.5 * (out[:b] + out[b:][:, mirror_index(surface.shape[1], surface.device)])
