"""Does the design space hold the shapes drag minimisation needs? The reach of a study's design space.

A study's design is ``design(z) = surface(z) + (outline0 - surface(z0))``: the decoded surface of the latent
code plus the fixed residual that puts it on the initial airfoil's outline at ``z0``
(:class:`aero_opt.representation.outline.DesignSurface`). For NACA 0012 thickened by one symmetric
Hicks-Henne bump (0.01/0.02/0.03 c at x/c 0.5, 0.65, 0.8, 0.95: the thicker-aft shapes of ADODG case 1)
this finds the code whose design is closest to the bumped outline (Adam on the Chamfer distance to 400
outline points, from ``z0``) and reports how far that design still is from it: the largest and mean
distance of its surface vertices to the outline. A representation whose design space holds a shape
reaches it to a small fraction of the bump's height.

    .venv/bin/python benchmarks/design_reach.py [--models default.pt OTHER.pt ...] [--steps 600] [--bumps N]

``--bumps N`` measures each model also with N Hicks-Henne surface modes per side after the latent code
(``representation.bumps: {count: N}``, :mod:`aero_opt.representation.surface_modes`): the design vector is then
the code plus 2N coefficients, optimised together.

Encoded on ``coarse`` from 200 random points of NACA 0012 as the flagship encodes it (seed 0).
Writes benchmarks/results/design_reach.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
BUMPS = [(c, h) for c in (0.5, 0.65, 0.8, 0.95) for h in (0.01, 0.02, 0.03)]


def reach(model, design, z0: torch.Tensor, foil, steps: int) -> dict:
    """The code whose design is nearest ``foil`` (Adam, cosine-decayed lr 1e-2 -> 1e-4) and its distance to it."""
    from aero_opt.airfoils import resample
    from aero_opt.mesh.loops import distance_to_loop
    from aero_opt.representation.losses import chamfer_distance

    target = torch.as_tensor(resample(foil, 401).coords[:-1], dtype=torch.float32)
    dense = resample(foil, 4001).coords[:-1]
    z = design.start(z0.reshape(-1)).clone().reshape(1, -1).float().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=1e-2)
    t0 = time.perf_counter()
    for step in range(steps):
        for g in opt.param_groups:
            g["lr"] = 1e-4 + 0.5 * (1e-2 - 1e-4) * (1 + math.cos(math.pi * step / steps))
        loss = chamfer_distance(design(z).reshape(1, -1, 2).float(), target[None]).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        s = design(z).reshape(-1, 2).double().numpy()
    err = distance_to_loop(s, dense)
    dz = (z.detach() - design.start(z0.reshape(-1)).reshape(1, -1)).norm()
    return {"max_dev": float(err.max()), "mean_dev": float(err.mean()), "dz": float(dz),
            "seconds": time.perf_counter() - t0}  # fmt: skip


def main() -> int:
    from aero_opt.airfoils import load_airfoil, resample
    from aero_opt.airfoils.perturb import thickened
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.io_utils import atomic_write_text
    from aero_opt.mesh.loops import distance_to_loop
    from aero_opt.representation import EncodeSettings, load_representation
    from aero_opt.representation.outline import DesignSurface, surface_on_outline
    from aero_opt.representation.surface_modes import BumpModes

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=[str(ROOT / "aero_opt/representation/weights/default.pt")])
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--template", default="coarse")
    ap.add_argument("--bumps", type=int, default=0, help="also with N Hicks-Henne bump modes per side (0: off)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    n0 = load_airfoil("naca:0012")
    rows = []
    for path in args.models:
        model = load_representation(path, template=args.template, device="cpu")
        pts = random_points(n0, 200, seed=0)
        z0 = model.encode(pts, EncodeSettings(init="nearest", seed=0, post="none")).z
        outline0 = surface_on_outline(n0, model.template)
        designs = {Path(path).name: DesignSurface.on_outline(model, z0, outline0)}
        if args.bumps:
            modes = BumpModes(count=args.bumps)
            designs[f"{Path(path).name} + {modes.n_modes} bumps"] = DesignSurface.on_outline(model, z0, outline0, modes=modes)
        with torch.no_grad():
            latent = model.surface(z0.reshape(1, -1)).reshape(-1, 2).double().numpy()
        dense0 = resample(n0, 4001).coords[:-1]
        name = Path(path).name
        print(f"{name}: NACA 0012 latent-only max deviation {distance_to_loop(latent, dense0).max():.2e} c", flush=True)
        for label, design in designs.items():
            for c, h in BUMPS:
                r = reach(model, design, z0, thickened(n0, [(c, h)]), args.steps)
                rows.append({"model": label, "centre": c, "height": h, **r})
                print(f"{label} bump ({c:g}, {h:g}): max {r['max_dev']:.2e} mean {r['mean_dev']:.2e} ({r['seconds']:.0f} s)",
                      flush=True)  # fmt: skip
    models = list(dict.fromkeys(r["model"] for r in rows))
    lines = ["# Design-space reach: NACA 0012 with one Hicks-Henne bump", "",
             f"Command: `.venv/bin/python benchmarks/design_reach.py {' '.join(sys.argv[1:])}`; template `{args.template}`, "
             f"{args.steps} Adam steps per shape; machine: {platform.machine()}, Python {platform.python_version()}.", "",
             "Each cell: largest / mean distance (c) from the nearest design of the study's design space (decoded surface "
             "plus NACA 0012's fixed residual; `+ K bumps`: plus K Hicks-Henne surface modes, centres evenly over 0.05-0.95 x/c) "
             "to the bumped outline. A bump the design space holds is reached to a small "
             "fraction of its height; the ADODG case 1 optima are thicker aft (0.02-0.03 c at 0.8-0.95 c).", "",
             "| bump (x/c, height) | " + " | ".join(models) + " |", "|---|" + "---|" * len(models)]  # fmt: skip
    for c, h in BUMPS:
        cells = []
        for m in models:
            r = next(r for r in rows if r["model"] == m and r["centre"] == c and r["height"] == h)
            cells.append(f"{r['max_dev']:.1e} / {r['mean_dev']:.1e}")
        lines.append(f"| ({c:g}, {h:g}) | " + " | ".join(cells) + " |")
    med = {m: float(np.median([r["max_dev"] for r in rows if r["model"] == m])) for m in models}
    lines += ["", "Median of the largest distance: " + ", ".join(f"{m} {v:.1e} c" for m, v in med.items()) + "."]
    out = ROOT / "benchmarks" / "results"
    atomic_write_text(out / "design_reach.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "design_reach.json", json.dumps({"rows": rows, "median_max_dev": med}, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
