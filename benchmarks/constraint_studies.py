"""The paper's constraint studies (Eq. 24-26) in the flagship's design space, their SBO loops' optima verified by
OpenFOAM on both templates: one table and one figure (shapes and OpenFOAM Cp, Fig. 20/21) from the finished study
folders.

Command: `.venv/bin/python benchmarks/constraint_studies.py` (after `.venv/bin/python benchmarks/studies.py
naca0012-max-thickness-bumps naca0012-area-bumps naca0012-area-symmetry-bumps`, which run the studies into
`runs/studies/NAME/`; a study not run yet is listed as missing).

Writes `benchmarks/results/constraint_studies.md`, `.json` and `.png`. The geometric values are measured on
the optimised surface against the true NACA 0012 outline with the constraints' own functions (cubic splines
at 101 chord stations, Shoelace area).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STUDIES = {"naca0012-max-thickness-bumps": "max thickness >= NACA 0012's (Eq. 24)",
           "naca0012-area-bumps": "area >= NACA 0012's (Eq. 25)",
           "naca0012-area-symmetry-bumps": "area >= NACA 0012's, symmetric (Eq. 26)"}  # fmt: skip
OUT = ROOT / "benchmarks" / "results" / "constraint_studies"


def geometry(surface: np.ndarray, outline: np.ndarray) -> dict:
    """Max thickness and area of ``surface`` ``(S, 2)`` relative to ``outline`` ``(n, 2)``, and its asymmetry
    (max | |y+| - |y-| | over 101 stations), with the constraints' own functions."""
    import torch

    from constraints.geometry import area, stations, thickness, upper_lower

    s, o = (torch.tensor(np.array(a, dtype=float)) for a in (surface, outline))  # copies: the inputs may be read-only
    x = stations(101)
    yu, yl = upper_lower(s, x)
    return {"thickness_ratio": float(thickness(s, x).max() / thickness(o, x).max()),
            "area_ratio": float(area(s) / area(o)), "asymmetry": float((yu.abs() - yl.abs()).abs().max())}  # fmt: skip


def _cfd(folder: Path, which: str, template: str | None = None) -> dict | None:
    p = folder / (f"cfd-{which}@{template}.json" if template else f"cfd-{which}.json")
    return json.loads(p.read_text()) if p.is_file() else None


def _cd(r: dict | None) -> str:
    if r is None or r.get("cd") is None:
        return "-"
    band = f" (+-{r['cd_band'] / 2:.1e}, {r['status']})" if r["status"] == "oscillating" and r.get("cd_band") else ""
    return f"{r['cd']:.5f}{band}" if r["status"] in ("converged", "oscillating") else f"{r['cd']:.5f} ({r['status']})"


def _pct(a: dict | None, b: dict | None) -> str:
    if not (a and b and a.get("cd") and b.get("cd") is not None):
        return "-"
    return f"{100 * (b['cd'] / a['cd'] - 1):+.1f} %"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, runs_of, missing = [], [], []
    fig, axes = plt.subplots(2, len(STUDIES), figsize=(5.2 * len(STUDIES), 6.8), squeeze=False,
                             gridspec_kw={"height_ratios": [1.0, 1.6]})  # fmt: skip
    for j, (name, what) in enumerate(STUDIES.items()):
        folder = ROOT / "runs" / "studies" / name
        if not (folder / "summary.json").is_file():
            missing.append(name)
            continue
        s = json.loads((folder / "summary.json").read_text())
        outline = np.load(folder / "outline_initial.npy")
        surf0, surf1 = np.load(folder / "surface_initial.npy"), np.load(folder / "surface_optimized.npy")
        runs = {(k, t): _cfd(folder, k, t) for k in ("initial", "optimized") for t in (None, "default")}
        g = geometry(surf1, outline)
        rows.append({"study": name, "constraints": what, "start": s.get("start"), "cd_surrogate": s["cd_optimized"],
                     "constraint_values": {k: c["max_value"] for k, c in s["constraints"].items()},
                     "holds": all(c["holds"] for c in s["constraints"].values()), **g,
                     "cfd": {f"{k}@{t or 'coarse'}": (None if r is None else {x: r.get(x) for x in
                                                                            ("status", "cd", "cl", "cd_band", "iterations")})
                             for (k, t), r in runs.items()}})  # fmt: skip
        runs_of.append(runs)
        ax = axes[0, j]
        for surf, label, style in ((surf0, "NACA 0012", "k-"), (surf1, "optimised", "r-")):
            loop = np.vstack([surf, surf[:1]])
            ax.plot(loop[:, 0], loop[:, 1], style, lw=1.2, label=label)
        ax.set_aspect(3.0)  # y stretched 3x: the changes are a few thousandths of the chord
        ax.set_ylim(-0.085, 0.085)
        ax.set_ylabel("y / c (x3)")
        ax.set_title(f"{name}\n{what}", fontsize=9)
        ax.legend(fontsize=7, loc="lower center", ncol=2)
        ax = axes[1, j]
        for (k, label, style) in (("initial", "NACA 0012", "k-"), ("optimized", "optimised", "r-")):
            r = runs[(k, None)]
            surf = surf0 if k == "initial" else surf1
            if r is not None and r.get("cp"):
                ax.plot(surf[:, 0], r["cp"], style, lw=1.0, label=f"{label}: Cd {r['cd']:.4f}")
        ax.invert_yaxis()
        ax.set_xlabel("x / c")
        ax.set_ylabel("Cp (OpenFOAM, coarse)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT.with_suffix(".png"), dpi=110)
    lines = ["# The paper's constraint studies, verified by OpenFOAM", "",
             "Command: `.venv/bin/python benchmarks/constraint_studies.py` (after `.venv/bin/python benchmarks/studies.py "
             + " ".join(STUDIES) + "`).", "",
             "NACA 0012, Mach 0.85, alpha 0, Euler, in the flagship's design space (broad latent code + 20 Hicks-Henne "
             "modes). Each study takes the optimum of its trust-region SBO loop (`studies/sbo-tr-naca0012-*.yaml`, whose "
             "rounds ran in OpenFOAM on `coarse`; `starts: {from: its incumbent_z.npy, region: 0, initial: false}`, with "
             "the loop's last fine-tuned GCNN), and OpenFOAM runs NACA 0012 and that optimum again on `coarse` and, "
             "re-meshed, on `default`. Thickness and area ratios are against the true NACA 0012 outline; asymmetry is "
             "max | |y+| - |y-| | over 101 chord stations.", "",
             "| study | constraints | start | Cd surrogate | Cd OpenFOAM `coarse`: initial -> optimum | change | "
             "Cd OpenFOAM `default`: initial -> optimum | change | Cl optimum (`coarse`) | max thickness / NACA 0012 | "
             "area / NACA 0012 | asymmetry (c) | constraints hold |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r, runs in zip(rows, runs_of):
        a, b = runs[("initial", None)], runs[("optimized", None)]
        ad, bd = runs[("initial", "default")], runs[("optimized", "default")]
        cl = f"{b['cl']:+.4f}" if b and b.get("cl") is not None else "-"
        lines.append(f"| `{r['study']}` | {r['constraints']} | {r['start']} | {r['cd_surrogate']:.5f} | {_cd(a)} -> {_cd(b)} | "
                     f"{_pct(a, b)} | {_cd(ad)} -> {_cd(bd)} | {_pct(ad, bd)} | {cl} | {r['thickness_ratio']:.4f} | "
                     f"{r['area_ratio']:.4f} | {r['asymmetry']:.1e} | {'yes' if r['holds'] else 'NO'} |")  # fmt: skip
    if missing:
        lines += ["", "Not run yet: " + ", ".join(f"`{m}`" for m in missing) + "."]
    lines += ["", "![shapes and Cp](constraint_studies.png)", ""]
    OUT.with_suffix(".md").write_text("\n".join(lines))
    OUT.with_suffix(".json").write_text(json.dumps({"rows": rows, "missing": missing}, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
