"""Does a containing shape with a lower Euler drag exist near NACA 0012? (the flagship's question)

NACA 0012 thickened by symmetric Hicks-Henne bumps: every design contains the baseline, so it is
feasible for the ``bounding`` constraint (ADODG case 1) up to the encoding error. Each design is
written as a .dat file, encoded with the shipped auto-decoder on ``coarse`` (``aero-opt encode``,
200 points) and simulated (``aero-opt cfd``, Euler, Mach 0.85, alpha 0). The table compares the CFD Cd
with the flagship's decoded NACA 0012 and the shipped GCNN's prediction on the same decoded surface.

    .venv/bin/python benchmarks/containing_bumps.py [--cache runs/exp/bumps] [--only b85-25 ...]

Resumable: a design whose ``cfd-NAME/result.json`` exists in the cache is not run again.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# name: [(bump centre x/c, bump height in chords), ...]
DESIGNS = {
    "b6090": [(0.60, 0.006), (0.90, 0.010)],
    "b7095": [(0.70, 0.012), (0.95, 0.006)],
    "b75-10": [(0.75, 0.010)],
    "b75-20": [(0.75, 0.020)],
    "b80-15": [(0.80, 0.015)],
    "b85-25": [(0.85, 0.025)],
    "b90-06": [(0.90, 0.006)],
    "b90-12": [(0.90, 0.012)],
}
BASELINE = ROOT / "runs/studies/naca0012-bounding"  # the flagship's decoded NACA 0012 and its CFD result


def write_design(name: str, bumps: list[tuple[float, float]], path: Path) -> None:
    from aero_opt.airfoils.naca import thickness
    from aero_opt.airfoils.perturb import hicks_henne

    x = 0.5 * (1 - np.cos(np.linspace(0, math.pi, 121)))
    t = thickness(x, 0.12) + sum(h * hicks_henne(x, c) for c, h in bumps)
    t[-1] = 0.0
    pts = np.concatenate([np.stack([x[::-1], t[::-1]], 1), np.stack([x[1:], -t[1:]], 1)])
    path.write_text(f"contain0012 {name}\n" + "".join(f"{p[0]:.6f} {p[1]:.6f}\n" for p in pts))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default="runs/exp/bumps")
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--out", default="benchmarks/results/containing_bumps")
    ap.add_argument("--report", action="store_true", help="only tabulate the designs already simulated")
    args = ap.parse_args()
    cache = ROOT / args.cache
    cache.mkdir(parents=True, exist_ok=True)
    exe = str(ROOT / ".venv/bin/aero-opt")
    for name, bumps in DESIGNS.items():
        if args.report or (args.only and name not in args.only):
            continue
        dat, enc, cfd = cache / f"{name}.dat", cache / f"enc-{name}", cache / f"cfd-{name}"
        if (cfd / "result.json").is_file():
            continue
        write_design(name, bumps, dat)
        if not (enc / "mesh.npz").is_file():
            subprocess.run([exe, "encode", str(dat), "--points", "200", "--template", "coarse", "--out", str(enc)], check=True)
        subprocess.run([exe, "cfd", str(enc), "--out", str(cfd)], check=True)
    return report(cache, ROOT / args.out)


def report(cache: Path, out: Path) -> int:
    import torch

    from aero_opt.representation import DEFAULT_MODEL, load_representation
    from surrogates import FlowConditions, build_surrogate

    model = load_representation(DEFAULT_MODEL, template="coarse", device="cpu")
    idx = torch.tensor(np.array(model.template.surface))
    with torch.no_grad():
        s0 = model.decode(torch.as_tensor(np.load(BASELINE / "latent_initial.npy"), dtype=torch.float32), post="none")[idx]
    cd0 = json.loads((BASELINE / "cfd-initial.json").read_text())["cd"]
    sur = build_surrogate("gcnn", device="cpu")
    cond = FlowConditions(0.85, 0.0)
    rows = []
    for name, bumps in DESIGNS.items():
        r = cache / f"cfd-{name}" / "result.json"
        if not r.is_file():
            continue
        res = json.loads(r.read_text())
        m = np.load(cache / f"enc-{name}" / "mesh.npz")
        s = m["vertices"][m["surface"]]
        viol = float((np.abs(s0[:, 1].numpy()) - np.abs(s[:, 1])).max())
        with torch.no_grad():
            pred = float(sur.predict(torch.tensor(s, dtype=torch.float32), cond).cd[0])
        rows.append({"design": name, "bumps": bumps, "cfd_cd": res["cd"], "status": res["status"],
                     "change": (res["cd"] - cd0) / cd0, "gcnn_cd": pred, "containment_violation": viol,
                     "wall_time": res.get("wall_time")})  # fmt: skip
    lines = ["# Containing NACA 0012 variants: Euler Cd (Mach 0.85, alpha 0, `coarse`)", "",
             f"Baseline: the flagship's decoded NACA 0012, CFD Cd {cd0:.5f}. Bumps are symmetric Hicks-Henne bumps "
             "(width 3) added to the half-thickness. The violation column is the largest amount by which the decoded "
             "design lies inside the decoded baseline (encoding error; the SBO loop projects it away). The GCNN column is "
             "the shipped surrogate on the decoded surface.", "",
             "Command: `.venv/bin/python benchmarks/containing_bumps.py`", "",
             "| design | bumps (x/c, height) | CFD Cd | change | status | shipped GCNN Cd | containment violation (c) |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        b = ", ".join(f"({c:.2f}, {h:.3f})" for c, h in r["bumps"])
        lines.append(f"| {r['design']} | {b} | {r['cfd_cd']:.5f} | {100 * r['change']:+.1f} % | {r['status']} | "
                     f"{r['gcnn_cd']:.5f} | {r['containment_violation']:.4f} |")  # fmt: skip
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(json.dumps({"baseline_cd": cd0, "rows": rows}, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
