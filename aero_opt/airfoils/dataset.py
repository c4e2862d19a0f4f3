"""Seeded training/test sets of the paper (Sec. III.D, IV.A).

T = 1000 training and 100 test random NACA 4/5-digit profiles, each sampled
with 600 surface points, and a fixed list of 50 non-NACA UIUC test airfoils
(AG, RG and Eppler series and others).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from aero_opt.airfoils.naca import naca
from aero_opt.airfoils.sampling import resample
from aero_opt.airfoils.spec import load_airfoil
from aero_opt.errors import AeroOptError

UIUC_TEST_AIRFOILS: tuple[str, ...] = (
    # AG series (Drela)
    "ag03", "ag04", "ag08", "ag09", "ag10", "ag11", "ag12", "ag13", "ag14", "ag16",
    "ag17", "ag18", "ag19", "ag23", "ag24", "ag25", "ag26", "ag27", "ag34", "ag35",
    # RG series
    "rg12", "rg12a", "rg14", "rg1410", "rg149", "rg1495", "rg15", "rg8",
    # Eppler low-Reynolds-number series
    "e168", "e174", "e180", "e186", "e193", "e205", "e210", "e214", "e221", "e231",
    "e325", "e331", "e374", "e387", "e395", "e423", "e472", "e540", "e562", "e591",
    # others used in the paper's validation (Sec. IV.C.2)
    "clarky", "sd6060",
)  # fmt: skip


def random_naca_designations(count: int, seed: int) -> list[str]:
    """``count`` distinct random NACA designations, about half 4- and half 5-digit.

    4-digit: camber 0-9 %, position 1-9 tenths (0 when uncambered), thickness
    6-24 %. 5-digit: design-lift digit 1-4, camber position 1-5 (2-5 for
    reflex), standard or reflex, thickness 6-24 %.
    """
    rng = np.random.default_rng(seed)
    seen: set[str] = set()
    out: list[str] = []
    while len(out) < count:
        t = int(rng.integers(6, 25))
        if rng.random() < 0.5:
            m = int(rng.integers(0, 10))
            p = 0 if m == 0 else int(rng.integers(1, 10))
            d = f"{m}{p}{t:02d}"
        else:
            q = int(rng.integers(0, 2))
            P = int(rng.integers(1 + q, 6))
            L = int(rng.integers(1, 5))
            d = f"{L}{P}{q}{t:02d}"
        if d not in seen:
            seen.add(d)
            out.append(d)
    return out


@dataclass(frozen=True)
class AirfoilSet:
    """Named surface samples: ``points[i]`` is an ``(n, 2)`` outline of ``names[i]``."""

    names: tuple[str, ...]
    points: np.ndarray  # (count, n, 2)


def naca_set(designations: list[str], n_points: int = 600, progress: bool = False) -> AirfoilSet:
    """Sample each designation with ``n_points`` cosine-spaced points by arc length."""
    items = tqdm(designations, desc="NACA profiles", unit="airfoil", disable=not progress)
    pts = np.stack([resample(naca(d, n_points=801), n_points).coords for d in items])
    return AirfoilSet(names=tuple(f"naca:{d}" for d in designations), points=pts)


def uiuc_set(names: tuple[str, ...] = UIUC_TEST_AIRFOILS, n_points: int = 600, progress: bool = False) -> AirfoilSet:
    """Sample UIUC airfoils (normalised) with ``n_points`` cosine-spaced points by arc length."""
    items = tqdm(names, desc="UIUC airfoils", unit="airfoil", disable=not progress)
    pts = np.stack([resample(load_airfoil(f"uiuc:{n}"), n_points).coords for n in items])
    return AirfoilSet(names=tuple(f"uiuc:{n}" for n in names), points=pts)


def paper_split(seed: int = 0, n_train: int = 1000, n_test: int = 100) -> tuple[list[str], list[str]]:
    """Disjoint training and test NACA designations from one seed."""
    designations = random_naca_designations(n_train + n_test, seed)
    return designations[:n_train], designations[n_train:]


VALIDATION_SEED = 2024  # the draw of UIUC validation airfoils: fixed, independent of a training seed


def uiuc_pool() -> list[str]:
    """The sorted names of the UIUC database without :data:`UIUC_TEST_AIRFOILS`: what training may draw from."""
    from aero_opt.airfoils import uiuc as uiuc_db

    return sorted(set(uiuc_db.names()) - set(UIUC_TEST_AIRFOILS))


#: The outline limits :func:`uiuc_where` takes: each bounds the :class:`Airfoil` method of its name.
UIUC_LIMITS = ("max_thickness", "max_camber")


def uiuc_where(names: list[str] | tuple[str, ...], count: int | None = None, **limits: float) -> list[str]:
    """The first ``count`` (default: all) UIUC airfoils of ``names`` whose outline meets every limit, in
    the given order (files are read only until ``count`` have passed).

    ``limits`` are ``max_thickness`` and ``max_camber`` (chords, of the normalised outline,
    :meth:`Airfoil.max_thickness` and :meth:`Airfoil.max_camber`). Files that do not read are left out.
    """
    unknown = sorted(set(limits) - set(UIUC_LIMITS))
    if unknown:
        raise ValueError(f"unknown outline limit(s) {unknown}; expected some of {list(UIUC_LIMITS)}")
    out: list[str] = []
    for name in names:
        if count is not None and len(out) >= count:
            break
        try:
            foil = load_airfoil(f"uiuc:{name}")
        except (AeroOptError, ValueError):
            continue
        if all(getattr(foil, key)() <= value for key, value in limits.items()):
            out.append(name)
    return out


def uiuc_validation_airfoils(count: int) -> tuple[str, ...]:
    """``count`` UIUC airfoils (a fixed seeded draw, never :data:`UIUC_TEST_AIRFOILS`) that a broad
    training with ``uiuc_validation: count`` leaves out, for choosing settings without the test list.
    The draw for a smaller count is the start of the draw for a larger one. A few database files do not
    read; they stay in the draw (training skips them anyway) and evaluations skip them."""
    pool = uiuc_pool()
    order = np.random.default_rng(VALIDATION_SEED).permutation(len(pool))
    return tuple(pool[i] for i in order[:count])


def broad_set(naca_designations: list[str], uiuc: int, perturbed: int, n_points: int = 600, seed: int = 0,
              height: float = 0.03, progress: bool = False, validation: int = 0) -> AirfoilSet:  # fmt: skip
    """A training set beyond NACA: the given NACA profiles, ``uiuc`` UIUC airfoils (a seeded draw of the
    aerosandbox database without :data:`UIUC_TEST_AIRFOILS` and without the first ``validation`` airfoils
    of :func:`uiuc_validation_airfoils`; -1: all of them) and ``perturbed`` smooth variants of those and
    of NACA 0012 (:func:`aero_opt.airfoils.perturb.random_variant`, a quarter of them of NACA 0012, the
    design issue's baseline). Airfoils that do not read or resample are skipped. Each is sampled with
    ``n_points`` cosine-spaced points by arc length."""
    from aero_opt.airfoils.perturb import random_variant

    rng = np.random.default_rng(seed)
    bases: list[tuple[str, object]] = [(f"naca:{d}", naca(d, n_points=801)) for d in naca_designations]
    held = set(uiuc_validation_airfoils(validation))
    pool = [n for n in uiuc_pool() if n not in held]
    chosen = pool if uiuc < 0 else [pool[i] for i in sorted(rng.choice(len(pool), min(uiuc, len(pool)), replace=False))]
    for name in tqdm(chosen, desc="UIUC airfoils", unit="airfoil", disable=not progress):
        try:
            bases.append((f"uiuc:{name}", load_airfoil(f"uiuc:{name}")))
        except (AeroOptError, ValueError):
            continue
    n0012 = ("naca:0012", naca("0012", n_points=801))
    items = list(bases)
    for k in range(perturbed):
        name, foil = n0012 if k % 4 == 0 else bases[int(rng.integers(0, len(bases)))]
        items.append((f"{name}~v{k}", random_variant(foil, rng, height)))
    names, pts = [], []
    for name, foil in tqdm(items, desc="broad training set", unit="airfoil", disable=not progress):
        try:
            p = resample(foil, n_points).coords
        except (AeroOptError, ValueError):
            continue
        if np.all(np.isfinite(p)):
            names.append(name)
            pts.append(p)
    return AirfoilSet(names=tuple(names), points=np.stack(pts))
