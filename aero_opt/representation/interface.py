"""The ``MeshRepresentation`` interface that optimisers and surrogates see."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
import torch

from aero_opt.mesh.model import Mesh


@dataclass
class Encoding:
    """The result of encoding a point cloud.

    Attributes:
        z: ``(d,)`` latent code.
        mesh: The decoded mesh.
        loss: Final value of the encoding loss.
        seconds: Wall time of the encoding.
    """

    z: torch.Tensor
    mesh: Mesh
    loss: float
    seconds: float


class MeshRepresentation(ABC):
    """Maps a latent code to a complete CFD mesh (paper Eq. 1).

    Implementations provide :meth:`decode` and :meth:`encode` (and :meth:`load` for their checkpoints,
    found by :func:`~aero_opt.representation.registry.load_representation`); :meth:`surface` follows from
    :meth:`decode`, and an implementation may override it with a faster path that gives the same vertices.
    Callers see only this interface.
    """

    latent_dim: int
    template: Mesh

    @abstractmethod
    def decode(self, z: torch.Tensor, post: str = "none") -> torch.Tensor:
        """All vertex positions, differentiable in ``z``; ``post`` names a mesh post-processing step
        (``none``, or the implementation's own, e.g. the auto-decoder's ``am`` and ``exact``).

        Shapes:
            z: ``(d,)`` or ``(B, d)``. Returns ``(N, 2)`` or ``(B, N, 2)``.
        """

    @abstractmethod
    def encode(self, points: np.ndarray, settings=None, progress=None) -> Encoding:
        """Fit a latent code to an unordered surface point cloud ``(P, 2)`` (paper Eq. 3) with the
        implementation's ``settings``; ``progress(step, loss)`` is called along the way when given."""

    @classmethod
    def load(cls, path, template=None, device: str = "auto") -> "MeshRepresentation":
        """Load a trained representation from its checkpoint, decoding on ``template`` (default: its own)."""
        raise NotImplementedError(f"{cls.__name__} has no checkpoint loader")

    def surface(self, z: torch.Tensor) -> torch.Tensor:
        """Airfoil surface vertices in loop order, differentiable in ``z``.

        Shapes:
            z: ``(d,)`` or ``(B, d)``. Returns ``(B, S, 2)`` (``B = 1`` for one code).
        """
        v = self.decode(z.reshape(-1, self.latent_dim))
        return v.index_select(-2, self._surface_index(v.device))

    def _surface_index(self, device: torch.device) -> torch.Tensor:
        """The template's surface-vertex index ``(S,)`` as a tensor on ``device``, made once per device and
        template (the template's array is read-only; torch is given a copy)."""
        cache = self.__dict__.setdefault("_surface_index_cache", {})
        hit = cache.get(str(device))
        if hit is None or hit[0] is not self.template:
            hit = cache[str(device)] = (self.template, torch.as_tensor(np.array(self.template.surface, dtype=np.int64), device=device))
        return hit[1]

    def decode_mesh(self, z: torch.Tensor) -> Mesh:
        """The decoded :class:`Mesh` (no gradient)."""
        with torch.no_grad():
            v = self.decode(z.reshape(-1)).detach().cpu().double().numpy()
        return self.template.with_vertices(v, name=f"{self.template.name}-decoded")
