"""Does a containing shape with a lower Euler drag exist near NACA 0012? (the flagship's question)

NACA 0012 thickened by symmetric Hicks-Henne bumps: every design contains NACA 0012, so it is
feasible for the ``bounding`` constraint (ADODG case 1). Each design is written as a .dat file and
encoded on ``coarse`` as the flagship encodes its airfoil (``aero-opt encode FILE --points 200``: the
mesh's surface lies on the design's outline) and simulated with OpenFOAM (Euler, Mach 0.85, alpha 0,
the flagship's stop rule). The baseline is the true NACA 0012 encoded the same way, from uniform flow;
every design starts from the baseline's converged fields (same template, same cell order), which
changes the iteration count, not the steady answer. The table compares each design's CFD Cd with the
baseline's and with the shipped GCNN on the same surface.

    .venv/bin/python benchmarks/containing_bumps.py [--only b85-25 ...] [--report]

Each finished run is kept in benchmarks/results/containing_bumps/NAME.json (its result and surface), so
an interrupted run resumes and ``--report`` tabulates without OpenFOAM. The baseline's final fields
(``naca0012.fields.npz``) are not committed: without them a design starts from uniform flow (the table's
``start`` column says which).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import subprocess
import sys
import tempfile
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
BASELINE = "naca0012"
COMMAND = ".venv/bin/python benchmarks/containing_bumps.py"


def write_design(name: str, bumps: list[tuple[float, float]], path: Path) -> None:
    """NACA 0012's half-thickness plus the bumps, 241 cosine-spaced points, closed trailing edge."""
    from aero_opt.airfoils.naca import thickness
    from aero_opt.airfoils.perturb import hicks_henne

    x = 0.5 * (1 - np.cos(np.linspace(0, math.pi, 121)))
    t = thickness(x, 0.12) + sum(h * hicks_henne(x, c) for c, h in bumps)
    t[-1] = 0.0
    pts = np.concatenate([np.stack([x[::-1], t[::-1]], 1), np.stack([x[1:], -t[1:]], 1)])
    path.write_text(f"contain0012 {name}\n" + "".join(f"{p[0]:.8f} {p[1]:.8f}\n" for p in pts))


def containment_violation(surface: np.ndarray) -> float:
    """Largest depth (c) by which a surface vertex ``(S, 2)`` lies inside the true NACA 0012 (<= 0: contains it)."""
    from aero_opt.airfoils.naca import thickness

    x = np.clip(surface[:, 0], 0.0, 1.0)
    return float((thickness(x, 0.12) - np.abs(surface[:, 1])).max())


def simulate(name: str, spec: str, init: dict | None, controls=None):
    """Encode ``spec`` on ``coarse`` with the CLI and run OpenFOAM (``controls``: a ``SolverControls``, default the
    Euler case's own); returns (result, surface)."""
    from aero_opt.cfd.conditions import EulerConditions
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.mesh.model import load_mesh

    with tempfile.TemporaryDirectory(prefix=f"bumps-{name}-") as tmp:
        enc = Path(tmp) / "enc"
        subprocess.run([str(ROOT / ".venv/bin/aero-opt"), "encode", spec, "--points", "200", "--template", "coarse",
                        "--out", str(enc)], check=True)  # fmt: skip
        mesh = load_mesh(enc / "mesh.npz")
    print(f"OpenFOAM {name} ({'from the baseline' if init else 'uniform flow'}) ...", flush=True)
    r = run_cfd(mesh, EulerConditions(mach=0.85, alpha=0.0), controls, keep_case="never", initial_fields=init,
                return_fields=True)  # fmt: skip
    print(f"{name}: {r.status.value} Cd={r.cd:.5f} it={r.iterations} {r.wall_time:.0f}s", flush=True)
    return r, mesh.vertices[mesh.surface]


def run_one(name: str, spec: str, cache: Path, init: dict | None, controls=None) -> dict:
    from aero_opt.io_utils import atomic_write, atomic_write_text

    path = cache / f"{name}.json"
    if path.is_file():
        return json.loads(path.read_text())
    r, surface = simulate(name, spec, init, controls)
    if name == BASELINE and r.cell_fields:
        atomic_write(cache / f"{name}.fields.npz", lambda tmp: np.savez_compressed(open(tmp, "wb"), **r.cell_fields))
    rec = {"design": name, "status": r.status.value, "cd": r.cd, "cl": r.cl, "iterations": r.iterations,
           "cd_band": r.cd_band if np.isfinite(r.cd_band) else None,  # Cd range over the stop rule's last window
           "wall_time": r.wall_time, "reason": r.reason, "start": "baseline fields" if init else "uniform",
           "surface": np.round(surface, 7).tolist()}  # fmt: skip
    if controls is not None:
        rec["controls"] = dataclasses.asdict(controls)
    atomic_write_text(path, json.dumps(rec) + "\n")
    return rec


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--cache", default="benchmarks/results/containing_bumps")
    ap.add_argument("--report", action="store_true", help="only tabulate the designs already simulated")
    args = ap.parse_args()
    cache = ROOT / args.cache
    cache.mkdir(parents=True, exist_ok=True)
    if not args.report:
        run_one(BASELINE, "naca:0012", cache, None)
        fields = cache / f"{BASELINE}.fields.npz"
        init = dict(np.load(fields)) if fields.is_file() else None
        with tempfile.TemporaryDirectory(prefix="bumps-dat-") as tmp:
            for name, bumps in DESIGNS.items():
                if args.only and name not in args.only:
                    continue
                dat = Path(tmp) / f"{name}.dat"
                write_design(name, bumps, dat)
                run_one(name, str(dat), cache, init)
    return report(cache, ROOT / "benchmarks" / "results" / "containing_bumps")


def report(cache: Path, out: Path) -> int:
    import torch

    from aero_opt.io_utils import atomic_write_text
    from surrogates import FlowConditions, build_surrogate

    base_path = cache / f"{BASELINE}.json"
    if not base_path.is_file():
        print(f"containing_bumps: no baseline run in {base_path}: run without --report first", file=sys.stderr)
        return 2
    base = json.loads(base_path.read_text())
    cd0 = base["cd"]
    sur = build_surrogate("gcnn", device="cpu")
    cond = FlowConditions(0.85, 0.0)
    rows = []
    for name, bumps in [(BASELINE, []), *DESIGNS.items()]:
        path = cache / f"{name}.json"
        if not path.is_file():
            continue
        rec = json.loads(path.read_text())
        s = np.asarray(rec["surface"])
        with torch.no_grad():
            pred = float(sur.predict(torch.tensor(s, dtype=torch.float32), cond).cd[0])
        rows.append({"design": name, "bumps": bumps, "cfd_cd": rec["cd"], "cl": rec["cl"], "status": rec["status"],
                     "iterations": rec["iterations"], "start": rec["start"], "change": (rec["cd"] - cd0) / cd0,
                     "gcnn_cd": pred, "containment_violation": containment_violation(s),
                     "wall_time": rec["wall_time"]})  # fmt: skip
    lines = ["# Containing NACA 0012 variants: Euler Cd (Mach 0.85, alpha 0, `coarse`)", "",
             f"Command: `{COMMAND}`", "",
             f"Baseline: the true NACA 0012 encoded as the flagship encodes it (its surface on the outline), OpenFOAM "
             f"Cd {cd0:.5f} (Cl {base['cl']:.1e}). Bumps are symmetric Hicks-Henne bumps (width 3) added to the "
             "half-thickness; each design is encoded the same way, so its mesh surface lies on the design's outline, "
             "and starts from the baseline's converged fields. The containment column is the largest depth by which a "
             "surface vertex lies inside the true NACA 0012 (negative: clear of it everywhere; values of order 1e-7 c are "
             "the outline spline's interpolation error, far below the 1e-4 c that ADODG's containment check allows). "
             "The GCNN column is the shipped surrogate on the same surface.", "",
             "| design | bumps (x/c, height) | OpenFOAM Cd | change | status | iterations | Cl | shipped GCNN Cd | containment (c) |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        b = ", ".join(f"({c:.2f}, {h:.3f})" for c, h in r["bumps"]) or "none"
        lines.append(f"| {r['design']} | {b} | {r['cfd_cd']:.5f} | {100 * r['change']:+.1f} % | {r['status']} | "
                     f"{r['iterations']:,} | {r['cl']:.1e} | {r['gcnn_cd']:.5f} | {r['containment_violation']:.1e} |")  # fmt: skip
    done = [r for r in rows if r["design"] != BASELINE and r["status"] == "converged"]
    if done:
        best = min(done, key=lambda r: r["cfd_cd"])
        err = np.abs([r["gcnn_cd"] - r["cfd_cd"] for r in rows]) * 1e4
        lines += ["", f"Best containing design: {best['design']}, {100 * best['change']:+.1f} %. The shipped GCNN's "
                  f"error on these {len(rows)} shapes: median {np.median(err):.1f} counts, largest {err.max():.1f}."]  # fmt: skip
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")
    atomic_write_text(out.with_suffix(".json"), json.dumps({"command": COMMAND, "baseline_cd": cd0, "rows": rows}, indent=2) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
