"""Pilot trainings that chose broad-coarse.yaml's width, code learning rate and optimiser and network options,
scored off the test list.

Run: .venv/bin/python benchmarks/decoder_pilots.py
Each candidate trains the auto-decoder on the `coarse` template for 6 epochs on 1,000 broad shapes (300 NACA
profiles, a seeded draw of 400 UIUC airfoils without the test list, 300 smooth variants) and is scored on
  - its own training shapes: the max and mean distance of 16 training codes' decoded surfaces to the true
    outlines (how well the decoder fits what it saw), and
  - 16 UIUC airfoils outside its training set and outside the test list (a seeded draw): latent-only encode
    from 100 random points, 400 Adam steps from the nearest training code, distance of the decoded surface
    vertices to the true outline, and the encode wall time on one torch thread.
Trainings live in runs/decoder-pilots/NAME/ and resume (a finished one is only re-scored).
Writes benchmarks/results/decoder_pilots.{md,json}.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from aero_opt.airfoils.dataset import uiuc_pool
from aero_opt.checkpoint import load_checkpoint
from aero_opt.mesh.loops import distance_to_loop
from aero_opt.representation import EncodeSettings, load_representation
from aero_opt.representation.training import TrainConfig, train

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from md_table import general, table_lines  # noqa: E402  (benchmarks/md_table.py)
from reconstruction import airfoil_of, dense_outline, target_cloud  # noqa: E402

PILOT = dict(template="coarse", n_train=300, uiuc=400, perturbed=300, epochs=6, code_init_std=0.1, w_reg=10.0,
             lr_final_ratio=0.05, threads=1)  # fmt: skip
CANDIDATES = {"width 64": dict(hidden=64, lr_codes=0.01), "width 128": dict(hidden=128, lr_codes=0.01),
              "width 64, lr_codes 0.05": dict(hidden=64, lr_codes=0.05),
              # the codes under SparseAdam (code_optimizer: sparse_adam): one Adam step a visit, no drift between
              "width 64, sparse_adam 0.03": dict(hidden=64, lr_codes=0.03, code_optimizer="sparse_adam"),
              "width 64, sparse_adam 0.1": dict(hidden=64, lr_codes=0.1, code_optimizer="sparse_adam"),
              # the network's options (aero_opt/representation/network.py): the code in every layer, Fourier coordinates
              "width 64, z every layer": dict(hidden=64, lr_codes=0.01, z_every_layer=True),
              "width 64, z every layer, fourier 6": dict(hidden=64, lr_codes=0.01, z_every_layer=True, fourier=6)}  # fmt: skip
N_SCORED, STEPS, POINTS = 16, 400, 100


def score(path: Path) -> dict:
    model = load_representation(str(path), device="cpu")
    names = load_checkpoint(path, map_location="cpu")["train_names"]
    seen = {n.removeprefix("uiuc:") for n in names if n.startswith("uiuc:")}
    pool = [n for n in uiuc_pool() if n not in seen]
    held = [f"uiuc:{pool[i]}" for i in np.random.default_rng(123).choice(len(pool), N_SCORED, replace=False)]
    code_max, code_mean = [], []
    for k in np.random.default_rng(7).choice(len(names), N_SCORED, replace=False):
        if "~" in names[k]:  # a smooth variant: no outline file to measure against
            continue
        dense = dense_outline(airfoil_of(names[k]))
        with torch.no_grad():
            err = distance_to_loop(model.surface(model.codes[k])[0].double().numpy(), dense)
        code_max.append(float(err.max()))
        code_mean.append(float(err.mean()))
    held_max, held_mean, seconds, per = [], [], [], []
    for spec in tqdm(held, desc=path.parent.name):
        foil = airfoil_of(spec)
        dense = dense_outline(foil)
        _, cloud = target_cloud(foil, POINTS)
        enc = model.encode(cloud, EncodeSettings(steps=STEPS, init="nearest", post="none"))
        err = distance_to_loop(enc.mesh.surface_points(), dense)
        held_max.append(float(err.max()))
        held_mean.append(float(err.mean()))
        seconds.append(enc.seconds)
        per.append({"spec": spec, "max_err": held_max[-1], "mean_err": held_mean[-1], "seconds": enc.seconds})
    return {"training codes scored": len(code_max), "code: mean of max dist (c)": float(np.mean(code_max)),
            "code: mean dist (c)": float(np.mean(code_mean)), "held-out: median of max dist (c)": statistics.median(held_max),
            "held-out: mean dist (c)": float(np.mean(held_mean)), "median encode s": statistics.median(seconds), "airfoils": per}  # fmt: skip


def main() -> int:
    torch.set_num_threads(1)
    rows = []
    for name, extra in CANDIDATES.items():
        out = ROOT / "runs" / "decoder-pilots" / name.replace(", ", "-").replace(" ", "")
        cfg = TrainConfig(**{**PILOT, **extra})
        t0 = time.perf_counter()
        path = train(cfg, out, progress=True)
        history = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
        rows.append({"candidate": name, "epochs": len(history), "s per epoch": statistics.median(h["seconds"] for h in history),
                     "final L_dist": history[-1]["dist"], **score(path)})  # fmt: skip
        print(f"{name}: {time.perf_counter() - t0:.0f} s", flush=True)
    cols = [c for c in rows[0] if c != "airfoils"]
    load = os.getloadavg()[1]
    machine = f"{platform.machine()}, 2 cores (1 torch thread each), Python {platform.python_version()}, load average {load:.1f} at the end"
    md = (f"# Auto-decoder pilots on `coarse` (settings of broad-coarse.yaml)\n\nCommand: `.venv/bin/python benchmarks/decoder_pilots.py`; "
          f"machine: {machine} (epoch and encode times are wall times beside other jobs).\n\n"
          f"Each candidate: {PILOT['epochs']} epochs on 1,000 broad shapes (300 NACA, 400 UIUC, 300 variants); scored on "
          f"{N_SCORED} of its training codes and on {N_SCORED} UIUC airfoils it never saw, none from the test list "
          f"(latent-only, {POINTS} points, {STEPS} steps).\n\n"
          + "\n".join(table_lines(rows, cols, general(3))) + "\n")  # fmt: skip
    res = ROOT / "benchmarks" / "results"
    (res / "decoder_pilots.md").write_text(md)
    (res / "decoder_pilots.json").write_text(json.dumps({"machine": machine, "rows": rows}, indent=2) + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
