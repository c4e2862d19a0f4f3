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
- with ``trend_tol`` > 0, also settled when the history's projected final Cd is known: the fixed points
  of an autoregressive model of the decaying transient, fitted on the last two windows, agree within
  ``trend_tol`` of the mean (:func:`trend`). Its Cd is that projection: a slowly damped oscillation, or
  a drift that has almost died out, no longer holds the run until its last percent has.
  ``oscillating`` (a limit cycle at that value) when the band is wide and its amplitude holds,
  ``converged`` otherwise;
- still running otherwise, and ``max_iter`` (capped) when the cap comes first.

Cd of a settled run is the verdict's (the window's mean, a limit cycle's mean over whole cycles, or the
trend's projection, :attr:`Assessment.basis`), not the last iteration's value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.cfd.conditions import SolverControls


#: A limit cycle's amplitude holds: the second half of the window spans at least this fraction of the first's.
STEADY_AMPLITUDE = 0.9

#: The trend's model: autoregressive terms, and the history's sampling (iterations) it is fitted on.
TREND_ORDER = 6
TREND_SPACING = 50

#: The trend's windows: this many, one after the other (disjoint: staggered, overlapping windows agree by
#: chance while the transient still moves, 5 % off on a replayed run).
TREND_WINDOWS = 2


@dataclass(frozen=True)
class Assessment:
    """Where a Cd history stands.

    Attributes:
        verdict: ``converged``, ``oscillating`` or ``running``.
        cd: Its Cd (see ``basis``; NaN before a window is full).
        band: Cd's range over the window.
        drift: Change of the mean between the window's halves (of a projection: its uncertainty).
        basis: What ``cd`` is: ``window`` (the window's mean), ``cycles`` (the mean over whole cycles) or
            ``trend`` (the projected final value, :func:`trend`).
    """

    verdict: str
    cd: float
    band: float
    drift: float
    basis: str = "window"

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
        t = trend(cd, controls.window, stride)
        tol = max(controls.trend_tol * max(abs(mean), 1e-6), 0.1 * controls.cd_abs_tol)
        if t is not None and t[1] <= tol:
            cycle = not narrow and np.ptp(tail[half:]) >= STEADY_AMPLITUDE * np.ptp(tail[:half])
            return Assessment("oscillating" if cycle else "converged", t[0], band, t[1], "trend")
    if narrow and steady:
        return Assessment("converged", mean, band, drift)
    if controls.cycle_after > 0 and controls.drift_tol > 0 and n_it >= controls.cycle_after:
        cycles = cycle_means(tail)
        steady = np.ptp(tail[half:]) >= STEADY_AMPLITUDE * np.ptp(tail[:half])
        if cycles is not None and steady and abs(cycles[1] - cycles[2]) <= drift_tolerance(mean, controls):
            return Assessment("oscillating", cycles[0], band, abs(cycles[1] - cycles[2]), "cycles")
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


def fixed_point(x: np.ndarray, order: int = TREND_ORDER) -> float | None:
    """The value a decaying history ``x`` ``(n,)`` (evenly spaced) is heading for.

    An autoregressive model ``x[i] = c + sum_k a_k x[i - k]`` (``order`` terms, least squares) holds the
    transient's decaying modes, a damped oscillation among them; its fixed point ``c / (1 - sum a_k)`` is
    where the history ends when they have died out. ``None`` when the model grows (a root outside the
    unit circle) or has no fixed point.
    """
    x = np.asarray(x, dtype=float)
    if len(x) < 4 * order:
        return None
    scale = float(np.mean(x))
    y = x - scale  # centred: the fit's intercept is small and well conditioned
    lhs = np.column_stack([np.ones(len(y) - order)] + [y[order - k : len(y) - k] for k in range(1, order + 1)])
    coef, *_ = np.linalg.lstsq(lhs, y[order:], rcond=None)
    a = coef[1:]
    if not np.all(np.isfinite(coef)) or abs(1.0 - a.sum()) < 1e-9:
        return None
    if np.abs(np.roots(np.r_[1.0, -a])).max() > 1.0 + 1e-6:
        return None
    return scale + float(coef[0] / (1.0 - a.sum()))


def trend(cd: np.ndarray, window: int, stride: int = 1) -> tuple[float, float] | None:
    """The projected final Cd of the history ``cd`` ``(n,)`` (every ``stride``-th iteration) and how far
    the projections disagree.

    :data:`TREND_WINDOWS` consecutive windows of ``window`` iterations, the last ending now, each give the
    fixed point of their history (:func:`fixed_point`, sampled every :data:`TREND_SPACING` iterations);
    the answer is the latest, its uncertainty their range. Disjoint windows agree only when the final
    value is known from either. ``None`` while any of them has none or the history is shorter than the
    windows.
    """
    cd = np.asarray(cd, dtype=float)
    step = max(1, TREND_SPACING // stride)
    w = window // stride
    if len(cd) < TREND_WINDOWS * w:
        return None
    values = []
    for j in range(TREND_WINDOWS):
        end = len(cd) - j * w
        v = fixed_point(cd[end - w : end][::-1][::step][::-1])  # sampled back from the window's last value
        if v is None:
            return None
        values.append(v)
    return values[0], float(np.ptp(values))
