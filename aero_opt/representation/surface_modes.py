"""Surface modes: Hicks-Henne bumps added to a latent design, for shapes the latent space does not hold.

A study's design surface is the decoded shape of the latent code plus the initial airfoil's residual
(:class:`~aero_opt.representation.outline.DesignSurface`). With ``representation: {bumps: {...}}`` it also
carries ``2 x count`` bump coefficients: ``count`` Hicks-Henne bumps on each side, centres evenly spread
over ``centres`` (x/c of the initial outline), each moving the side's vertices vertically by ``scale``
chords per unit of its coefficient. The bumps are linear in their coefficients and fixed in x, so the
design stays differentiable, starts at the initial airfoil (all coefficients 0) and can draw local
thickening (the aft thickening of a drag-minimised section under a bounding constraint) that a latent
space trained on smooth families does not hold. This is the classical Hicks-Henne parameterisation of
ADODG case 1's published optima (e.g. SU2: 20 bumps) on top of the learned one.

Study YAML::

    representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}

A list of such mappings stacks bump sets (:class:`BumpStack`): their coefficients follow one another in
the list's order, so a design saved with the first sets starts a study with more at zero coefficients
for the added ones (e.g. broad, smooth bumps on top of a loop's narrow ones)::

    bumps: [{count: 10, centres: [0.05, 0.95], scale: 0.02}, {count: 5, centres: [0.5, 0.9], width: 1.0}]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.config_utils import is_number
from aero_opt.errors import ConfigError

BUMP_KEYS = ("count", "centres", "width", "scale")


@dataclass(frozen=True)
class BumpModes:
    """The ``representation.bumps`` mapping of a study YAML.

    Attributes:
        count: Bumps per side (the design gains ``2 * count`` coefficients).
        centres: ``(lo, hi)``: the first and last bump centre (x/c), the others evenly between.
        width: The Hicks-Henne width exponent (larger: narrower bumps).
        scale: Chords moved at a bump's centre per unit of its coefficient (sets the coefficients'
            size next to the latent code's, which the optimiser's step length is tuned for).
    """

    count: int = 10
    centres: tuple[float, float] = (0.05, 0.95)
    width: float = 3.0
    scale: float = 0.02

    @property
    def n_modes(self) -> int:
        return 2 * self.count

    @property
    def sets(self) -> tuple["BumpModes", ...]:
        """This set alone (a :class:`BumpStack` has several): callers treat both alike."""
        return (self,)

    @property
    def prefixes(self) -> tuple[int, ...]:
        """The coefficient counts a saved design may carry: none (a latent code) or all."""
        return (0, self.n_modes)

    @classmethod
    def from_mapping(cls, raw, where: str) -> "BumpModes":
        """Validate ``raw`` (a mapping with some of :data:`BUMP_KEYS`); errors name ``where`` and the field."""
        if not isinstance(raw, dict):
            raise ConfigError(f"{where}: expected a mapping such as {{count: 10, centres: [0.05, 0.95]}} (got {raw!r})")
        bad = sorted(set(raw) - set(BUMP_KEYS))
        if bad:
            raise ConfigError(f"{where}: unknown key(s) {bad}; expected some of {sorted(BUMP_KEYS)}")
        n = raw.get("count", cls.count)
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 50:
            raise ConfigError(f"{where}.count: expected an integer from 1 to 50 (bumps per side; got {n!r})")
        c = raw.get("centres", list(cls.centres))
        if (not isinstance(c, (list, tuple)) or len(c) != 2 or not all(is_number(v) for v in c)
                or not 0 < c[0] <= c[1] < 1 or (n > 1 and c[0] == c[1])):  # fmt: skip
            raise ConfigError(f"{where}.centres: expected [lo, hi] with 0 < lo < hi < 1 (x/c of the first and last "
                              f"bump centre; got {c!r})")  # fmt: skip
        w = raw.get("width", cls.width)
        if not is_number(w) or not 0 < w <= 20:
            raise ConfigError(f"{where}.width: expected a number in (0, 20] (the Hicks-Henne exponent; got {w!r})")
        s = raw.get("scale", cls.scale)
        if not is_number(s) or not 0 < s <= 0.1:
            raise ConfigError(f"{where}.scale: expected a number in (0, 0.1] chords per unit coefficient (got {s!r})")
        return cls(n, (float(c[0]), float(c[1])), float(w), float(s))

    def record(self) -> dict:
        """The YAML mapping of these modes (what a summary records)."""
        return {"count": self.count, "centres": list(self.centres), "width": self.width, "scale": self.scale}


@dataclass(frozen=True)
class BumpStack:
    """A list of bump sets (``representation.bumps: [{...}, {...}]``), their coefficients in list order.

    Attributes:
        sets: The :class:`BumpModes` of each set.
    """

    sets: tuple[BumpModes, ...]

    @property
    def n_modes(self) -> int:
        return sum(m.n_modes for m in self.sets)

    @property
    def prefixes(self) -> tuple[int, ...]:
        """The coefficient counts of the first 0, 1, ... all sets: the lengths a saved design may have."""
        return tuple(int(v) for v in np.cumsum([0] + [m.n_modes for m in self.sets]))

    def record(self) -> list[dict]:
        return [m.record() for m in self.sets]


def parse_bumps(raw, where: str) -> "BumpModes | BumpStack":
    """``representation.bumps``: one mapping (a :class:`BumpModes`) or a list of them (a :class:`BumpStack`)."""
    if isinstance(raw, list):
        if not raw:
            raise ConfigError(f"{where}: expected a mapping or a non-empty list of mappings (got [])")
        sets = tuple(BumpModes.from_mapping(r, f"{where}[{i}]") for i, r in enumerate(raw))
        if sum(m.n_modes for m in sets) > 200:
            raise ConfigError(f"{where}: expected at most 100 bumps per side in all (got {sum(m.count for m in sets)})")
        return BumpStack(sets)
    return BumpModes.from_mapping(raw, where)


def bump_basis(outline: np.ndarray, leading_edge: int, modes: "BumpModes | BumpStack") -> np.ndarray:
    """The bump modes on a surface in template order, ``(2 * count, S, 2)``.

    ``outline`` ``(S, 2)``: the initial surface (vertex 0 at the trailing edge, the upper side up to the
    leading-edge vertex ``leading_edge``, then the lower side back). Mode ``j < count`` moves the upper
    side up by ``scale * b(x)`` (bump ``j``), mode ``count + j`` the lower side; both vanish at the
    leading and trailing edges, so the two sides stay joined there. A :class:`BumpStack` gives its sets'
    bases one after the other, ``(n_modes, S, 2)``.
    """
    if len(modes.sets) > 1:
        return np.concatenate([bump_basis(outline, leading_edge, m) for m in modes.sets], axis=0)
    from aero_opt.airfoils.perturb import hicks_henne

    outline = np.asarray(outline, dtype=float)
    n = len(outline)
    if not 0 < leading_edge < n - 1:
        raise ValueError(f"expected a leading-edge index inside the loop (got {leading_edge} of {n})")
    x = outline[:, 0]
    xi = np.clip((x - x.min()) / (x.max() - x.min()), 0.0, 1.0)
    upper = np.arange(n) <= leading_edge
    centres = np.linspace(modes.centres[0], modes.centres[1], modes.count)
    basis = np.zeros((modes.n_modes, n, 2))
    for j, xc in enumerate(centres):
        b = modes.scale * hicks_henne(xi, float(xc), modes.width)
        basis[j, upper, 1] = b[upper]
        basis[modes.count + j, ~upper, 1] = b[~upper]
    basis[:, [0, leading_edge], :] = 0.0  # the edges stay where the outline has them
    return basis
