"""Speed of one shape optimisation (paper: 3.7-4.2 s for 300 Adam iterations on a V100) and of one
surrogate evaluation against one OpenFOAM run.

Run: .venv/bin/python benchmarks/optimization_speed.py [--repeats 5] [--checkpoint PATH] [--threads 1]
Writes benchmarks/results/optimization_speed.{md,json}. The OpenFOAM time is the median wall time of
the converged samples in the CFD dataset (same machine).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import torch

from aero_opt.airfoils.sampling import random_points
from aero_opt.airfoils.spec import load_airfoil
from aero_opt.cfd.store import SampleStore
from aero_opt.optimize import ConstraintTerm, DesignProblem, OptimizerSettings, minimize
from aero_opt.representation import DEFAULT_MODEL, EncodeSettings, load_representation
from constraints import build_constraint
from surrogates import FlowConditions, build_surrogate

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--checkpoint", default=None, help="GCNN model.pt (default: the shipped one)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--data", default=str(ROOT / "data" / "cfd-dataset-r20.sqlite"))
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_representation(DEFAULT_MODEL, template="coarse", device="cpu")
    sur = build_surrogate("gcnn", **({"checkpoint": args.checkpoint} if args.checkpoint else {}), device="cpu")
    cond = FlowConditions(0.85, 0.0)
    enc = model.encode(random_points(load_airfoil("naca:0012"), 200), EncodeSettings(init="nearest"))
    surface = torch.as_tensor(enc.mesh.vertices[enc.mesh.surface], dtype=torch.float32)
    rows = []
    for label, alg, mode in (("Adam, 300 it, bounding (penalty)", "adam", "penalty"),
                             ("nlopt LD_MMA, 300 evaluations, bounding (native)", "LD_MMA", "native"),
                             ("Adam, 300 it, no constraint", "adam", "penalty")):  # fmt: skip
        terms = [] if "no constraint" in label else [ConstraintTerm(build_constraint("bounding"), 1e4, mode)]
        times, cd = [], []
        for _ in range(args.repeats):
            prob = DesignProblem(model.surface, sur, cond, enc.z, "cd", terms)
            t0 = time.perf_counter()
            r = minimize(prob, OptimizerSettings(algorithm=alg, max_iter=300))
            times.append(time.perf_counter() - t0)
            cd.append((r.history[0]["cd"], r.cd, r.iterations))
        rows.append({"case": label, "median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
                     "iterations": cd[0][2], "cd_initial": cd[0][0], "cd_final": cd[0][1]})  # fmt: skip
    inf = []
    with torch.no_grad():
        for _ in range(50):
            t0 = time.perf_counter()
            sur.predict(surface, cond)
            inf.append(time.perf_counter() - t0)
    grad = []
    for _ in range(50):
        z = enc.z.clone().requires_grad_(True)
        t0 = time.perf_counter()
        sur.predict(model.surface(z)[0], cond).cd.sum().backward()
        grad.append(time.perf_counter() - t0)
    with SampleStore(args.data, readonly=True) as store:
        walls = [s.wall_time for s in store.samples(status="converged")]
    cfd_s = statistics.median(walls) if walls else float("nan")
    inf_ms = 1e3 * statistics.median(inf)
    out = {"machine": f"{platform.node()} ({platform.processor() or platform.machine()}), torch threads {args.threads}",
           "optimisations": rows, "surrogate_inference_ms": inf_ms,
           "decode_surrogate_backward_ms": 1e3 * statistics.median(grad), "openfoam_median_s": cfd_s,
           "openfoam_samples": len(walls), "ratio_openfoam_to_surrogate": cfd_s / (inf_ms / 1e3)}  # fmt: skip
    lines = ["# Optimisation and surrogate speed", "", f"Machine: {out['machine']}. Command: "
             f"`.venv/bin/python benchmarks/optimization_speed.py --repeats {args.repeats}`. NACA 0012 encoded on "
             "`coarse` (160 surface vertices), GCNN surrogate, Mach 0.85.", "",
             "| case | median s | min s | max s | iterations | Cd start | Cd end (surrogate) |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        lines.append(f"| {r['case']} | {r['median_s']:.2f} | {r['min_s']:.2f} | {r['max_s']:.2f} | {r['iterations']} | "
                     f"{r['cd_initial']:.5f} | {r['cd_final']:.5f} |")  # fmt: skip
    lines += ["", f"- GCNN inference on one airfoil: {inf_ms:.1f} ms (median of 50, no gradient).",
              f"- Decode the surface from z, GCNN and backward to z: {out['decode_surrogate_backward_ms']:.1f} ms.",
              f"- One converged OpenFOAM Euler run on a decoded `coarse` mesh: {cfd_s:.0f} s (median of {len(walls)} "
              f"dataset samples), {out['ratio_openfoam_to_surrogate']:.0f} times the surrogate inference.", ""]  # fmt: skip
    res = ROOT / "benchmarks" / "results"
    (res / "optimization_speed.md").write_text("\n".join(lines))
    (res / "optimization_speed.json").write_text(json.dumps(out, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
