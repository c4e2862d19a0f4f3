"""Stop rules replayed on whole Cd histories: where each rule stops, its verdict, how far off its Cd is.

Run: .venv/bin/python benchmarks/stop_rules.py

The histories are the fixed-length reference runs of ``benchmarks/cfd_cost.py`` (Euler, Mach 0.85,
alpha 0, 100,000 iterations on the ``coarse`` template, farfield 100 c; Cd kept every 10 iterations), read
from benchmarks/results/cfd_cost/histories/. The reference Cd of a run is the mean of its last 9,000
iterations. Each rule is :func:`aero_opt.cfd.convergence.assess` with its controls, asked every 100
iterations as the runner polls; it answers ``converged`` or ``oscillating`` (the window's mean is its Cd),
or the run reaches the rule's cap (``capped``: the last value is its Cd, as the runner reports it). The
shipped rule before verdicts reported the last value of a settled run too; its column says so. Wall time
at the stop is read from the reference run's own clock. Writes benchmarks/results/stop_rules.{md,json}.

The runs are split once, by their place in ``cfd_cost.pick_shapes`` (ordered by Cd, the formerly capped
last): NACA 0012 and every other shape choose the rule (``choice``), the shapes between them check it
(``check``), so both halves span the Cd range and each holds formerly capped shapes. Each rule's columns are
given for both halves; the shipped rule is picked on the ``choice`` half alone.
"""

from __future__ import annotations

import gzip
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)
from aero_opt.cfd.conditions import SolverControls  # noqa: E402
from aero_opt.cfd.convergence import assess  # noqa: E402

RUNS = ROOT / "benchmarks" / "results" / "cfd_cost" / "histories"
TOL_REL, TOL_ABS = 0.005, 0.5e-4  # the accuracy target: 0.5 % or 0.5 count, whichever is larger
SPREAD_WINDOWS = 4  # the reference's own spread: its last four 9,000-iteration means (iterations 64,000-100,000)


@dataclass(frozen=True)
class Rule:
    name: str
    controls: SolverControls
    last_value: bool = False  # report the last iteration's Cd (the former runner) instead of the window mean


def _c(window: int, band: float, drift: float = 0.0, cycles: int = 0, min_iter: int = 9000, max_iter: int = 60_000,
       abs_tol: float = 1e-4, trend: float = 0.0) -> SolverControls:  # fmt: skip
    return SolverControls(max_iter=max_iter, min_iter=min_iter, window=window, cd_tol=band, cd_abs_tol=abs_tol,
                          drift_tol=drift, cycle_after=cycles, trend_tol=trend)  # fmt: skip


RULES = [
    Rule("former: band 1 % over 9,000 (last value)", _c(9000, 0.01), last_value=True),
    Rule("band 1 % over 9,000", _c(9000, 0.01)),
    Rule("dataset: band 1 % + drift 0.2 % over 9,000, cycles from 40,000", _c(9000, 0.01, 0.002, 40_000)),
    Rule("band 1 % + drift 0.2 % over 9,000, cycles from 24,000", _c(9000, 0.01, 0.002, 24_000)),
    Rule("band 2 % + drift 0.1 % over 9,000, cycles from 24,000", _c(9000, 0.02, 0.001, 24_000)),
    Rule("band 3 % + drift 0.1 % over 6,000, cycles from 24,000", _c(6000, 0.03, 0.001, 24_000)),
    Rule("band 2 % + drift 0.1 % over 6,000, cycles from 24,000", _c(6000, 0.02, 0.001, 24_000)),
    Rule("band 3 % + drift 0.2 % over 4,000", _c(4000, 0.03, 0.002)),
    Rule("dataset + trend 0.2 % over 9,000", _c(9000, 0.01, 0.002, 40_000, trend=0.002)),
    Rule("dataset + trend 0.1 % over 9,000", _c(9000, 0.01, 0.002, 40_000, trend=0.001)),
    Rule("dataset + trend 0.3 % over 9,000", _c(9000, 0.01, 0.002, 40_000, trend=0.003)),
    Rule("dataset + trend 0.2 % over 6,000", _c(6000, 0.01, 0.002, 40_000, trend=0.002)),
    Rule("dataset + trend 0.05 % over 9,000", _c(9000, 0.01, 0.002, 40_000, trend=0.0005)),
]


def split() -> dict[str, str]:
    """``choice`` or ``check`` for each reference run's name (NACA 0012 and even places of the shape order
    choose)."""
    from cfd_cost import pick_shapes  # benchmarks/cfd_cost.py

    out = {"naca0012-template": "choice"}
    for i, shape in enumerate(pick_shapes(20)):
        out[shape["key"]] = "choice" if i % 2 == 0 else "check"
    return out

#: The rule the dataset ships (``aero_opt/samples/configs/default.yaml``), chosen on the ``choice`` half: the
#: most ``choice`` runs within the target, then the lowest median wall time there.
SHIPPED = "dataset + trend 0.1 % over 9,000"


def rule_named(name: str) -> Rule:
    return next(r for r in RULES if r.name == name)


def load_histories() -> dict[str, dict]:
    out = {}
    for p in sorted(RUNS.glob("*.json.gz")):
        with gzip.open(p, "rt") as fh:
            row = json.load(fh)
        out[row["name"]] = row
    return out


def replay(row: dict, rule: Rule) -> dict:
    """Where ``rule`` stops the reference run ``row``: iteration, verdict, Cd and wall time there."""
    stride = row["stride"]
    cd = np.asarray(row["Cd"], dtype=float)
    step = max(1, 100 // stride)
    cap = min(rule.controls.max_iter, stride * len(cd))
    verdict, k = "capped", cap // stride
    for n in range(step, cap // stride + 1, step):
        a = assess(cd[:n], rule.controls, iteration=n * stride)
        if a.settled:
            verdict, k = a.verdict, n
            break
    if verdict == "capped" or rule.last_value:
        value = float(cd[k - 1])
    else:
        value = assess(cd[:k], rule.controls, iteration=k * stride).cd
    clock = np.asarray(row["clock"], dtype=float)
    wall = float(np.interp(k * stride, clock[:, 0], clock[:, 1])) if len(clock) else float("nan")
    return {"iterations": k * stride, "verdict": verdict, "cd": value, "wall_s": round(wall, 1)}


def reference(row: dict) -> tuple[float, float]:
    """Mean Cd of the last 9,000 iterations and its range."""
    tail = np.asarray(row["Cd"], dtype=float)[-9000 // row["stride"] :]
    return float(np.mean(tail)), float(np.ptp(tail))


def reference_spread(row: dict, windows: int = SPREAD_WINDOWS) -> float:
    """How well the run knows its own reference: the range of the means of its last ``windows`` 9,000-iteration
    windows (0 for a history shorter than that). A settled run's windows agree to a fraction of the target;
    a run still in an irregular cycle at 100,000 iterations moves its 9,000-iteration mean by more than it,
    and no stop rule can be judged against that reference to the target."""
    cd = np.asarray(row["Cd"], dtype=float)
    w = 9000 // row["stride"]
    if len(cd) < windows * w:
        return 0.0
    means = [float(np.mean(cd[len(cd) - (j + 1) * w : len(cd) - j * w])) for j in range(windows)]
    return float(np.ptp(means))


def target(ref: float) -> float:
    """The largest error counted as within the target: 0.5 % of the reference or 0.5 count."""
    return max(TOL_REL * abs(ref), TOL_ABS)


def within(cd: float, ref: float) -> bool:
    return abs(cd - ref) <= target(ref)


def main() -> None:
    hists = load_histories()
    if not hists:
        sys.exit(f"no histories in {RUNS}: run benchmarks/cfd_cost.py first")
    refs = {h: reference(r) for h, r in hists.items()}
    halves = split()
    table, replays = [], []
    for rule in RULES:
        per = {h: replay(r, rule) for h, r in hists.items()}
        replays.append(per)
        for h, v in per.items():
            v["err_%"] = round(100 * (v["cd"] - refs[h][0]) / refs[h][0], 3)
            v["within_target"] = within(v["cd"], refs[h][0])
        for half in ("choice", "check"):
            part = [v for h, v in per.items() if halves.get(h) == half]
            if not part:
                continue
            verdicts = [v["verdict"] for v in part]
            table.append({"rule": rule.name, "half": half, "runs": len(part),
                          "median_iterations": int(np.median([v["iterations"] for v in part])),
                          "median_wall_s": round(float(np.median([v["wall_s"] for v in part])), 1),
                          "max_abs_err_%": round(max(abs(v["err_%"]) for v in part), 3),
                          "within_target": f"{sum(v['within_target'] for v in part)}/{len(part)}",
                          "converged": verdicts.count("converged"), "oscillating": verdicts.count("oscillating"),
                          "capped": verdicts.count("capped"),
                          "per_run": {h: v for h, v in per.items() if halves.get(h) == half}})  # fmt: skip
    out = ROOT / "benchmarks" / "results"
    (out / "stop_rules.json").write_text(json.dumps({"references": refs, "rules": table}, indent=2) + "\n")
    cols = ["rule", "half", "runs", "median_iterations", "median_wall_s", "max_abs_err_%", "within_target",
            "converged", "oscillating", "capped"]  # fmt: skip
    lines = ["# Stop rules replayed on Cd histories", "", "Command: `.venv/bin/python benchmarks/stop_rules.py`", "",
             f"{len(hists)} reference runs of `benchmarks/cfd_cost.py` (100,000 iterations each on `coarse`, farfield "
             "100 c; NACA 0012 from uniform flow, the other shapes from its converged fields). Reference Cd: the mean of "
             "the last 9,000 iterations. `within_target`: runs whose Cd at the stop is within 0.5 % (or 0.5 count) of "
             "the reference. Wall times are read from the reference runs' clocks (one core each, other jobs beside "
             "them). `half`: `choice` runs choose the shipped rule, `check` runs check it (split once by the runs' "
             "place in `cfd_cost.pick_shapes`).", "",
             f"Shipped (the dataset's rule): **{SHIPPED}**, for the most `choice` runs within the target, then the "
             "lowest median wall time there.", "",
             *table_lines(table, cols)]  # fmt: skip
    lines += ["", "Per run: iterations at the stop, verdict and Cd error against the reference. `ref spread`: the range of "
              "the run's last four 9,000-iteration means (iterations 64,000-100,000); where it exceeds the target (0.5 % "
              "or 0.5 count) the reference itself is not known to the target.", "",
              "| run | half | reference Cd | band last 9k | ref spread (count) | "
              + " | ".join(f"rule {i + 1}" for i in range(len(RULES))) + " |",
              "|---|---|---|---|---|" + "---|" * len(RULES)]  # fmt: skip
    for h in hists:
        cells = [f"{per[h]['iterations']} {per[h]['verdict'][:4]} ({per[h]['err_%']:+.2f} %)" for per in replays]
        lines.append(f"| {h.split('|')[0]} | {halves.get(h, '-')} | {refs[h][0]:.5f} | {refs[h][1]:.1e} | "
                     f"{1e4 * reference_spread(hists[h]):.2f} | "
                     + " | ".join(cells) + " |")  # fmt: skip
    lines += ["", "Rules: " + "; ".join(f"{i + 1}. {r.name}" for i, r in enumerate(RULES)) + "."]
    (out / "stop_rules.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
