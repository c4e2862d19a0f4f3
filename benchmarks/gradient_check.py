"""How far can the surrogate's gradient be trusted? dCd/dt along latent directions at an SBO incumbent: the
surrogate's directional derivative against central differences of OpenFOAM Cd.

    .venv/bin/python benchmarks/gradient_check.py [--sbo runs/sbo-tr-naca0012-bounding-bumps] [--step 0.002] [--jobs 2]

At the incumbent z of a trust-region SBO run (``incumbent_z.npy``, its last round's fine-tuned surrogate,
the design surface of its study), three unit directions d in its design space (the latent code, and the
surface modes' coefficients when the study has them): the surrogate's steepest descent,
and two random directions orthogonal to it. Each step t is scaled so that the surface moves at most ``step``
chords; OpenFOAM runs the designs z +- t d (the study's template and controls, each started from the
incumbent's converged fields), and (Cd+ - Cd-) / 2t is compared with the surrogate's d . grad Cd. The CFD
difference is only meaningful when |Cd+ - Cd-| exceeds the runs' settled band; the table gives both.
Finished runs are cached under ``benchmarks/results/gradient_check/`` (committed: the benchmark resumes).
Writes benchmarks/results/gradient_check.{md,json}.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
CACHE = ROOT / "benchmarks" / "results" / "gradient_check"


def run_task(task: dict) -> dict:
    """One CFD run of a design surface (a worker process); its summary as a dict. ``task``: ``template``,
    ``surface`` ``(S, 2)``, ``conditions``, ``controls``, ``fields`` (a warm start ``.npz`` or ""), and
    optionally ``save_fields`` (a path for the final fields)."""
    import torch

    from aero_opt.cfd.conditions import SolverControls, make_conditions
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.mesh.templates import build_template
    from aero_opt.representation.outline import surface_mesher

    torch.set_num_threads(1)
    mesh = surface_mesher(build_template(task["template"])).mesh(np.asarray(task["surface"]), name="gradient-check")
    init = None
    if task["fields"]:
        with np.load(task["fields"]) as f:
            init = {k: f[k].astype(float) for k in f.files}
    keep = task.get("save_fields")  # where to keep the final cell fields (a later run's warm start)
    r = run_cfd(mesh, make_conditions("euler", **task["conditions"]), SolverControls(**task["controls"]),
                keep_case="never", initial_fields=init, return_fields=bool(keep))  # fmt: skip
    if keep and r.cell_fields:
        Path(keep).parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(keep).with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **{k: np.asarray(v, dtype=np.float32) for k, v in r.cell_fields.items()})
        tmp.replace(keep)
    return {"status": r.status.value, "cd": r.cd, "cl": r.cl, "iterations": r.iterations, "wall_s": r.wall_time,
            "cd_band": getattr(r, "cd_band", float("nan")), "reason": r.reason}  # fmt: skip


def run_cached(tasks: dict[str, dict], cache: dict, cache_file: Path, jobs: int, label=str, indent: int = 2) -> None:
    """Run the CFD ``tasks`` (``{name: task}``, see :func:`run_task`) ``jobs`` at a time into ``cache``
    (``{name: summary}``), writing ``cache_file`` after every run (a killed benchmark resumes); ``label``
    names a run in the progress lines."""
    if not tasks:
        return
    print(f"{len(tasks)} OpenFOAM runs, {jobs} at a time ...", flush=True)
    with ProcessPoolExecutor(jobs) as pool:
        for name, res in zip(tasks, pool.map(run_task, tasks.values())):
            cache[name] = res
            cache_file.write_text(json.dumps(cache, indent=indent) + "\n")  # after every run: resumable
            print(f"  {label(name)}: {res['status']} Cd {res['cd']:.5f} ({res['iterations']} it, {res['wall_s']:.0f} s)",
                  flush=True)  # fmt: skip


def main() -> int:
    import torch

    from aero_opt.cfd.conditions import SolverControls, make_conditions
    from aero_opt.sbo.loop import load_sbo
    from aero_opt.sbo.trust_region import displacement
    from aero_opt.samples.build import _field_file, sample_key
    from aero_opt.study.context import encode_initial, initial_design, prepare, slug
    from aero_opt.study.schema import VerifySpec, load_study

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sbo", default="runs/sbo-tr-naca0012-bounding-bumps", help="a trust-region SBO output folder")
    ap.add_argument("--config", default="studies/sbo-tr-naca0012-bounding-bumps.yaml", help="its SBO YAML")
    ap.add_argument("--step", type=float, default=0.002, help="largest surface displacement of each step (chords)")
    ap.add_argument("--directions", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(1)
    sbo = Path(args.sbo)
    cfg = load_sbo(args.config)
    state = json.loads((sbo / "state.json").read_text())
    rounds = [int(s.split("-")[1]) for s in state["done"] if s.startswith("round-")]
    if not rounds:
        sys.exit(f"{sbo}: no finished round; run aero-opt sbo {args.config} first")
    model_path = sbo / f"round-{max(rounds)}" / "surrogate" / "model.pt"
    study = load_study(cfg.study)
    spec = cfg.initial[0]
    ctx = prepare(dataclasses.replace(study, surrogate="gcnn", device="cpu", verify=VerifySpec(),
                                      surrogate_options={"checkpoint": str(model_path)}))  # fmt: skip
    folder = sbo / "initial" / slug(spec)
    z0 = encode_initial(ctx, spec, folder)
    design = initial_design(ctx, spec, z0, folder)
    inc = state["trust_region"]["incumbent"]
    z = design.start(torch.tensor(inc["z"], dtype=torch.float32))  # a design-of-experiments code gets zero modes

    def cd_of(zz: torch.Tensor) -> torch.Tensor:
        return ctx.surrogate.predict(design(zz).reshape(-1, 2), ctx.conditions).cd.reshape(())

    zg = z.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(cd_of(zg), zg)
    gen = torch.Generator().manual_seed(0)
    dirs = [-g / g.norm()]
    while len(dirs) < args.directions:
        u = torch.randn(z.shape, generator=gen)
        for d in dirs:
            u = u - (u @ d) * d
        dirs.append(u / u.norm())
    centre = design(z).reshape(-1, 2).detach()
    key = f"{inc['name']}|{model_path.stat().st_size}|{args.step}"
    CACHE.mkdir(parents=True, exist_ok=True)
    cache_file = CACHE / "runs.json"
    cache = json.loads(cache_file.read_text()) if cache_file.is_file() else {}
    db = sbo / "dataset.sqlite"
    cond = {"mach": study.conditions.mach, "alpha": study.conditions.alpha}
    fields = _field_file(db.with_suffix(".fields"), sample_key(inc["name"], cond))
    controls = {**dataclasses.asdict(make_conditions("euler").default_controls()), **cfg.controls}
    SolverControls(**controls)  # validated before any run
    rows, tasks = [], {}
    for i, d in enumerate(dirs):
        # t such that the surface moves `step` chords (the map is near-linear at this scale)
        t = args.step / max(displacement(design, z + 1e-2 * d, centre) / 1e-2, 1e-12)
        with torch.no_grad():
            slope = float(torch.autograd.functional.jvp(cd_of, z, d)[1])
        row = {"direction": "steepest descent" if i == 0 else f"random {i}", "t": t, "surrogate_dcd_dt": slope,
               "surrogate_cd": float(cd_of(z).detach())}  # fmt: skip
        for sign in (1, -1):
            zz = z + sign * t * d
            name = f"{key}|{i}|{sign:+d}"
            row[f"displacement_{'+' if sign > 0 else '-'}"] = displacement(design, zz, centre)
            row[f"surrogate_cd_{'+' if sign > 0 else '-'}"] = float(cd_of(zz).detach())
            if name not in cache:
                tasks[name] = {"template": study.template, "surface": design(zz).reshape(-1, 2).detach().double().numpy().tolist(),
                               "conditions": cond,
                               "controls": controls, "fields": str(fields) if fields.is_file() else ""}  # fmt: skip
        rows.append(row)
    run_cached(tasks, cache, cache_file, args.jobs, label=lambda name: name.rsplit("|", 2)[-2:])
    for i, row in enumerate(rows):
        p, m = cache[f"{key}|{i}|+1"], cache[f"{key}|{i}|-1"]
        row.update(cfd_cd_plus=p["cd"], cfd_cd_minus=m["cd"], cfd_status=f"{m['status']}/{p['status']}",
                   cfd_band=max(p["cd_band"], m["cd_band"]))  # fmt: skip
        row["cfd_dcd_dt"] = (p["cd"] - m["cd"]) / (2 * row["t"])
        row["surrogate_fd_dcd_dt"] = (row["surrogate_cd_+"] - row["surrogate_cd_-"]) / (2 * row["t"])  # same steps as CFD
        row["cfd_difference_over_band"] = abs(p["cd"] - m["cd"]) / max(row["cfd_band"], 1e-12)
        row["ratio_surrogate_over_cfd"] = row["surrogate_dcd_dt"] / row["cfd_dcd_dt"] if row["cfd_dcd_dt"] else float("nan")
    machine = f"{platform.machine()}, {platform.python_version()}"
    out = ROOT / "benchmarks" / "results"
    (out / "gradient_check.json").write_text(json.dumps({"sbo": str(sbo), "incumbent": {k: v for k, v in inc.items() if k != "z"},
                                                         "surrogate": str(model_path), "step": args.step, "rows": rows},
                                                        indent=2) + "\n")  # fmt: skip
    lines = ["# Surrogate gradient against OpenFOAM central differences", "",
             f"Command: `.venv/bin/python benchmarks/gradient_check.py --sbo {args.sbo} --step {args.step}`; machine: {machine}.", "",
             f"At the incumbent of `{sbo}` ({inc['name']}, CFD Cd {inc['cd']:.5f}) with its round-{max(rounds)} surrogate. "
             f"Each step moves the surface at most {args.step} c; OpenFOAM runs the two sides from the incumbent's fields "
             f"with the loop's controls. `CFD diff / band`: |Cd+ - Cd-| over the larger settled band of the two runs "
             "(below about 2 the CFD slope is noise). The random directions are orthogonal to the surrogate's gradient, "
             "so its derivative along them is zero: their CFD slope is what the surrogate's gradient misses. "
             "`surrogate slope, same steps`: the surrogate's own central difference over the CFD's steps (the "
             "derivative and this differ where the surrogate curves within the step).", "",
             "| direction | surrogate dCd/dt | surrogate slope, same steps | CFD dCd/dt | surrogate / CFD | Cd- / Cd+ (CFD) | Cd- / Cd+ (surrogate) | CFD diff / band | CFD status (- / +) |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        lines.append(f"| {r['direction']} | {r['surrogate_dcd_dt']:.4g} | {r['surrogate_fd_dcd_dt']:.4g} | {r['cfd_dcd_dt']:.4g} | "
                     f"{r['ratio_surrogate_over_cfd']:.2f} | {r['cfd_cd_minus']:.5f} / {r['cfd_cd_plus']:.5f} | "
                     f"{r['surrogate_cd_-']:.5f} / {r['surrogate_cd_+']:.5f} | {r['cfd_difference_over_band']:.1f} | {r['cfd_status']} |")  # fmt: skip
    (out / "gradient_check.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
