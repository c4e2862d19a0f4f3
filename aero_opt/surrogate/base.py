"""The ``Surrogate`` interface: surface mesh M^S plus flow conditions -> surface pressure, Cd, Cl."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path

import torch

from aero_opt.errors import SurrogateError


@dataclass(frozen=True)
class FlowConditions:
    """Flow conditions a surrogate is asked about.

    Attributes:
        mach: Freestream Mach number (inviscid transonic surrogates).
        alpha: Angle of attack in degrees.
        reynolds: Chord Reynolds number (viscous surrogates); ``None`` for inviscid flow.
    """

    mach: float = 0.85
    alpha: float = 0.0
    reynolds: float | None = None

    def __post_init__(self) -> None:
        if not (0.0 <= self.mach < 5.0):
            raise SurrogateError(f"expected a Mach number in [0, 5) (got {self.mach!r})")
        if not (-30.0 <= self.alpha <= 30.0):
            raise SurrogateError(f"expected alpha in degrees within [-30, 30] (got {self.alpha!r})")
        if self.reynolds is not None and not (self.reynolds > 0):
            raise SurrogateError(f"expected a positive Reynolds number (got {self.reynolds!r})")


@dataclass
class Prediction:
    """What a surrogate returns for a batch of surfaces.

    Shapes:
        cp: ``(B, S)`` pressure coefficient at the surface vertices (empty ``(B, 0)`` when not predicted).
        cd: ``(B,)`` drag coefficient.
        cl: ``(B,)`` lift coefficient.
    """

    cp: torch.Tensor
    cd: torch.Tensor
    cl: torch.Tensor


def as_batch(surface: torch.Tensor) -> tuple[torch.Tensor, bool]:
    """``(S, 2)`` or ``(B, S, 2)`` -> ``(B, S, 2)`` and whether the input was a single surface."""
    if not isinstance(surface, torch.Tensor):
        raise SurrogateError(f"expected the surface as a torch tensor of shape (S, 2) or (B, S, 2) (got {type(surface).__name__})")
    if surface.dim() == 2:
        surface, single = surface.unsqueeze(0), True
    else:
        single = False
    if surface.dim() != 3 or surface.shape[-1] != 2 or surface.shape[1] < 8:
        raise SurrogateError(f"expected surface vertices of shape (S, 2) or (B, S, 2) with S >= 8 (got {tuple(surface.shape)})")
    if not torch.is_floating_point(surface):
        raise SurrogateError(f"expected a floating-point surface tensor (got {surface.dtype})")
    if not bool(torch.isfinite(surface).all()):
        raise SurrogateError("the surface contains NaN or inf")
    return surface, single


class Surrogate(ABC):
    """Predicts surface pressure and forces from the decoded surface mesh M^S.

    The surface is the ordered loop of airfoil surface vertices (edges join consecutive
    vertices and the last to the first), in decoded-mesh order. Implement :meth:`predict`;
    :meth:`save` and :meth:`load` are optional (trained surrogates).

    Attributes:
        name: The registry (YAML) name.
        differentiable: Whether gradients of the outputs reach the vertex positions.
        surface_template: The mesh template whose surfaces it was trained on, the default template to
            decode on for it (``""``: none in particular).
        required_vertices: The number of surface vertices it takes (``None``: any).
    """

    name: str = ""
    differentiable: bool = True
    surface_template: str = ""
    required_vertices: int | None = None

    def check_conditions(self, conditions: FlowConditions) -> None:
        """Raise :class:`SurrogateError` when it cannot predict at ``conditions`` (default: it can at any)."""

    def checkpoint_id(self) -> str | None:
        """What identifies its trained state in reports (e.g. a file name and hash); ``None`` when it has none."""
        return None

    @abstractmethod
    def predict(self, surface: torch.Tensor, conditions: FlowConditions) -> Prediction:
        """Pressure and forces for ``surface`` ``(S, 2)`` or ``(B, S, 2)``; outputs are batched ``(B, ...)``."""

    def predict_members(self, surface: torch.Tensor, conditions: FlowConditions) -> list[Prediction]:
        """Each member's prediction, for a surrogate that is an ensemble (their spread measures how much it
        knows of ``surface``); a single model gives ``[predict(...)]``."""
        return [self.predict(surface, conditions)]

    def save(self, path: str | Path) -> Path:
        raise NotImplementedError(f"{type(self).__name__} has no trained state to save")

    @classmethod
    def load(cls, path: str | Path, device: str = "auto") -> Surrogate:
        raise NotImplementedError(f"{cls.__name__} has no trained state to load")
