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
- still running otherwise, and ``max_iter`` (capped) when the cap comes first.

Cd and Cl of a settled run are the means over the window, not the last iteration's values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.cfd.conditions import SolverControls


#: A limit cycle's amplitude holds: the second half of the window spans at least this fraction of the first's.
STEADY_AMPLITUDE = 0.9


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
