"""The stop rule's verdicts on known histories (aero_opt.cfd.convergence)."""

import numpy as np
import pytest

from aero_opt.cfd.conditions import SolverControls
from aero_opt.cfd.convergence import assess, cycle_means
from aero_opt.errors import ConfigError

IT = np.arange(40_000)
RULE = SolverControls(max_iter=60_000, min_iter=12_000, window=4_000, cd_tol=0.03, drift_tol=0.002, cycle_after=20_000)


def test_a_damped_oscillation_converges_to_its_mean():
    cd = 0.05 + 0.01 * np.exp(-IT / 3000) * np.cos(IT / 500)
    assert assess(cd[:10_000], RULE).verdict == "running"  # before min_iter
    a = assess(cd[:20_000], RULE)
    assert a.verdict == "converged" and a.cd == pytest.approx(0.05, rel=1e-3)
    assert a.band <= 0.03 * 0.05 and a.drift <= 0.002 * 0.05


def test_a_narrow_band_that_still_drifts_is_not_converged():
    cd = 0.05 * (1 + 0.05 * IT / IT[-1])  # 0.5 % over a window, well inside a 3 % band
    a = assess(cd, RULE)
    assert a.band <= 0.03 * a.cd and a.verdict == "running"
    band_only = SolverControls(max_iter=60_000, min_iter=12_000, window=4_000, cd_tol=0.03)
    assert assess(cd, band_only).verdict == "converged"


def test_a_limit_cycle_is_oscillating_with_its_mean():
    cd = 0.05 + 0.005 * np.sin(2 * np.pi * IT / 800)
    assert assess(cd[:15_000], RULE).verdict == "running"  # before cycle_after
    a = assess(cd[:25_000], RULE)
    assert a.verdict == "oscillating" and a.cd == pytest.approx(0.05, abs=1e-6) and a.band == pytest.approx(0.01, rel=1e-3)
    no_cycles = SolverControls(max_iter=60_000, min_iter=12_000, window=4_000, cd_tol=0.03, drift_tol=0.002)
    assert assess(cd, no_cycles).verdict == "running"


def test_a_decaying_oscillation_is_not_a_limit_cycle():
    """Its mean over whole cycles holds still too, but its amplitude shrinks: it runs on and converges."""
    cd = 0.05 + 0.005 * np.exp(-IT / 8000) * np.sin(2 * np.pi * IT / 800)
    rule = SolverControls(max_iter=60_000, min_iter=12_000, window=4_000, cd_tol=0.01, drift_tol=0.002, cycle_after=20_000)
    verdicts = [assess(cd[:n], rule).verdict for n in range(20_000, 40_001, 500)]
    assert "oscillating" not in verdicts and verdicts[-1] == "converged"


def test_a_cycle_on_a_ramp_is_still_running():
    cd = 0.05 + 2e-7 * IT + 0.005 * np.sin(2 * np.pi * IT / 800)
    assert assess(cd, RULE).verdict == "running"


def test_a_strided_history_gives_the_same_verdict():
    cd = 0.05 + 0.01 * np.exp(-IT / 3000) * np.cos(IT / 500)
    full, strided = assess(cd[:20_000], RULE), assess(cd[9:20_000:10], RULE, iteration=20_000)
    assert full.verdict == strided.verdict == "converged"
    assert strided.cd == pytest.approx(full.cd, rel=1e-4)


def test_cycle_means_average_whole_cycles():
    x = 1.0 + np.sin(2 * np.pi * np.arange(10_000) / 900 + 0.3)
    all_, first, second = cycle_means(x)
    assert all_ == pytest.approx(1.0, abs=1e-3) and first == pytest.approx(second, abs=1e-3)
    assert cycle_means(x[:2000]) is None  # two cycles only


@pytest.mark.parametrize("key, value", [("drift_tol", -0.1), ("cycle_after", -1), ("cycle_after", 1.5)])
def test_controls_reject_bad_values(key, value):
    with pytest.raises(ConfigError, match=f"controls.{key}"):
        SolverControls(max_iter=100, min_iter=10, window=10, cd_tol=0.01, **{key: value})



def test_the_fixed_point_of_a_damped_oscillation_is_its_limit():
    """``c + A exp(-t / tau) cos(w t)`` is an exact autoregressive process of order 2: its fixed point is
    ``c`` from a window in which the oscillation is still 40 % of ``c`` wide."""
    from aero_opt.cfd.convergence import fixed_point

    t = np.arange(0, 9000, 50.0)
    x = 0.05 + 0.01 * np.exp(-t / 6000) * np.cos(2 * np.pi * t / 4000)
    assert np.ptp(x) > 0.3 * 0.05 and abs(np.mean(x) - 0.05) > 1e-4
    assert fixed_point(x) == pytest.approx(0.05, abs=1e-9)
    assert fixed_point(0.05 + 0.01 * np.exp(t / 6000) * np.cos(2 * np.pi * t / 4000)) is None  # growing


def test_the_trend_projects_an_approach_and_agrees_with_itself():
    from aero_opt.cfd.convergence import trend

    cd = 0.05 + 0.004 * np.exp(-IT / 5000) * np.cos(2 * np.pi * IT / 3000) + 0.002 * np.exp(-IT / 8000)
    value, spread = trend(cd[:20_000], window=9000)
    assert value == pytest.approx(0.05, rel=1e-5) and spread < 1e-6
    strided, _ = trend(cd[9:20_000:10], window=9000, stride=10)
    assert strided == pytest.approx(value, rel=1e-5)
    assert trend(cd[:17_000], window=9000) is None  # shorter than the two windows


def test_the_trend_rule_stops_a_slow_transient_early_at_its_projected_value():
    """A slowly damped oscillation: the band-and-drift rule waits until the band has narrowed to 1 %, the
    trend rule stops as soon as the projections agree, and reports the limit, not the window's mean."""
    cd = 0.05 + 0.01 * np.exp(-IT / 7000) * np.cos(2 * np.pi * IT / 4000)
    band = SolverControls(max_iter=60_000, min_iter=9_000, window=9_000, cd_tol=0.01, drift_tol=0.002)
    proj = SolverControls(max_iter=60_000, min_iter=9_000, window=9_000, cd_tol=0.01, drift_tol=0.002, trend_tol=0.002)
    stop = lambda rule: next((n for n in range(9_000, 40_001, 100) if assess(cd[:n], rule).settled), None)  # noqa: E731
    n_band, n_proj = stop(band), stop(proj)
    assert n_proj == 18_000 and n_band > 30_000  # as soon as two windows exist, against 1.9 times later
    a = assess(cd[:n_proj], proj)
    assert a.verdict == "converged" and a.basis == "trend" and a.cd == pytest.approx(0.05, rel=1e-4)
    assert abs(np.mean(cd[n_proj - 9000 : n_proj]) - 0.05) > 1e-3 * 0.05  # the window's mean is further off
