"""A batch study's SBO rounds side by side: per airfoil the OpenFOAM Cd of each round's optimum and the incumbent.

Command: `.venv/bin/python benchmarks/batch_rounds.py` (writes `benchmarks/results/batch_rounds.md`/`.json`)

Each round is a batch study over the same airfoils whose report `benchmarks/studies.py` keeps in
`benchmarks/results/studies/NAME/summary.json` (default: `batch-bounding`, then `batch-bounding-round2`, whose
surrogate was fine-tuned on the first round's runs). An airfoil's incumbent after round k is the lowest
OpenFOAM Cd of its optima in rounds 1..k that hold their constraints and contain their outline (1e-4 c), as in
a surrogate-based loop: a round that finds nothing better keeps the previous design. A round's median is over
the airfoils it has finished; the incumbent's median only once every round has finished all of them. Both
rounds' initial runs are the same OpenFOAM run (read from one store); the script checks that they agree.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from aero_opt.io_utils import atomic_write_text  # noqa: E402
from aero_opt.study.report import run_settled  # noqa: E402
from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)

COMMAND = ".venv/bin/python benchmarks/batch_rounds.py"
CONTAIN_TOL = 1e-4  # c: the bounding batch's containment tolerance


def _valid(row: dict) -> bool:
    """The round's optimum counts: it holds its constraints, contains its outline, and its CFD run settled (the
    batch report's own rule for the runs its median counts)."""
    return bool(row.get("feasible")) and float(row.get("outline_protrusion", 0.0)) <= CONTAIN_TOL and run_settled(row, "optimized")


def combine(rounds: list[list[dict]]) -> list[dict]:
    """Per airfoil (in the first round's order): its initial CFD Cd, each round's optimum (CFD and surrogate
    Cd, or None where that round has not finished it), and the incumbent after the last round that has.

    Raises:
        ValueError: two rounds ran the same airfoil's initial shape to different Cd (not the same case).
    """
    by_spec = [{r["spec"]: r for r in rows} for rows in rounds]
    out = []
    for spec in by_spec[0]:
        initial = by_spec[0][spec]["cd_cfd_initial"]
        entry = {"spec": spec, "cd_initial": initial, "rounds": [], "best": None, "best_round": None}
        for k, rows in enumerate(by_spec, start=1):
            r = rows.get(spec)
            if r is None:
                entry["rounds"].append(None)
                continue
            if r["cd_cfd_initial"] is not None and abs(r["cd_cfd_initial"] - initial) > 1e-9:
                raise ValueError(f"{spec}: round {k}'s initial Cd {r['cd_cfd_initial']} is not round 1's {initial}")
            valid = _valid(r)
            entry["rounds"].append({"cd_cfd": r["cd_cfd_optimized"], "cd_surrogate": r["cd_optimized"], "valid": valid,
                                    "oscillating": r["cfd"]["optimized"].get("status") == "oscillating",
                                    "change": r["cd_cfd_optimized"] / initial - 1.0 if r["cd_cfd_optimized"] else None})  # fmt: skip
            if valid and (entry["best"] is None or r["cd_cfd_optimized"] < entry["best"]):
                entry["best"], entry["best_round"] = r["cd_cfd_optimized"], k
        entry["best_change"] = entry["best"] / initial - 1.0 if entry["best"] is not None else None
        out.append(entry)
    return out


def medians(entries: list[dict], n_rounds: int) -> dict:
    """Median CFD change of each round over the airfoils it finished, and of the incumbent when all finished."""
    res = {}
    for k in range(n_rounds):
        ch = [e["rounds"][k]["change"] for e in entries if e["rounds"][k] and e["rounds"][k]["valid"]]
        res[f"round {k + 1}"] = (statistics.median(ch), len(ch)) if ch else (None, 0)
    complete = all(all(r is not None for r in e["rounds"]) for e in entries)
    best = [e["best_change"] for e in entries if e["best_change"] is not None]
    res["incumbent"] = (statistics.median(best), len(best)) if complete and best else (None, len(best))
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", nargs="+", default=["batch-bounding", "batch-bounding-round2"])
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/batch_rounds"))
    args = ap.parse_args()
    rounds = []
    for name in args.rounds:
        f = ROOT / "benchmarks/results/studies" / name / "summary.json"
        if not f.is_file():
            raise SystemExit(f"{f}: no such report (run .venv/bin/python benchmarks/studies.py {name} [--so-far])")
        rounds.append(json.loads(f.read_text())["rows"])
    try:
        entries = combine(rounds)
    except ValueError as exc:
        raise SystemExit(str(exc)) from None
    n = len(rounds)

    def pct(v):
        return f"{100 * v:+.1f} %" if v is not None else "-"

    rows = []
    for e in entries:
        row = {"airfoil": e["spec"], "Cd init (CFD)": f"{e['cd_initial']:.5f}"}
        for k, r in enumerate(e["rounds"], start=1):
            if r is None:
                row[f"round {k}: CFD (sur.)"], row[f"round {k}"] = "not run yet", "-"
                continue
            mark = (" ~" if r["oscillating"] else "") + ("" if r["valid"] else " (not valid)")
            row[f"round {k}: CFD (sur.)"] = f"{r['cd_cfd']:.5f}{mark} ({r['cd_surrogate']:.5f})"
            row[f"round {k}"] = pct(r["change"])
        row["incumbent"] = f"{pct(e['best_change'])} (round {e['best_round']})" if e["best"] is not None else "-"
        rows.append(row)
    med = medians(entries, n)
    lines = ["# Bounding batch: SBO rounds", "", f"Command: `{COMMAND} --rounds {' '.join(args.rounds)}`.", "",
             "Rounds: " + ", ".join(f"{k + 1} `benchmarks/results/studies/{name}/summary.json`" for k, name in enumerate(args.rounds))
             + ". `CFD (sur.)`: OpenFOAM's Cd of the round's optimum (`~`: a limit cycle, at its mean) and the "
             "surrogate's prediction in brackets. `incumbent`: the lowest OpenFOAM Cd over the rounds, each optimum "
             f"holding its constraints and containing its outline within {CONTAIN_TOL:g} c.", "",
             *table_lines(rows), ""]  # fmt: skip
    for name, (m, count) in med.items():
        if name == "incumbent" and m is None:
            lines.append(f"Median change, incumbent: not yet (every round must finish all {len(entries)} airfoils; "
                         f"{count} have a valid optimum so far).")  # fmt: skip
        else:
            lines.append(f"Median OpenFOAM Cd change, {name}: {pct(m)} over {count} airfoils.")
    for fam in ("naca", "uiuc"):
        best = [e["best_change"] for e in entries if e["spec"].startswith(fam) and e["best_change"] is not None]
        if best and med["incumbent"][0] is not None:
            lines.append(f"Incumbent median, {fam.upper()}: {pct(statistics.median(best))} over {len(best)}.")
    improved = sum(1 for e in entries if e["best_round"] and e["best_round"] > 1)
    lines += [f"A later round improved on round 1 for {improved} of {len(entries)} airfoils.", ""]
    out = Path(args.out)
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines))
    atomic_write_text(out.with_suffix(".json"), json.dumps({"command": COMMAND, "rounds": args.rounds, "airfoils": entries,
                                                            "medians": {k: {"median": m, "n": c} for k, (m, c) in med.items()}}, indent=1))  # fmt: skip
    print(out.with_suffix(".md"))


if __name__ == "__main__":
    main()
