"""Stop rules replayed on whole Cd histories: where each rule would have stopped, and how far off its Cd was.

Run: .venv/bin/python benchmarks/stop_rules.py

The histories are the fixed-length runs of ``benchmarks/farfield.py`` (NACA 0012, Mach 0.85, alpha 0, 60,000
iterations from uniform flow, one per farfield distance), read from runs/bench-farfield/. The reference Cd of
a run is the mean of its last 9,000 iterations. A rule is checked every 100 iterations, as the runner polls.
Writes benchmarks/results/stop_rules.{md,json}.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from aero_opt.cfd.conditions import SolverControls
from aero_opt.cfd.runner import cd_settled

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "runs" / "bench-farfield"
MIN_ITER = 12_000


def band_rule(window: int, tol: float):
    """The runner's rule (``cd_settled``): Cd's range over the last ``window`` iterations below ``tol`` times its mean."""
    controls = SolverControls(max_iter=10**6, min_iter=MIN_ITER, window=window, cd_tol=tol)
    return f"band: range over {window:,} < {100 * tol:g} %", lambda cd: cd_settled(cd, controls)


def drift_rule(window: int, band_tol: float, drift_tol: float):
    """Band and trend: the range over ``window`` below ``band_tol`` and the mean of the window's second half
    within ``drift_tol`` of its first half's (a damped oscillation still drifting fails the second test)."""

    def stop(cd: np.ndarray) -> bool:
        if len(cd) < max(MIN_ITER, window):
            return False
        t = cd[-window:]
        m = abs(np.mean(t))
        half = window // 2
        drift = abs(np.mean(t[half:]) - np.mean(t[:half]))
        return bool(np.ptp(t) <= band_tol * m and drift <= drift_tol * m)

    return f"band {100 * band_tol:g} % + drift {100 * drift_tol:g} % over {window:,}", stop


RULES = [band_rule(9000, 0.01), band_rule(9000, 0.03), band_rule(4500, 0.02), band_rule(2000, 0.01),
         drift_rule(4000, 0.03, 0.002), drift_rule(6000, 0.03, 0.002), drift_rule(4000, 0.05, 0.001)]  # fmt: skip


def replay(cd: np.ndarray, rule) -> int | None:
    for n in range(100, len(cd) + 1, 100):
        if rule(cd[:n]):
            return n
    return None


def main() -> None:
    runs = sorted(CACHE.glob("r*-*.json"), key=lambda p: float(p.name[1:].split("-")[0]))
    if not runs:
        sys.exit(f"no histories in {CACHE}: run benchmarks/farfield.py first")
    hists = {}
    for p in runs:
        row = json.loads(p.read_text())
        hists[f"farfield {row['radius']:g} c"] = np.asarray(row["history"]["Cd"], dtype=float)
    table = []
    for name, stop in RULES:
        its, errs = [], []
        for h, cd in hists.items():
            ref = float(np.mean(cd[-9000:]))
            n = replay(cd, stop)
            its.append(n)
            errs.append(None if n is None else 100 * (cd[n - 1] - ref) / ref)
        done = [e for e in errs if e is not None]
        table.append({"rule": name, "stopped": f"{len(done)}/{len(hists)}",
                      "median_iterations": int(np.median([n for n in its if n])) if done else None,
                      "max_abs_err_%": round(max(abs(e) for e in done), 3) if done else None,
                      "per_run": {h: {"iterations": n, "err_%": None if e is None else round(e, 3)}
                                  for h, n, e in zip(hists, its, errs)}})  # fmt: skip
    out = ROOT / "benchmarks" / "results"
    (out / "stop_rules.json").write_text(json.dumps(table, indent=2) + "\n")
    lines = ["# Stop rules replayed on Cd histories", "", "Command: `.venv/bin/python benchmarks/stop_rules.py`", "",
             f"{len(hists)} fixed-length Euler runs of NACA 0012 (Mach 0.85, alpha 0, 60,000 iterations; "
             "`benchmarks/farfield.py`), reference Cd = mean of the last 9,000 iterations, rules tested every 100 "
             f"iterations after {MIN_ITER:,}. One airfoil only: the rule to ship must also be replayed on the "
             "dataset's shapes, which store no history yet.", "",
             "| rule | stopped | median iterations | max abs Cd error % | " + " | ".join(hists) + " |",
             "|---|---|---|---|" + "---|" * len(hists)]  # fmt: skip
    for r in table:
        cells = [f"{v['iterations']} ({v['err_%']:+.2f} %)" if v["iterations"] else "never" for v in r["per_run"].values()]
        lines.append(f"| {r['rule']} | {r['stopped']} | {r['median_iterations']} | {r['max_abs_err_%']} | "
                     + " | ".join(cells) + " |")  # fmt: skip
    (out / "stop_rules.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
