"""Where the referee's Euler Cd of NACA 0012 (ADODG case 1) differs from SU2's: flux scheme, limiter, farfield.

Run: .venv/bin/python benchmarks/schemes.py [--iterations 25000] [--jobs 2]

On the ``coarse`` template (farfield 100 c), every variant of the shipped Euler case's numerics starts from
the shipped converged NACA 0012 solution (``data/cfd-dataset.warmstart.npz``, the baseline's own answer)
and runs a fixed number of iterations; the baseline runs again in the same benchmark. For each: the mean
and band of Cd over the last 9,000 iterations, and the spurious entropy ahead of the shock, measured as
the largest total-pressure loss ``1 - p0/p0_inf`` in the wall cells at x < 0.4 c (zero in exact Euler flow
upstream of a shock: what a scheme makes there is numerical dissipation, and it costs drag). The
farfield's remaining share is the extrapolation to an infinite farfield of ``benchmarks/results/farfield.json``
(Cd = Cd_inf + a / R through its two largest radii). Finished runs are kept in ``runs/bench-schemes/``.
Writes benchmarks/results/schemes.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from published import SU2_MEDIUM_CD as SU2  # benchmarks/published.py

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
CACHE = ROOT / "runs" / "bench-schemes"
WINDOW = 9000
_SHIPPED = None  # aero_opt.cfd.case.template_files as shipped, in a worker process

# name -> (fluxScheme, limiter of rho and T, limiter of U): the shipped case is the first
VARIANTS = {
    "Kurganov + vanLeer (shipped)": ("Kurganov", "vanLeer", "vanLeerV"),
    "Tadmor + vanLeer": ("Tadmor", "vanLeer", "vanLeerV"),
    "Kurganov + vanAlbada": ("Kurganov", "vanAlbada", "vanAlbadaV"),
    "Kurganov + Minmod": ("Kurganov", "Minmod", "MinmodV"),
}


def _schemes_text(text: str, flux: str, lim: str, lim_u: str) -> str:
    """The shipped fvSchemes with another flux scheme and limiters (each line must be found)."""
    out = text
    for old, new in (("fluxScheme      Kurganov;", f"fluxScheme      {flux};"),
                     ("reconstruct(rho) vanLeer;", f"reconstruct(rho) {lim};"),
                     ("reconstruct(U)  vanLeerV;", f"reconstruct(U)  {lim_u};"),
                     ("reconstruct(T)  vanLeer;", f"reconstruct(T)  {lim};")):  # fmt: skip
        if old not in out:
            raise SystemExit(f"the shipped euler/system/fvSchemes has no line '{old}': update benchmarks/schemes.py")
        out = out.replace(old, new)
    return out


def _run(task: dict) -> dict:
    """One fixed-length run of a variant (a worker process); a JSON-able summary with its Cd history."""
    import torch

    import aero_opt.cfd.case as case_mod
    from aero_opt.cfd.conditions import EulerConditions, SolverControls
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.mesh.templates import build_template

    torch.set_num_threads(1)
    global _SHIPPED
    if _SHIPPED is None:  # a worker process runs several variants: patch the shipped reader, not the last patch
        _SHIPPED = case_mod.template_files
    shipped = _SHIPPED

    def files(case: str) -> dict[str, str]:  # the variant's numerics, nothing else changed
        got = dict(shipped(case))
        got["system/fvSchemes"] = _schemes_text(got["system/fvSchemes"], *task["schemes"])
        return got

    case_mod.template_files = files
    mesh = build_template("coarse")
    with np.load(task["warm"]) as f:
        init = {k: f[k].astype(float) for k in f.files}
    n = task["iterations"]
    cond = EulerConditions()
    r = run_cfd(mesh, cond, SolverControls(max_iter=n, min_iter=n, window=WINDOW, cd_tol=1e-9), keep_case="never",
                initial_fields=init, return_fields=True)  # fmt: skip
    cd = np.asarray(r.history.get("Cd", []), dtype=float)
    loss = float("nan")
    if r.cell_fields:
        loss = _upstream_loss(mesh, r.cell_fields, cond)
    return {"name": task["name"], "schemes": list(task["schemes"]), "status": r.status.value, "iterations": r.iterations,
            "wall_s": r.wall_time, "cd_last": r.cd, "cl": r.cl, "cd_history": cd.tolist(), "p0_loss": loss,
            "reason": r.reason}  # fmt: skip


def _upstream_loss(mesh, fields: dict, cond) -> float:
    """The largest ``1 - p0/p0_inf`` over wall cells whose centre lies at x < 0.4 c."""
    gamma, r_air = 1.4, 287.0
    wall = set(int(v) for v in mesh.surface)
    cells = mesh.cells()
    at_wall = [c for c, vs in enumerate(cells) if sum(int(v) in wall for v in vs) >= 2]
    centres = np.array([mesh.vertices[cells[c]].mean(axis=0) for c in at_wall])
    pick = [c for c, x in zip(at_wall, centres[:, 0]) if x < 0.4]
    p, t, u = (np.asarray(fields[k], dtype=float) for k in ("p", "T", "U"))
    a2 = gamma * r_air * t[pick]
    m2 = (u[pick, :2] ** 2).sum(1) / a2
    p0 = p[pick] * (1 + 0.5 * (gamma - 1) * m2) ** (gamma / (gamma - 1))
    p0_inf = cond.p_inf * (1 + 0.5 * (gamma - 1) * cond.mach**2) ** (gamma / (gamma - 1))
    return float(np.max(1.0 - p0 / p0_inf))


def _farfield_limit() -> dict | None:
    """Cd at an infinite farfield from the two largest radii of farfield.json (Cd = Cd_inf + a / R)."""
    path = ROOT / "benchmarks" / "results" / "farfield.json"
    if not path.is_file():
        return None
    rows = sorted(json.loads(path.read_text()), key=lambda r: r["radius_c"])
    (r1, c1), (r2, c2) = ((r["radius_c"], r["Cd_mean_last_9k"]) for r in rows[-2:])
    a = (c1 - c2) / (1 / r1 - 1 / r2)
    return {"radii": [r1, r2], "cd": [c1, c2], "cd_inf": c2 - a / r2, "share_of_100c": a / r2}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=25000, help="iterations per run (from the converged baseline)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once (one core each)")
    args = ap.parse_args()
    warm = ROOT / "data" / "cfd-dataset.warmstart.npz"
    if not warm.is_file():
        raise SystemExit(f"{warm}: missing (aero-opt cfd-dataset aero_opt/samples/configs/default.yaml --warm-start-only)")
    CACHE.mkdir(parents=True, exist_ok=True)
    todo, done = [], {}
    for name, schemes in VARIANTS.items():
        f = CACHE / f"{'-'.join(schemes)}-{args.iterations}.json"
        if f.is_file():
            done[name] = json.loads(f.read_text())
        else:
            todo.append({"name": name, "schemes": schemes, "warm": str(warm), "iterations": args.iterations, "file": str(f)})
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for task, res in zip(todo, pool.map(_run, todo)):
            Path(task["file"]).write_text(json.dumps(res) + "\n")
            done[task["name"]] = res
            print(f"{res['name']}: {res['status']}, Cd {res['cd_last']:.5f}", flush=True)
    rows = []
    for name in VARIANTS:
        r = done[name]
        h = np.asarray(r["cd_history"], dtype=float)[-WINDOW:]
        mean = float(h.mean()) if len(h) else float("nan")
        rows.append({"variant": name, "flux": r["schemes"][0], "limiter": r["schemes"][1], "status": r["status"],
                     "iterations": r["iterations"], "wall_s": round(r["wall_s"], 1), "Cd_mean_last_9k": mean,
                     "band_last_9k_%": 100 * float(np.ptp(h)) / mean if len(h) else float("nan"),
                     "vs_SU2_%": 100 * (mean / SU2 - 1), "p0_loss_upstream_%": 100 * r["p0_loss"]})  # fmt: skip
    base = rows[0]["Cd_mean_last_9k"]
    for r in rows:
        r["vs_shipped_%"] = 100 * (r["Cd_mean_last_9k"] / base - 1)
    far = _farfield_limit()
    cmd = "`.venv/bin/python benchmarks/schemes.py" + ("" if args.iterations == 25000 else f" --iterations {args.iterations}") + "`"
    lines = ["# Euler numerics against SU2's NACA 0012 Cd (ADODG case 1)", "",
             f"Command: {cmd}; machine: {platform.machine()}, OpenFOAM v1912 (Debian), Python {platform.python_version()}.", "",
             f"`coarse` template (farfield 100 c), rhoCentralFoam with local time stepping, maxCo 0.2; every run starts "
             f"from the shipped converged solution of the shipped numerics and goes {args.iterations:,} iterations "
             f"(one core each, {args.jobs} at once). Cd: mean of the last {WINDOW:,} iterations; SU2 medium grid "
             f"{SU2}. `p0 loss upstream`: the largest total-pressure loss 1 - p0/p0_inf in the wall cells at "
             "x < 0.4 c, ahead of the shock, where exact Euler flow has none: the scheme's spurious entropy.", "",
             "| variant | status | iterations | wall_s | Cd (mean last 9k) | band last 9k % | vs shipped % | vs SU2 % | p0 loss upstream % |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        lines.append(f"| {r['variant']} | {r['status']} | {r['iterations']} | {r['wall_s']} | {r['Cd_mean_last_9k']:.5f} | "
                     f"{r['band_last_9k_%']:.2f} | {r['vs_shipped_%']:+.2f} | {r['vs_SU2_%']:+.2f} | {r['p0_loss_upstream_%']:.3f} |")  # fmt: skip
    if far is not None:
        share = 100 * far["share_of_100c"] / SU2
        lines += ["", f"Farfield: through the radii {far['radii'][0]:g} c and {far['radii'][1]:g} c of `farfield.md` "
                  f"(Cd {far['cd'][0]:.5f}, {far['cd'][1]:.5f}), Cd = Cd_inf + a / R gives Cd_inf {far['cd_inf']:.5f}: "
                  f"the 100 c farfield still adds {1e4 * far['share_of_100c']:.1f} counts ({share:.1f} % of SU2's value)."]  # fmt: skip
    lines.append("")
    out = ROOT / "benchmarks" / "results"
    (out / "schemes.md").write_text("\n".join(lines))
    (out / "schemes.json").write_text(json.dumps({"iterations": args.iterations, "rows": rows, "farfield": far,
                                                  "su2": SU2}, indent=2) + "\n")  # fmt: skip
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
