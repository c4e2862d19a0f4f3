"""The :class:`Airfoil` outline and its normalisation to unit chord."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.airfoils.spline import OutlineSpline
from aero_opt.airfoils.validation import check_outline, check_points

# Relative tolerance below which the trailing edge counts as closed.
_CLOSED_TE_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Airfoil:
    """An ordered airfoil outline in Selig order.

    The outline runs from the trailing edge over the upper surface to the
    leading edge and back along the lower surface to the trailing edge. For a
    closed trailing edge the first and last points coincide.

    Attributes:
        name: Display name, e.g. ``"NACA 2412"``.
        coords: ``(n, 2)`` float array of outline points.
    """

    name: str
    coords: np.ndarray

    def __post_init__(self) -> None:
        coords = np.ascontiguousarray(self.coords, dtype=float)
        check_points(coords, source=self.name)
        coords.setflags(write=False)
        object.__setattr__(self, "coords", coords)

    @property
    def n_points(self) -> int:
        return int(self.coords.shape[0])

    @property
    def trailing_edge_gap(self) -> float:
        """Distance between the first and last outline points."""
        return float(np.linalg.norm(self.coords[0] - self.coords[-1]))

    @property
    def is_closed(self) -> bool:
        chord = np.ptp(self.coords[:, 0])
        return self.trailing_edge_gap <= _CLOSED_TE_TOL * max(chord, 1.0)

    def loop(self) -> np.ndarray:
        """Outline as a closed loop without the duplicated trailing-edge point.

        Returns:
            ``(m, 2)`` array; segment ``i`` joins ``loop[i]`` and ``loop[(i+1) % m]``.
        """
        return self.coords[:-1].copy() if self.is_closed else self.coords.copy()

    def leading_edge_index(self) -> int:
        """Index of the outline point farthest from the trailing-edge midpoint."""
        te = 0.5 * (self.coords[0] + self.coords[-1])
        return int(np.argmax(np.linalg.norm(self.coords - te, axis=1)))

    def _sides(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Upper and lower surface heights ``(2001,)`` of a normalised outline at ``x`` ``(2001,)`` in [0, 1]."""
        le = self.leading_edge_index()
        upper = self.coords[: le + 1][::-1]
        lower = self.coords[le:]
        x = np.linspace(0.0, 1.0, 2001)
        return x, np.interp(x, upper[:, 0], upper[:, 1]), np.interp(x, lower[:, 0], lower[:, 1])

    def max_thickness(self) -> float:
        """Maximum vertical thickness of a normalised outline (chords)."""
        _, yu, yl = self._sides()
        return float(np.max(yu - yl))

    def max_camber(self) -> float:
        """Largest height of the mean line (halfway between the surfaces) above or below the chord of a
        normalised outline (chords; NACA 2412: 0.02)."""
        _, yu, yl = self._sides()
        return float(np.max(np.abs(0.5 * (yu + yl))))

    def validated(self) -> "Airfoil":
        """Check that the outline does not cross itself; returns ``self``."""
        check_outline(self.loop(), source=self.name)
        return self

    def normalized(self) -> "Airfoil":
        """Translate, rotate and scale so that LE is (0, 0) and TE is (1, 0).

        The leading edge is the outline point farthest from the trailing-edge
        midpoint (refined on a cubic spline of the outline), as in the paper
        (Sec. III.D: chord 1, LE at (0,0), TE at (1,0)).
        """
        spline = OutlineSpline(self)
        te = 0.5 * (self.coords[0] + self.coords[-1])
        le = spline.point(spline.leading_edge_parameter())
        return self._mapped(te, le, name=self.name)

    def _mapped(self, te: np.ndarray, le: np.ndarray, name: str) -> "Airfoil":
        from aero_opt.errors import GeometryError

        chord_vec = te - le
        chord = float(np.linalg.norm(chord_vec))
        if not np.isfinite(chord) or chord <= 1e-12:
            raise GeometryError(f"{name}: zero chord (leading and trailing edge coincide)")
        c, s = chord_vec / chord
        rot = np.array([[c, s], [-s, c]])
        coords = (self.coords - le) @ rot.T / chord
        return Airfoil(name=name, coords=coords)
