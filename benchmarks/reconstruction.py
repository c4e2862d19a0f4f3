"""Reconstruction accuracy (paper IV.A, Fig. 7) of the shipped auto-decoder, with a floor and a CST baseline.

Run: .venv/bin/python benchmarks/reconstruction.py [--n 50] [--models default broad ...] [--checkmesh] [--families NACA,non-NACA,bumps]
(--models takes shipped model names or model.pt paths: every model runs on the same shapes and point clouds, one row each.)
(--checkmesh also applies the AM layer to every decoded mesh and runs the real OpenFOAM checkMesh on it.)
Families: ``NACA`` (the paper's NACA test split), ``non-NACA`` (the fixed UIUC test list, never trained on) and
``bumps``: NACA 0012 thickened by one symmetric Hicks-Henne bump of 0.01/0.02/0.03 c centred at x/c 0.5, 0.65,
0.8 or 0.95 (12 shapes): the thicker-aft designs that drag minimisation under the bounding constraint needs.
``validation``: the UIUC airfoils a broad training with ``uiuc_validation`` left out
(aero_opt.airfoils.dataset.uiuc_validation_airfoils; ``--n`` of them): the family to choose encode settings on.
Writes benchmarks/results/reconstruction.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from aero_opt.airfoils import UIUC_TEST_AIRFOILS, load_airfoil, naca, paper_split, resample
from aero_opt.airfoils.cst import cst_eval, cst_fit
from aero_opt.airfoils.dataset import uiuc_validation_airfoils
from aero_opt.airfoils.perturb import thickened
from aero_opt.airfoils.spline import OutlineSpline
from aero_opt.errors import AeroOptError
from aero_opt.mesh.checkmesh import run_checkmesh
from aero_opt.mesh.loops import distance_to_loop
from aero_opt.representation import EncodeSettings, load_representation
from aero_opt.representation.losses import chamfer_distance

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))  # its sibling modules, also when a test imports this file by its path

from md_table import general, table_lines  # noqa: E402  (benchmarks/md_table.py)


def side_fractions_of(outline: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Arc-length fraction along each side (0 at the TE, 1 at the LE; lower side 1..2) of Selig-ordered points."""
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    le = int(np.argmin(points[:, 0]))
    f = np.empty(len(points))
    f[: le + 1] = s[: le + 1] / s[le]
    f[le:] = 1.0 + (s[le:] - s[le]) / (s[-1] - s[le])
    return f


def at_template_spacing(foil, fractions: np.ndarray) -> np.ndarray:
    """The exact outline of ``foil`` at the template's own surface-vertex spacing (per-side arc-length fractions)."""
    spline = OutlineSpline(foil)
    s_le, total = spline.arc_length_of(spline.leading_edge_parameter()), spline.length
    s = np.where(fractions <= 1.0, fractions * s_le, s_le + (fractions - 1.0) * (total - s_le))
    return spline.at_arc_length(s)


def chamfer(a: np.ndarray, b: np.ndarray) -> float:
    return float(chamfer_distance(torch.as_tensor(a)[None], torch.as_tensor(b)[None])[0])


def cst_surface(ordered: np.ndarray, x_upper: np.ndarray, x_lower: np.ndarray) -> np.ndarray:
    """CST 8+8 least-squares fit to Selig-ordered target points, evaluated at the template's x stations."""
    le = int(np.argmin(ordered[:, 0]))
    wu, wl, te = cst_fit(ordered[: le + 1], ordered[le:])
    up = np.column_stack([x_upper, cst_eval(wu, x_upper, te)])
    lo = np.column_stack([x_lower, cst_eval(wl, x_lower, -te)])
    return np.vstack([up, lo])


BUMPS = [(c, h) for c in (0.5, 0.65, 0.8, 0.95) for h in (0.01, 0.02, 0.03)]


def bump_spec(centre: float, height: float) -> str:
    return f"naca:0012+bump({centre:g},{height:g})"


def dense_outline(foil) -> np.ndarray:
    """The outline as a loop of 4,000 points ``(4000, 2)``, what decoded surfaces are measured against."""
    return resample(foil, 4001).coords[:-1]


def target_cloud(foil, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """The outline resampled to ``n_points`` ``(n_points + 1, 2)`` (closed, ordered) and those points as an
    unordered cloud ``(n_points, 2)`` (a fixed shuffle): what an encode is given."""
    ordered = resample(foil, n_points + 1).coords
    return ordered, ordered[:-1][np.random.default_rng(1).permutation(n_points)]


def readable(spec: str) -> bool:
    """Whether ``spec`` loads as an airfoil (a few database files do not; training skips them too)."""
    try:
        airfoil_of(spec)
    except (AeroOptError, ValueError):
        return False
    return True


def airfoil_of(spec: str):
    """The outline of a family member: ``naca:DIGITS``, ``uiuc:NAME`` or a :func:`bump_spec`."""
    if "+bump(" in spec:
        centre, height = map(float, spec.split("+bump(")[1].rstrip(")").split(","))
        return thickened(naca("0012", 801), [(centre, height)])
    return naca(spec[5:], 801) if spec.startswith("naca:") else load_airfoil(spec)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=50, help="airfoils per family")
    ap.add_argument("--models", "--model", nargs="+", default=["default"], help="shipped model names or model.pt paths")
    ap.add_argument("--steps", type=int, default=800)
    ap.add_argument("--name", default="reconstruction", help="results file stem under benchmarks/results/")
    ap.add_argument("--checkmesh", action="store_true", help="AM layer + real checkMesh on every decoded mesh")
    ap.add_argument("--families", default="NACA,non-NACA", help="comma-separated subset of NACA,non-NACA,bumps,validation")
    ap.add_argument("--points", default="100,50", help="comma-separated target point counts")
    args = ap.parse_args()
    _, test = paper_split(seed=0)
    families = {"NACA": [f"naca:{d}" for d in test[: args.n]], "non-NACA": [f"uiuc:{n}" for n in UIUC_TEST_AIRFOILS[: args.n]],
                "bumps": [bump_spec(c, h) for c, h in BUMPS],
                "validation": [f"uiuc:{n}" for n in uiuc_validation_airfoils(args.n) if readable(f"uiuc:{n}")]}  # fmt: skip
    wanted = args.families.split(",")
    unknown = sorted(set(wanted) - set(families))
    if unknown:
        ap.error(f"--families: unknown {unknown}; choose from {', '.join(families)}")
    families = {fam: specs for fam, specs in families.items() if fam in wanted}
    torch.set_num_threads(1)
    rows, per_airfoil = [], []
    for model_arg in args.models:
        _measure_model(args, model_arg, families, rows, per_airfoil)
    _write(args, rows, per_airfoil)
    return 0


def _measure_model(args, model_arg: str, families: dict[str, list[str]], rows: list, per_airfoil: list) -> None:
    """Append one row per family and point count of one model to ``rows`` (and its airfoils to ``per_airfoil``)."""
    model_name = Path(model_arg).stem if model_arg.endswith(".pt") else model_arg
    model = load_representation(model_arg, device="cpu")
    n_surf = len(model.template.surface)
    surf_t = model.template.surface_points()
    x_up = surf_t[: int(np.argmin(surf_t[:, 0])) + 1, 0]
    x_lo = surf_t[int(np.argmin(surf_t[:, 0])) :, 0]
    closed = np.vstack([surf_t, surf_t[:1]])  # the loop from the upper TE vertex back to it
    tmpl_fractions = side_fractions_of(closed, closed)[:-1]
    for fam, specs in families.items():
        for n_pts in map(int, args.points.split(",")):
            stats = {k: [] for k in ("mesh_ok", "cd", "floor", "floor_t", "cst", "max_err", "mean_err", "cst_max_err", "seconds")}
            for spec in tqdm(specs, desc=f"{fam} {n_pts} pts"):
                foil = airfoil_of(spec)
                ref = resample(foil, 601).coords[:-1]
                dense = dense_outline(foil)
                ordered, targets = target_cloud(foil, n_pts)
                enc = model.encode(targets, EncodeSettings(steps=args.steps, init="nearest", post="none"))
                vs = enc.mesh.surface_points()
                if args.checkmesh:
                    raw = torch.as_tensor(enc.mesh.vertices, dtype=torch.float32)[None]
                    am = model.post_layer("am")(raw)[0].double().numpy()
                    report = run_checkmesh(enc.mesh.with_vertices(am))
                    stats["mesh_ok"].append(bool(report.mesh_ok))
                    if not report.mesh_ok:
                        print(f"{spec} ({n_pts} points): checkMesh fails ({report.failed_checks} checks)", flush=True)
                floor = resample(foil, n_surf + 1).coords[:-1]
                cst = cst_surface(ordered, x_up, x_lo)
                err = distance_to_loop(vs, dense)
                stats["cd"].append(chamfer(vs, ref))
                stats["floor"].append(chamfer(floor, ref))
                stats["floor_t"].append(chamfer(at_template_spacing(foil, tmpl_fractions), ref))
                stats["cst"].append(chamfer(cst, ref))
                stats["max_err"].append(float(err.max()))
                stats["mean_err"].append(float(err.mean()))
                stats["cst_max_err"].append(float(distance_to_loop(cst, dense).max()))
                stats["seconds"].append(enc.seconds)
                per_airfoil.append({"model": model_name, "family": fam, "points": n_pts, "spec": spec, "chamfer": stats["cd"][-1],
                                    "max_err": stats["max_err"][-1], "seconds": enc.seconds,
                                    "mesh_ok": stats["mesh_ok"][-1] if args.checkmesh else None})  # fmt: skip
            rows.append({"model": model_name, "airfoils": fam, "target points": n_pts, "n": len(specs),
                         "mean CD": np.mean(stats["cd"]), "max CD": np.max(stats["cd"]),
                         "floor CD (exact shape at template count)": np.mean(stats["floor"]),
                         "mean CD / floor": np.mean(stats["cd"]) / np.mean(stats["floor"]),
                         "floor CD at the template's own spacing": np.mean(stats["floor_t"]),
                         "mean CD / that floor": np.mean(stats["cd"]) / np.mean(stats["floor_t"]),
                         "CST 8+8 CD": np.mean(stats["cst"]),
                         "mean of max dist (c)": np.mean(stats["max_err"]), "median of max dist (c)": np.median(stats["max_err"]),
                         "mean dist (c)": np.mean(stats["mean_err"]),
                         "CST mean of max dist (c)": np.mean(stats["cst_max_err"]),
                         "median encode s": statistics.median(stats["seconds"]),
                         "checkMesh OK (AM layer)": f"{sum(stats['mesh_ok'])}/{len(stats['mesh_ok'])}" if args.checkmesh else "not run"})  # fmt: skip


def _write(args, rows: list, per_airfoil: list) -> None:
    cols = list(rows[0])
    table = "\n".join(table_lines(rows, cols, general(3)))
    load = os.getloadavg()[1]  # other jobs beside the run stretch the encode times, not the accuracy
    machine = (f"{platform.machine()}, 2 cores (1 torch thread), Python {platform.python_version()}, load average "
               f"{load:.1f} at the end (encode times are wall times: above 1, other jobs shared the cores)")
    md = (f"# Reconstruction (paper IV.A)\n\nCommand: `.venv/bin/python benchmarks/reconstruction.py {' '.join(sys.argv[1:])}`; "
          f"models {', '.join(args.models)}; {args.steps} Adam steps (lr {EncodeSettings().lr:g}) from the nearest training code; machine: {machine}.\n\n"
          "Paper (TM-A, V100): mean CD 8.9e-6 / 9.3e-6 (NACA, 100/50 pts), 8.3e-6 / 8.7e-6 (non-NACA); 30.1 s per airfoil.\n\n"
          + table + "\n")  # fmt: skip
    out = ROOT / "benchmarks" / "results"
    (out / f"{args.name}.md").write_text(md)
    (out / f"{args.name}.json").write_text(json.dumps({"machine": machine, "rows": rows, "airfoils": per_airfoil}, indent=2) + "\n")
    print(md)


if __name__ == "__main__":
    sys.exit(main())
