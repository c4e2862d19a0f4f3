"""What the CFD dataset holds: samples by status and source, convergence (iterations, wall time), the
Cd/Cl spread, how well each settled run's stored Cp integrates to its stored Cd (by what the Cp is: the
window's mean or the last iteration's), and every failure with its reason. Doubles as the check that Euler runs on decoded
meshes converge like the template run (issue 4).

Run: .venv/bin/python benchmarks/cfd_dataset.py [--data STORE.sqlite ...]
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


VERDICTS = ("converged", "oscillating", "max_iter", "failed")


def cp_consistency(rows) -> dict[str, dict]:
    """Per ``status / Cp basis`` of the settled samples: how many, and the median |pressure integral of the
    stored Cp - stored Cd| in counts (the basis is the window's mean where the reason says ``Cp:``)."""
    import numpy as np
    import torch

    from surrogates.forces import pressure_force_coefficients

    errs: dict[str, list[float]] = {}
    for s in rows:
        if s.status not in ("converged", "oscillating") or len(s.cp) != len(s.surface) or not len(s.cp):
            continue
        cd = pressure_force_coefficients(torch.tensor(s.surface)[None], torch.tensor(s.cp)[None],
                                         alpha_deg=float(s.conditions.get("alpha", 0.0)))[0]  # fmt: skip
        basis = "window mean" if "Cp:" in s.reason else "last iteration"
        errs.setdefault(f"{s.status} / {basis}", []).append(1e4 * abs(float(cd[0]) - s.cd))
    return {k: {"n": len(v), "median_abs_count": round(float(np.median(v)), 2)} for k, v in sorted(errs.items())}


def store_section(path: Path) -> tuple[dict, list[str]]:
    """One store's statistics and its markdown section."""
    with SampleStore(path, readonly=True) as store:
        rows = store.samples(status=None)
    by = Counter((s.source, s.status) for s in rows)
    counts = Counter(s.status for s in rows)
    ok = [s for s in rows if s.status == "converged"]
    warm = [s for s in ok if "started from" in s.reason]
    templates = sorted({s.template for s in rows})
    stats = {"store": str(path), "n": len(rows), "templates": templates,
             "by_status": {v: counts.get(v, 0) for v in VERDICTS},
             "by_source_status": {f"{a}/{b}": n for (a, b), n in sorted(by.items())},
             "converged": len(ok), "median_iterations": statistics.median([s.iterations for s in ok]) if ok else None,
             "median_wall_s": statistics.median([s.wall_time for s in ok]) if ok else None,
             "median_iterations_nearest_warm_start": statistics.median([s.iterations for s in warm]) if warm else None,
             "cd_range": [min(s.cd for s in ok), max(s.cd for s in ok)] if ok else None,
             "cl_range": [min(s.cl for s in ok), max(s.cl for s in ok)] if ok else None,
             "openfoam": sorted({s.openfoam for s in ok}), "cp_consistency": cp_consistency(rows),
             "failures": [{"spec": s.spec, "status": s.status, "reason": s.reason} for s in rows if s.status != "converged"]}  # fmt: skip
    shown = path.resolve()
    shown = shown.relative_to(ROOT) if shown.is_relative_to(ROOT) else shown
    c = stats["by_status"]
    lines = [f"## `{shown}`", "", f"{len(rows)} samples on {', '.join(f'`{t}`' for t in templates)}: **{c['converged']} converged, "
             f"{c['oscillating']} oscillating (limit cycles), {c['max_iter']} capped, {c['failed']} failed** (Euler, "
             f"rhoCentralFoam {', '.join(stats['openfoam'])}). The GCNN trains on the converged ones only (limit cycles "
             "at their mean Cd with `oscillating: true`; capped and failed runs never).", "",
             "| source | status | samples |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {a} | {b} | {n} |" for (a, b), n in sorted(by.items())]
    if ok:
        lines += ["", f"- Converged runs: median {stats['median_iterations']:.0f} iterations, median {stats['median_wall_s']:.0f} s "
                  f"wall time per run (one core each, two runs side by side)."
                  + (f" Runs warm-started from the nearest stored sample: median "
                     f"{stats['median_iterations_nearest_warm_start']:.0f} iterations." if warm else ""),
                  f"- Cd {stats['cd_range'][0]:.4f} to {stats['cd_range'][1]:.4f}; Cl {stats['cl_range'][0]:.3f} to "
                  f"{stats['cl_range'][1]:.3f}.",
                  "- Stored Cp against stored Cd (median |pressure integral of Cp - Cd|, counts; the integral on the "
                  "surface vertices differs from OpenFOAM's face forces by its discretisation): "
                  + "; ".join(f"{k} {v['median_abs_count']} (n={v['n']})" for k, v in stats["cp_consistency"].items())
                  + "."]  # fmt: skip
    if stats["failures"]:
        lines += ["", "Not converged or failed:", "", "| airfoil | status | reason |", "|---|---|---|"]
        lines += [f"| {f['spec']} | {f['status']} | {f['reason']} |" for f in stats["failures"]]
    return stats, lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", action="append", default=None, help="a sample store (repeat for several)")
    args = ap.parse_args()
    paths = [Path(d) for d in (args.data or [ROOT / "data" / "cfd-dataset-r20.sqlite"])]
    cmd = " ".join(["benchmarks/cfd_dataset.py", *(f"--data {d}" for d in (args.data or []))])
    lines = ["# CFD datasets", "", f"Command: `.venv/bin/python {cmd}`.", "",
             "Converged means the stop rule of the run's controls (`aero_opt.cfd.convergence`: Cd's range over the last "
             "9,000 iterations below 1 % of its mean or one drag count, with the store's drift, limit-cycle and trend "
             "tests). " + _template_run()]  # fmt: skip
    stores = []
    for path in paths:
        stats, section = store_section(path)
        stores.append(stats)
        lines += [""] + section
    res = ROOT / "benchmarks" / "results"
    (res / "cfd_dataset.md").write_text("\n".join(lines) + "\n")
    (res / "cfd_dataset.json").write_text(json.dumps({"stores": stores}, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
