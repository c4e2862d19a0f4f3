"""Encode settings chosen on the validation airfoils: Adam steps and learning rate against error and time.

    .venv/bin/python benchmarks/encode_settings.py --model runs/train-broad-coarse/model.pt --n 20

Each setting encodes the same unordered clouds (``--points`` per airfoil, the seeds of
``benchmarks/reconstruction.py``) of the UIUC validation airfoils that a broad training leaves out
(:func:`aero_opt.airfoils.dataset.uiuc_validation_airfoils`; never the test list), latent only (no
post layer), one torch thread. The chosen setting is the cheapest one (fewest steps, then the median
time) whose mean of the max surface error is within ``--tolerance`` of the best setting's: what the
test list is then scored with (``reconstruction.py --steps``). Writes
``benchmarks/results/encode_settings.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from reconstruction import airfoil_of, dense_outline, readable, target_cloud  # noqa: E402

from aero_opt.airfoils.dataset import uiuc_validation_airfoils  # noqa: E402
from aero_opt.io_utils import atomic_write_text  # noqa: E402
from aero_opt.mesh.loops import distance_to_loop  # noqa: E402
from aero_opt.representation import EncodeSettings, load_representation  # noqa: E402


def settings_grid(steps: str, lrs: str) -> list[tuple[int, float]]:
    """Every ``(steps, lr)`` of the comma-separated lists, fewest steps first."""
    return sorted((int(s), float(lr)) for s in steps.split(",") for lr in lrs.split(","))


def choose(rows: list[dict], tolerance: float) -> dict:
    """The cheapest row (fewest steps, then median time) whose mean max error is within ``tolerance``
    (a fraction) of the lowest."""
    best = min(r["mean_max_err"] for r in rows)
    ok = [r for r in rows if r["mean_max_err"] <= (1.0 + tolerance) * best]
    return min(ok, key=lambda r: (r["steps"], r["median_s"]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, help="shipped model name or model.pt path")
    ap.add_argument("--n", type=int, default=20, help="validation airfoils (the first n readable of the draw)")
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--steps", default="100,150,200,300,400,800", help="comma-separated Adam step counts")
    ap.add_argument("--lrs", default="0.03", help="comma-separated learning rates")
    ap.add_argument("--tolerance", type=float, default=0.05, help="error allowance over the best setting (fraction)")
    ap.add_argument("--name", default="encode_settings", help="results file stem under benchmarks/results/")
    args = ap.parse_args()
    torch.set_num_threads(1)
    model = load_representation(args.model, device="cpu")
    specs = [s for s in (f"uiuc:{n}" for n in uiuc_validation_airfoils(2 * args.n + 10)) if readable(s)][: args.n]
    clouds = {}  # spec: (the unordered cloud, the dense outline it is measured against)
    for spec in specs:
        foil = airfoil_of(spec)
        clouds[spec] = (target_cloud(foil, args.points)[1], dense_outline(foil))
    rows, per_airfoil = [], []
    for steps, lr in settings_grid(args.steps, args.lrs):
        max_err, mean_err, secs = [], [], []
        for spec in tqdm(specs, desc=f"{steps} steps, lr {lr:g}"):
            targets, dense = clouds[spec]
            enc = model.encode(targets, EncodeSettings(steps=steps, lr=lr, init="nearest", post="none"))
            err = distance_to_loop(enc.mesh.surface_points(), dense)
            max_err.append(float(err.max()))
            mean_err.append(float(err.mean()))
            secs.append(enc.seconds)
            per_airfoil.append({"steps": steps, "lr": lr, "spec": spec, "max_err": max_err[-1], "seconds": secs[-1]})
        rows.append({"steps": steps, "lr": lr, "n": len(specs), "mean_max_err": float(np.mean(max_err)),
                     "median_max_err": float(np.median(max_err)), "mean_err": float(np.mean(mean_err)),
                     "median_s": statistics.median(secs), "max_s": max(secs)})  # fmt: skip
    pick = choose(rows, args.tolerance)
    best = min(r["mean_max_err"] for r in rows)
    command = " ".join([".venv/bin/python benchmarks/encode_settings.py", *sys.argv[1:]])
    lines = [
        "# Encode settings chosen on the validation airfoils",
        "",
        f"Command: `{command}`; machine: {platform.machine()}, 1 torch thread, Python {platform.python_version()}.",
        "",
        f"{len(specs)} UIUC validation airfoils (left out of the broad training, never the test list), {args.points} "
        "unordered points each, latent only (no post layer), Adam from the nearest training code. Max and mean: the "
        "distance of the decoded surface vertices to the true outline (chords).",
        "",
        "| steps | lr | mean of max err (c) | median of max err (c) | mean err (c) | / best | median encode s | max encode s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['steps']} | {r['lr']:g} | {r['mean_max_err']:.3e} | {r['median_max_err']:.3e} | {r['mean_err']:.3e} "
                     f"| {r['mean_max_err'] / best:.3f} | {r['median_s']:.2f} | {r['max_s']:.2f} |")  # fmt: skip
    lines += ["", f"Chosen (the fewest steps within {100 * args.tolerance:g} % of the best mean max error): "
              f"**{pick['steps']} steps, lr {pick['lr']:g}**, median encode {pick['median_s']:.2f} s."]  # fmt: skip
    out = ROOT / "benchmarks" / "results"
    atomic_write_text(out / f"{args.name}.md", "\n".join(lines) + "\n")
    record = {"command": command, "model": args.model, "airfoils": specs, "rows": rows, "chosen": pick, "per_airfoil": per_airfoil}
    atomic_write_text(out / f"{args.name}.json", json.dumps(record, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
