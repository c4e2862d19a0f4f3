"""Decoded-mesh quality (paper IV.C.1, Table 2): the eight checkMesh metrics averaged over 100 airfoils.

Rows: the template; model #3 (L_reg training, no AM layer); model #4 (L_reg training + AM layer,
240 Jacobi steps); the exact energy solve; an RBF morphing baseline (scipy RBFInterpolator of the
decoded surface displacements, thin-plate spline). Models #1/#2 need a model trained without L_reg
(`use_reg: false`); pass it with --no-reg-model to add those rows. The real checkMesh runs on every
model #4 mesh.

Run: .venv/bin/python benchmarks/mesh_quality.py [--n 50] [--no-reg-model PATH]
Writes benchmarks/results/mesh_quality.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import numpy as np
import torch
from scipy.interpolate import RBFInterpolator
from tqdm.auto import tqdm

from aero_opt.airfoils import UIUC_TEST_AIRFOILS, load_airfoil, naca, paper_split, resample
from aero_opt.cfd.environment import openfoam_available
from aero_opt.mesh.checkmesh import run_checkmesh
from aero_opt.mesh.quality import mesh_quality
from aero_opt.representation import AutoDecoder, EncodeSettings

ROOT = Path(__file__).resolve().parents[1]
METRICS = ("E1", "E2", "E3", "E4", "Q1", "Q2", "Q3", "Q4")


def rbf_morph(template, surface_new: np.ndarray) -> np.ndarray:
    """Move the deformation area by RBF interpolation of the surface displacement (frozen edge fixed)."""
    v = template.vertices.copy()
    movable = template.movable.copy()
    movable[template.surface] = False
    # Anchor points: the surface (displaced) and the frozen vertices that touch the deformation area.
    e = template.edges
    edge_frozen = np.unique(e[template.movable[e[:, 0]] != template.movable[e[:, 1]]].ravel())
    edge_frozen = edge_frozen[~template.movable[edge_frozen]]
    anchors = np.concatenate([template.surface, edge_frozen])
    disp = np.zeros((len(anchors), 2))
    disp[: len(template.surface)] = surface_new - v[template.surface]
    rbf = RBFInterpolator(v[anchors], disp, kernel="thin_plate_spline")
    idx = np.flatnonzero(movable)
    v[template.surface] = surface_new
    v[idx] += rbf(v[idx])
    return v


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=50, help="airfoils per family (NACA and non-NACA)")
    ap.add_argument("--model", default=str(ROOT / "aero_opt/representation/weights/default.pt"))
    ap.add_argument("--no-reg-model", default=None)
    ap.add_argument("--steps", type=int, default=800)
    args = ap.parse_args()
    torch.set_num_threads(1)
    models = {"reg": AutoDecoder.load(args.model, device="cpu")}
    if args.no_reg_model:
        models["noreg"] = AutoDecoder.load(args.no_reg_model, device="cpu")
    template = models["reg"].template
    _, test = paper_split(seed=0)
    specs = {"NACA": [f"naca:{d}" for d in test[: args.n]], "non-NACA": [f"uiuc:{n}" for n in UIUC_TEST_AIRFOILS[: args.n]]}
    acc: dict[tuple[str, str], list[dict]] = {}
    checkmesh_ok = checkmesh_total = 0
    for fam, names in specs.items():
        for spec in tqdm(names, desc=fam):
            foil = naca(spec[5:], 801) if spec.startswith("naca:") else load_airfoil(spec)
            pts = resample(foil, 101).coords[:-1]
            for key, model in models.items():
                enc = model.encode(pts, EncodeSettings(steps=args.steps, init="nearest", post="none"))
                raw = torch.tensor(enc.mesh.vertices[None], dtype=torch.float32)
                with torch.no_grad():
                    variants = {"no AM": raw[0].double().numpy(),
                                "AM layer (240 Jacobi steps)": model.post_layer("am")(raw)[0].double().numpy()}  # fmt: skip
                    if key == "reg":
                        variants["exact energy solve"] = model.post_layer("exact")(raw)[0].double().numpy()
                        variants["RBF morphing baseline"] = rbf_morph(template, enc.mesh.surface_points())
                for name, v in variants.items():
                    mesh = template.with_vertices(v)
                    q = mesh_quality(mesh).to_dict()
                    acc.setdefault((fam, f"{'L_reg' if key == 'reg' else 'no L_reg'}, {name}"), []).append(q)
                    if key == "reg" and name.startswith("AM layer") and openfoam_available():
                        checkmesh_total += 1
                        checkmesh_ok += int(run_checkmesh(mesh).mesh_ok)
    tq = mesh_quality(template).to_dict()
    rows = [{"airfoils": "NACA 0012", "model": "template", **{m: tq[m] for m in METRICS}}]
    for (fam, name), qs in acc.items():
        rows.append({"airfoils": fam, "model": name, **{m: float(np.mean([q[m] for q in qs])) for m in METRICS}})
    cols = list(rows[0])
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    table = "\n".join(["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
                      + ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for r in rows])  # fmt: skip
    machine = f"{platform.machine()}, 2 cores, Python {platform.python_version()}"
    noreg = f" --no-reg-model {args.no_reg_model}" if args.no_reg_model else ""
    md = (f"# Decoded-mesh quality (paper IV.C.1, Table 2)\n\nCommand: `.venv/bin/python benchmarks/mesh_quality.py --n {args.n}{noreg}`"
          " (the no-L_reg model: `aero-opt train aero_opt/representation/configs/no-reg.yaml --out runs/train-noreg --epochs 10`); "
          f"template `{template.name}`; {args.n} NACA test + {args.n} UIUC airfoils at 100 points; machine: {machine}.\n\n"
          + table + f"\n\nReal checkMesh on the AM-layer meshes: {checkmesh_ok} of {checkmesh_total} say \"Mesh OK\".\n")  # fmt: skip
    out = ROOT / "benchmarks" / "results"
    (out / "mesh_quality.md").write_text(md)
    (out / "mesh_quality.json").write_text(json.dumps({"machine": machine, "rows": rows, "checkmesh_ok": checkmesh_ok,
                                                       "checkmesh_total": checkmesh_total}, indent=2) + "\n")  # fmt: skip
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
