"""Verdicts on a force history: when a run has settled, when it is a limit cycle, what its Cd is.

The runner asks :func:`assess` at every poll. A run is

- ``converged`` when Cd's range over the last ``window`` iterations is within the band tolerance
  (``cd_tol`` of its mean, or ``cd_abs_tol``, whichever is larger) and, with ``drift_tol`` > 0, the mean
  of the window's second half is within ``drift_tol`` of its first half's (a damped oscillation that
  still drifts fails the second test however narrow its band);
- ``oscillating`` (with ``cycle_after`` > 0, from that iteration on) when the band is too wide but the
  window's mean no longer moves: over whole cycles (from one upward crossing of the mean to another,
  at least four cycles) the mean of the first half of the cycles and of the second agree within the
  drift tolerance, and the oscillation does not decay (Cd's range over the window's second half is at
  least :data:`STEADY_AMPLITUDE` of its first half's; a decaying one runs on and converges). That is a
  limit cycle; its answer is the mean over the whole cycles, with the band, and running on would not
  narrow it;
- with ``trend_tol`` > 0, also settled when the window's trend is known: the means of its three blocks
  (over whole cycles where it oscillates) either do not move one way or move toward a limit
  geometrically, and the projected remaining change plus the last block's change is within ``trend_tol``
  of the mean (:func:`trend`). Its Cd is the projected final value: a drift that has almost died out
  no longer holds the run until the last of it has. ``converged`` when the band is narrow, ``oscillating``
  (a limit cycle at that value) when it is wide but its amplitude holds;
- still running otherwise, and ``max_iter`` (capped) when the cap comes first.

Cd and Cl of a settled run are the means over the window, not the last iteration's values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.cfd.conditions import SolverControls


#: A limit cycle's amplitude holds: the second half of the window spans at least this fraction of the first's.
STEADY_AMPLITUDE = 0.9

#: The trend's blocks: the window's means over this many consecutive parts.
TREND_BLOCKS = 3

#: The slowest decay the trend projects: successive block means' changes shrinking by at least this ratio
#: (a slower one's remaining change, ``d r / (1 - r)``, is too uncertain to project).
MAX_DECAY = 0.75


@dataclass(frozen=True)
class Assessment:
    """Where a Cd history stands.

    Attributes:
        verdict: ``converged``, ``oscillating`` or ``running``.
        cd: Mean Cd over the window (NaN before a window is full).
        band: Cd's range over the window.
        drift: Change of the mean between the window's halves.
    """

    verdict: str
    cd: float
    band: float
    drift: float

    @property
    def settled(self) -> bool:
        return self.verdict in ("converged", "oscillating")


def band_tolerance(mean: float, controls: SolverControls) -> float:
    """The largest Cd range over the window that counts as settled."""
    return max(controls.cd_tol * max(abs(mean), 1e-6), controls.cd_abs_tol)


def drift_tolerance(mean: float, controls: SolverControls) -> float:
    """The largest change of the window's mean that counts as not drifting (a tenth of the absolute band
    floor at least)."""
    return max(controls.drift_tol * max(abs(mean), 1e-6), 0.1 * controls.cd_abs_tol)


def assess(cd: np.ndarray, controls: SolverControls, iteration: int | None = None) -> Assessment:
    """The verdict on the Cd history ``cd`` ``(n,)`` (one value per iteration) under ``controls``.

    ``iteration`` is the history's last iteration when ``cd`` holds every ``k``-th value only
    (replays of stored histories); by default ``len(cd)``.
    """
    cd = np.asarray(cd, dtype=float)
    n_it = len(cd) if iteration is None else int(iteration)
    stride = max(1, n_it // max(len(cd), 1))
    w = max(2, controls.window // stride)
    if n_it < max(controls.min_iter, controls.window) or len(cd) < w:
        return Assessment("running", float("nan"), float("nan"), float("nan"))
    tail = cd[-w:]
    mean = float(np.mean(tail))
    band = float(np.ptp(tail))
    half = w // 2
    drift = abs(float(np.mean(tail[half:]) - np.mean(tail[:half])))
    narrow = band <= band_tolerance(mean, controls)
    steady = controls.drift_tol <= 0 or drift <= drift_tolerance(mean, controls)
    if controls.trend_tol > 0:
        t = trend(tail)
        tol = max(controls.trend_tol * max(abs(mean), 1e-6), 0.1 * controls.cd_abs_tol)
        if t is not None and t[1] <= tol:
            amplitude_holds = np.ptp(tail[half:]) >= STEADY_AMPLITUDE * np.ptp(tail[:half])
            if narrow:
                return Assessment("converged", t[0], band, t[1])
            if amplitude_holds:
                return Assessment("oscillating", t[0], band, t[1])
    if narrow and steady:
        return Assessment("converged", mean, band, drift)
    if controls.cycle_after > 0 and controls.drift_tol > 0 and n_it >= controls.cycle_after:
        cycles = cycle_means(tail)
        steady = np.ptp(tail[half:]) >= STEADY_AMPLITUDE * np.ptp(tail[:half])
        if cycles is not None and steady and abs(cycles[1] - cycles[2]) <= drift_tolerance(mean, controls):
            return Assessment("oscillating", cycles[0], band, abs(cycles[1] - cycles[2]))
    return Assessment("running", mean, band, drift)


def cycle_means(x: np.ndarray, min_cycles: int = 4) -> tuple[float, float, float] | None:
    """Means of ``x`` ``(n,)`` over whole cycles: all of them, their first half and their second half.

    A cycle runs from one upward crossing of the mean to the next; ``None`` with fewer than
    ``min_cycles`` cycles. Averaging over whole cycles keeps the phase of a slow oscillation out of
    the means, which a fixed window does not.
    """
    m = float(np.mean(x))
    up = np.flatnonzero((x[:-1] < m) & (x[1:] >= m)) + 1
    if len(up) < min_cycles + 1:
        return None
    k = len(up) // 2
    return float(np.mean(x[up[0] : up[-1]])), float(np.mean(x[up[0] : up[k]])), float(np.mean(x[up[k] : up[-1]]))


def block_means(x: np.ndarray, blocks: int = TREND_BLOCKS) -> np.ndarray:
    """Means of ``x`` ``(n,)`` over ``blocks`` consecutive parts ``(blocks,)``: over whole cycles (the
    cycles split evenly between the blocks) when ``x`` holds at least two per block, else over equal
    lengths. Whole cycles keep the phase of an oscillation out of the means."""
    m = float(np.mean(x))
    up = np.flatnonzero((x[:-1] < m) & (x[1:] >= m)) + 1
    if len(up) >= 2 * blocks + 1:
        edges = up[np.round(np.linspace(0, len(up) - 1, blocks + 1)).astype(int)]
    else:
        edges = np.round(np.linspace(0, len(x), blocks + 1)).astype(int)
    return np.array([np.mean(x[a:b]) for a, b in zip(edges[:-1], edges[1:])])


def trend(x: np.ndarray, blocks: int = TREND_BLOCKS) -> tuple[float, float] | None:
    """The value the history ``x`` ``(n,)`` is heading for, and how uncertain it is.

    From the block means (:func:`block_means`) and their changes ``d``: when the last two changes have
    opposite signs (no drift one way), the last block's mean, uncertain by the last change; when they
    shrink geometrically by a ratio ``r`` <= :data:`MAX_DECAY`, the last mean plus the remaining change of
    that series, ``d r / (1 - r)``, uncertain by that remaining change plus the last change. ``None`` for
    a drift that does not die out fast enough to project.
    """
    m = block_means(np.asarray(x, dtype=float), blocks)
    d = np.diff(m)
    d1, d2 = float(d[-2]), float(d[-1])
    if d1 * d2 <= 0:
        return float(m[-1]), abs(d2)
    r = d2 / d1
    if r > MAX_DECAY:
        return None
    rest = d2 * r / (1 - r)
    return float(m[-1] + rest), abs(rest) + abs(d2)
