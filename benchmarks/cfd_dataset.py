"""What the CFD dataset holds: samples by status and source, convergence (iterations, wall time), the
Cd/Cl spread, and every failure with its reason. Doubles as the check that Euler runs on decoded
meshes converge like the template run (issue 4).

Run: .venv/bin/python benchmarks/cfd_dataset.py [--data data/cfd-dataset-r20.sqlite]
Writes benchmarks/results/cfd_dataset.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import Counter
from pathlib import Path

from aero_opt.cfd.store import SampleStore

ROOT = Path(__file__).resolve().parents[1]


def _template_run() -> str:
    """How many iterations the template's NACA 0012 run from uniform flow took, read from cfd_validation.json."""
    path = ROOT / "benchmarks/results/cfd_validation.json"
    if not path.is_file():
        return "(`cfd_validation.json` is missing: run benchmarks/cfd_validation.py for the template's own run.)"
    runs = [r for r in json.loads(path.read_text()).get("euler", []) if r.get("mesh") == "coarse"]
    if not runs:
        return ""
    return (f"The `coarse` template's NACA 0012 run from uniform flow took {runs[0]['iterations']:,} iterations "
            f"(`cfd_validation.md`).")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(ROOT / "data" / "cfd-dataset-r20.sqlite"))
    args = ap.parse_args()
    with SampleStore(args.data, readonly=True) as store:
        rows = store.samples(status=None)
    by = Counter((s.source, s.status) for s in rows)
    ok = [s for s in rows if s.status == "converged"]
    warm = [s for s in ok if "started from" in s.reason]
    stats = {"n": len(rows), "by_source_status": {f"{a}/{b}": n for (a, b), n in sorted(by.items())},
             "converged": len(ok), "median_iterations": statistics.median([s.iterations for s in ok]) if ok else None,
             "median_wall_s": statistics.median([s.wall_time for s in ok]) if ok else None,
             "median_iterations_nearest_warm_start": statistics.median([s.iterations for s in warm]) if warm else None,
             "cd_range": [min(s.cd for s in ok), max(s.cd for s in ok)] if ok else None,
             "cl_range": [min(s.cl for s in ok), max(s.cl for s in ok)] if ok else None,
             "openfoam": sorted({s.openfoam for s in ok}),
             "failures": [{"spec": s.spec, "status": s.status, "reason": s.reason} for s in rows if s.status != "converged"]}  # fmt: skip
    shown = Path(args.data).resolve()
    shown = shown.relative_to(ROOT) if shown.is_relative_to(ROOT) else shown
    lines = ["# CFD dataset", "", "Command: `.venv/bin/python benchmarks/cfd_dataset.py`.", "", f"`{shown}`: {len(rows)} samples, {len(ok)} converged "
             f"(Euler, rhoCentralFoam {', '.join(stats['openfoam'])}, meshes decoded on `coarse`).", "",
             "| source | status | samples |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {a} | {b} | {n} |" for (a, b), n in sorted(by.items())]
    if ok:
        lines += ["", f"- Converged runs: median {stats['median_iterations']:.0f} iterations, median {stats['median_wall_s']:.0f} s "
                  f"wall time per run (one core each, two runs side by side). Runs warm-started from the nearest stored "
                  f"sample: median {stats['median_iterations_nearest_warm_start'] or float('nan'):.0f} iterations. "
                  f"{_template_run()}",
                  f"- Cd {stats['cd_range'][0]:.4f} to {stats['cd_range'][1]:.4f}; Cl {stats['cl_range'][0]:.3f} to "
                  f"{stats['cl_range'][1]:.3f}.",
                  "- Converged means the same stop rule as the template runs: Cd's range over the last 9,000 iterations "
                  "below 1 % of its mean, or below one drag count where that is larger (the floor came after the first 199 runs, "
                  "which had 8 capped runs, all with Cd below 0.02)."]  # fmt: skip
    if stats["failures"]:
        lines += ["", "Not converged or failed:", "", "| airfoil | status | reason |", "|---|---|---|"]
        lines += [f"| {f['spec']} | {f['status']} | {f['reason']} |" for f in stats["failures"]]
    res = ROOT / "benchmarks" / "results"
    (res / "cfd_dataset.md").write_text("\n".join(lines) + "\n")
    (res / "cfd_dataset.json").write_text(json.dumps(stats, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
