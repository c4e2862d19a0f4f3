"""Smooth perturbations of an airfoil outline: Hicks-Henne bumps, thickness scaling, aft loading.

They make the variants that a design space near an airfoil must hold (thickened, thicker aft, flatter
upper surface, more aft camber): the bump designs of a study's multi-start and the perturbed shapes of a
broad representation training set (:func:`aero_opt.airfoils.dataset.broad_set`).
"""

from __future__ import annotations

import math

import numpy as np

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.config_utils import is_number
from aero_opt.errors import ConfigError


def hicks_henne(x: np.ndarray, centre: float, width: float = 3.0) -> np.ndarray:
    """The Hicks-Henne bump ``sin(pi x^(ln 0.5 / ln centre))^width``: 1 at ``x = centre``, 0 at x = 0 and 1."""
    if not 0.0 < centre < 1.0:
        raise ValueError(f"expected a bump centre in (0, 1) (got {centre})")
    e = math.log(0.5) / math.log(centre)
    return np.sin(math.pi * np.clip(x, 0.0, 1.0) ** e) ** width


def _upper_mask(c: np.ndarray) -> np.ndarray:
    """Selig order: the points up to the leading edge (smallest x) are the upper surface."""
    return np.arange(len(c)) <= int(np.argmin(c[:, 0]))


def thickened(airfoil: Airfoil, bumps: list[tuple[float, float]], width: float = 3.0) -> Airfoil:
    """``airfoil`` with bumps ``(centre, height)`` added outward: up on the upper surface, down on the lower."""
    c = np.array(airfoil.coords, dtype=float)
    dy = sum(h * hicks_henne(c[:, 0], xc, width) for xc, h in bumps)
    c[:, 1] += np.where(_upper_mask(c), 1.0, -1.0) * dy
    return Airfoil(f"{airfoil.name} +{len(bumps)} bump(s)", c)


def bumped(airfoil: Airfoil, upper: list[tuple[float, float]], lower: list[tuple[float, float]],
           width: float = 3.0) -> Airfoil:  # fmt: skip
    """``airfoil`` with signed bumps ``(centre, dy)`` on each side separately (dy > 0 moves a point up)."""
    c = np.array(airfoil.coords, dtype=float)
    up = _upper_mask(c)
    for side, bumps in ((up, upper), (~up, lower)):
        dy = sum((h * hicks_henne(c[:, 0], xc, width) for xc, h in bumps), np.zeros(len(c)))
        c[side, 1] += dy[side]
    return Airfoil(f"{airfoil.name} bumped", c)


def scaled_thickness(airfoil: Airfoil, factor: float) -> Airfoil:
    """``airfoil`` with its thickness distribution scaled by ``factor`` about its camber line (x kept)."""
    from scipy.interpolate import interp1d

    c = np.array(airfoil.coords, dtype=float)
    up = _upper_mask(c)
    upper, lower = c[up], c[~up]
    lo = interp1d(lower[:, 0], lower[:, 1], bounds_error=False, fill_value="extrapolate")
    hi = interp1d(upper[::-1, 0], upper[::-1, 1], bounds_error=False, fill_value="extrapolate")
    camber = 0.5 * (hi(c[:, 0]) + lo(c[:, 0]))
    c[:, 1] = camber + factor * (c[:, 1] - camber)
    return Airfoil(f"{airfoil.name} x{factor:.3g} thickness", c)


def aft_loaded(airfoil: Airfoil, height: float, centre: float = 0.8, width: float = 3.0) -> Airfoil:
    """``airfoil`` with aft camber: both sides moved by ``height`` times a bump at ``centre``."""
    c = np.array(airfoil.coords, dtype=float)
    c[:, 1] += height * hicks_henne(c[:, 0], centre, width)
    return Airfoil(f"{airfoil.name} aft {height:+.3g}", c)


def check_bumps(height, centres, where_height: str, where_centres: str) -> tuple[float, tuple[float, float]]:
    """The validated largest bump height (chords) and range of bump centres (x/c) of a bump design of
    experiments; a ConfigError names the field (``where_height``, ``where_centres``)."""
    if not is_number(height) or not 0 < height <= 0.1:
        raise ConfigError(f"{where_height}: expected a bump height in (0, 0.1] chords (got {height!r})")
    if (not isinstance(centres, list) or len(centres) != 2 or not all(is_number(c) for c in centres)
            or not 0 < centres[0] < centres[1] < 1):  # fmt: skip
        raise ConfigError(f"{where_centres}: expected [lo, hi] with 0 < lo < hi < 1 (x/c of the bump centres; got {centres!r})")
    return float(height), (float(centres[0]), float(centres[1]))


def bump_variants(airfoil: Airfoil, n: int, height: float, seed: int = 0,
                  centres: tuple[float, float] = (0.2, 0.95)) -> list[tuple[list[tuple[float, float]], Airfoil]]:  # fmt: skip
    """``n`` thickened variants of ``airfoil`` with the bumps that made them: one or two outward bumps each,
    centres uniform in ``centres`` (x/c), heights uniform in [0.2, 1] x ``height`` (chords); seeded.

    Returns:
        ``(bumps, variant)`` pairs, ``bumps`` as ``[(centre, height), ...]`` for :func:`thickened`.
    """
    lo, hi = centres
    if not 0.0 < lo < hi < 1.0:
        raise ValueError(f"expected bump centres 0 < lo < hi < 1 (got {centres})")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        k = int(rng.integers(1, 3))
        bumps = [(float(rng.uniform(lo, hi)), float(rng.uniform(0.2, 1.0) * height)) for _ in range(k)]
        out.append((bumps, thickened(airfoil, bumps)))
    return out


def random_variant(airfoil: Airfoil, rng: np.random.Generator, height: float = 0.03) -> Airfoil:
    """One smooth random variant of ``airfoil``, drawn among: outward bumps (thicker), signed bumps on
    each side (camber and thickness moved), thickness x 0.8-1.3, aft loading of up to ``height`` / 2."""
    kind = int(rng.integers(0, 4))
    if kind == 0:
        bumps = [(float(rng.uniform(0.1, 0.9)), float(rng.uniform(0.2, 1.0) * height)) for _ in range(int(rng.integers(1, 3)))]
        return thickened(airfoil, bumps)
    if kind == 1:
        side = lambda: [(float(rng.uniform(0.1, 0.9)), float(rng.uniform(-0.5, 1.0) * height))]
        return bumped(airfoil, side(), [(xc, -h) for xc, h in side()])
    if kind == 2:
        return scaled_thickness(airfoil, float(rng.uniform(0.8, 1.3)))
    return aft_loaded(airfoil, float(rng.uniform(-0.5, 0.5) * height), centre=float(rng.uniform(0.6, 0.9)))
