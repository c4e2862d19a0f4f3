"""The SBO loops' incumbents of NACA 0012 studies: OpenFOAM Cd, Cl and the geometric constraint values, in one table.

Command: `.venv/bin/python benchmarks/sbo_constraints.py` (after `.venv/bin/python benchmarks/sbo.py NAME` for each
loop; it reads only what those keep in `benchmarks/results/sbo/NAME/`, so it runs from a fresh clone).

For each kept loop: the incumbent's OpenFOAM Cd and Cl on `coarse` (``rounds.json``, the loop's own runs), the
reduction from the loop's initial NACA 0012 run, and its surface (``incumbent_surface.npy``) measured against the
true NACA 0012 outline with the constraints' own functions (`benchmarks/constraint_studies.py`'s ``geometry``:
cubic splines at 101 chord stations, Shoelace area) and, for containment, the largest distance by which a point
of the true outline (2,000 points) lies outside the incumbent's wall.
Writes benchmarks/results/sbo_constraints.{md,json}.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)

LOOPS = {"sbo-tr-naca0012-bounding-bumps": "contains NACA 0012 (bounding, Eq. 23)",
         "sbo-tr-naca0012-max-thickness": "max thickness >= NACA 0012's (Eq. 24)",
         "sbo-tr-naca0012-area": "area >= NACA 0012's (Eq. 25)",
         "sbo-tr-naca0012-area-symmetry": "area >= NACA 0012's, symmetric (Eq. 26)",
         "sbo-tr-naca0012-bounding-symmetry": "contains NACA 0012, symmetric (Eq. 23 + 26)"}  # fmt: skip
KEPT = ROOT / "benchmarks" / "results" / "sbo"
OUT = ROOT / "benchmarks" / "results" / "sbo_constraints"


def true_outline(n: int = 2000) -> np.ndarray:
    """NACA 0012 (closed trailing edge), ``(n, 2)`` points in Selig order, on a spline through the analytic profile."""
    from aero_opt.airfoils import load_airfoil
    from exact_baseline import dense  # benchmarks/exact_baseline.py

    return dense(load_airfoil("naca:0012"), n + 1)[:-1]


def main() -> int:
    from aero_opt.mesh.loops import protrusion
    from constraint_studies import geometry  # benchmarks/constraint_studies.py

    outline = true_outline()
    rows, missing = [], []
    for name, what in LOOPS.items():
        folder = KEPT / name
        if not (folder / "rounds.json").is_file():
            missing.append(name)
            continue
        r = json.loads((folder / "rounds.json").read_text())
        surface = np.load(folder / "incumbent_surface.npy").reshape(-1, 2)
        inc = r["incumbent"]
        g = geometry(surface, outline)
        rows.append({"loop": f"[`{name}`](sbo/{name}/rounds.md)", "constraint": what, "rounds": len(r["rows"]),
                     "incumbent from round": inc["round"], "Cd initial": f"{r['initial_cd']:.5f}",
                     "Cd incumbent": f"{inc['cd']:.5f}", "change": f"{100 * (inc['cd'] / r['initial_cd'] - 1):+.1f} %",
                     "Cl incumbent": f"{inc['cl']:+.4f}" if inc.get("cl") is not None else "-",
                     "max thickness / NACA 0012": f"{g['thickness_ratio']:.4f}", "area / NACA 0012": f"{g['area_ratio']:.4f}",
                     "asymmetry (c)": f"{g['asymmetry']:.1e}",
                     "NACA 0012 outside (c)": f"{float(protrusion(outline, surface).max()):.1e}"})  # fmt: skip
    lines = ["# SBO loops on NACA 0012: the incumbents and their constraints", "",
             "Command: `.venv/bin/python benchmarks/sbo_constraints.py` (reads `benchmarks/results/sbo/NAME/`, which "
             "`.venv/bin/python benchmarks/sbo.py NAME` keeps).", "",
             "NACA 0012, Mach 0.85, alpha 0, Euler on `coarse` (farfield 100 c). Cd and Cl: the loop's OpenFOAM run of "
             "its incumbent (a limit cycle counts at its mean). Geometry against the true NACA 0012 outline: max "
             "thickness and area ratios, asymmetry max | |y+| - |y-| | over 101 chord stations, and how far the true "
             "outline (2,000 points) lies outside the incumbent's wall (0: contained).", "",
             *table_lines(rows)] if rows else ["# SBO loops on NACA 0012", "", "No loop kept yet."]  # fmt: skip
    if missing:
        lines += ["", "Not run yet: " + ", ".join(f"`{m}`" for m in missing) + "."]
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    OUT.with_suffix(".json").write_text(json.dumps({"rows": rows, "missing": missing}, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
