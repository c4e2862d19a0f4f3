"""Run a study: encode the initial airfoil, optimise the latent code, write every output, verify with CFD.

The work happens in ``OUT.partial`` and is renamed to ``OUT`` at the end, so ``OUT`` is either a
complete study or absent. Rerunning an interrupted study resumes: each airfoil's encoding, the
Adam state (saved every 25 iterations; nlopt methods restart from the best code saved) and each
finished CFD run are kept in ``OUT.partial``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import re
import shutil
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.study.schema import StudyConfig

STATE_EVERY = 25


@dataclass
class StudyContext:
    cfg: StudyConfig
    model: object
    surrogate: object
    terms: list
    settings: object
    conditions: object


def prepare(cfg: StudyConfig) -> StudyContext:
    """Load everything a study needs (model, surrogate, constraints); any problem is a ConfigError before work starts."""
    from aero_opt.representation.autodecoder import AutoDecoder

    if cfg.verify == "openfoam":
        from aero_opt.cfd.environment import openfoam_available

        if not openfoam_available():
            raise ConfigError(f"{cfg.source}: verify: openfoam needs OpenFOAM: run 'apt-get install -y openfoam' "
                              "(Debian's v1912 package), or set verify: none")  # fmt: skip
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    model = AutoDecoder.load(cfg.model_path(), template=cfg.template, device=cfg.device)
    surrogate = cfg.build_surrogate()
    conditions = cfg.flow_conditions()
    if hasattr(surrogate, "check_conditions"):
        surrogate.check_conditions(conditions)
    n_surf = len(model.template.surface)
    if getattr(surrogate, "n_vertices", n_surf) != n_surf and getattr(surrogate, "network", "") == "mlp":
        raise ConfigError(f"{cfg.source}: the surrogate takes {surrogate.n_vertices} surface vertices but template "
                          f"'{cfg.template}' has {n_surf}")  # fmt: skip
    return StudyContext(cfg, model, surrogate, cfg.build_terms(), cfg.optimizer_settings(), conditions)


def slug(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(spec).stem if spec.endswith(".dat") else spec).strip("-")


def _selig(surface: np.ndarray) -> np.ndarray:
    from surrogates.neuralfoil.kulfan import to_selig

    return to_selig(torch.as_tensor(surface)[None])[0].numpy()


def _write_history(history: list[dict], path: Path) -> None:
    keys = list(history[0]) if history else ["iteration"]

    def write(tmp: Path) -> None:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(history)

    atomic_write(path, write)


def encode_initial(ctx: StudyContext, spec: str, folder: Path) -> torch.Tensor:
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.representation.autodecoder import EncodeSettings

    path = folder / "latent_initial.npy"
    if path.is_file():
        return torch.as_tensor(np.load(path))
    pts = random_points(load_airfoil(spec), ctx.cfg.points, seed=ctx.cfg.seed)
    enc = ctx.model.encode(pts, EncodeSettings(init="nearest", seed=ctx.cfg.seed))
    atomic_write(path, lambda tmp: np.save(open(tmp, "wb"), enc.z.numpy()))
    return enc.z


def _decoded_mesh(ctx: StudyContext, z: torch.Tensor):
    with torch.no_grad():
        v = ctx.model.decode(torch.as_tensor(z, dtype=torch.float32), post="am")
    return ctx.model.template.with_vertices(v.double().cpu().numpy(), name=f"{ctx.cfg.template}-decoded")


def _verify(ctx: StudyContext, mesh, path: Path):
    from aero_opt.cfd.result import CFDResult
    from surrogates.openfoam.surrogate import OpenFOAMEvaluator

    if path.is_file():
        return CFDResult.from_json(path.read_text())
    warm = Path("data/cfd-dataset.warmstart.npz")
    evaluator = OpenFOAMEvaluator(template=ctx.cfg.template, case="rans" if ctx.conditions.reynolds else "euler",
                                  controls=ctx.cfg.verify_controls, warm_start=str(warm) if warm.is_file() else None)  # fmt: skip
    result = evaluator.predict_mesh(mesh, ctx.conditions)
    atomic_write_text(path, result.to_json() + "\n")
    return result


def optimise_airfoil(ctx: StudyContext, spec: str, folder: Path, progress: bool = True) -> dict:
    """One optimisation from ``spec`` into ``folder``; returns its summary row."""
    from aero_opt.airfoils.writers import write_dat
    from aero_opt.mesh.io import export_all, plot_mesh
    from aero_opt.optimize import DesignProblem, minimize
    from aero_opt.study.plots import plot_history, plot_shape_evolution
    from surrogates.plot import plot_cp_curves

    done = folder / "summary.json"
    if done.is_file():
        return json.loads(done.read_text())
    folder.mkdir(parents=True, exist_ok=True)
    cfg = ctx.cfg
    z0 = encode_initial(ctx, spec, folder)
    problem = DesignProblem(ctx.model.surface_fast, ctx.surrogate, ctx.conditions, z0.to(ctx.model.device),
                            objective=cfg.objective, terms=ctx.terms, latent_weight=cfg.latent_weight)  # fmt: skip
    state_path = folder / "state.pt"
    state = torch.load(state_path, weights_only=False) if state_path.is_file() else None
    bar = tqdm(total=ctx.settings.max_iter, desc=f"{ctx.settings.algorithm} {spec}", unit="it",
               disable=not progress or cfg.starts is not None,  # multi_start shows a bar over the starts
               initial=state["iteration"] if state and not state.get("nlopt") else 0)  # fmt: skip

    def adam_callback(it, z, opt, history, snapshots, best):
        bar.update(1)
        bar.set_postfix(cd=f"{history[-1]['cd']:.5f}")
        if it % STATE_EVERY == 0:
            st = {"z": z.cpu().clone(), "optim": opt.state_dict(), "iteration": it, "history": history,
                  "snapshots": snapshots, "best": best}  # fmt: skip
            atomic_write(state_path, lambda tmp: torch.save(st, tmp))
        return False

    def nlopt_callback(it, x, history):
        bar.update(1)
        bar.set_postfix(cd=f"{history[-1]['cd']:.5f}")
        if it % STATE_EVERY == 0:
            st = {"z": torch.as_tensor(x).clone(), "iteration": 0, "history": [], "nlopt": True}
            atomic_write(state_path, lambda tmp: torch.save(st, tmp))
        return False

    start_rows, winner = None, "initial"
    try:
        if cfg.starts is not None:
            result, winner, start_rows = multi_start(ctx, problem, spec, z0, folder, progress)
        elif ctx.settings.algorithm == "adam":
            result = minimize(problem, ctx.settings, state=None if (state or {}).get("nlopt") else state,
                              callback=adam_callback)  # fmt: skip
        else:
            z_start = torch.as_tensor(state["z"]) if state else None
            result = minimize(problem, ctx.settings, z_start=z_start, callback=nlopt_callback)
    finally:
        bar.close()
    z_opt = torch.as_tensor(result.z, dtype=torch.float32)
    with torch.no_grad():
        s0 = problem.surface(problem.z0).cpu().double().numpy()
        s1 = problem.surface(z_opt.to(ctx.model.device)).cpu().double().numpy()
        p0 = ctx.surrogate.predict(torch.as_tensor(s0), ctx.conditions)
        p1 = ctx.surrogate.predict(torch.as_tensor(s1), ctx.conditions)
    np.save(folder / "latent_optimized.npy", result.z)
    write_dat(folder / "initial.dat", f"{spec} (encoded)", _selig(s0))
    write_dat(folder / "optimized.dat", f"{spec} optimised ({cfg.name})", _selig(s1))
    _write_history(result.history, folder / "history.csv")
    mesh1 = _decoded_mesh(ctx, z_opt)
    export_all(mesh1, folder / "mesh")
    plot_mesh(mesh1, folder / "mesh_zoom.png", zoom=(-0.05, 0.35, -0.14, 0.14),
              title=f"{spec} optimised: decoded mesh near the leading edge")  # fmt: skip
    title = f"{cfg.name}: {spec}" + ("" if winner == "initial" else f" (best start: {winner})")
    plot_shape_evolution(result.snapshots, s0, s1, folder / "shapes.png", title=title)
    plot_history(result.history, folder / "cd_history.png", title=f"{cfg.name}: {spec} ({result.algorithm})")
    cp0, cp1 = p0.cp[0].detach().cpu().numpy(), p1.cp[0].detach().cpu().numpy()
    curves = [(f"initial, {cfg.surrogate}", s0, cp0), (f"optimised, {cfg.surrogate}", s1, cp1)]
    row = {"spec": spec, "status": result.status.value, "algorithm": result.algorithm, "iterations": result.iterations,
           "seconds": result.seconds, "cd_initial": float(p0.cd[0]), "cl_initial": float(p0.cl[0]),
           "cd_optimized": result.cd, "cl_optimized": result.cl, "feasible": result.feasible,
           "constraints": result.constraints, "message": result.message,
           "cd_cfd_initial": None, "cd_cfd_optimized": None, "cfd": {}}  # fmt: skip
    if start_rows is not None:
        from aero_opt.study.plots import plot_starts

        row["start"], row["starts"] = winner, start_rows
        plot_starts(start_rows, winner, folder / "starts.png",
                    title=f"{cfg.name}: {spec}\noptimised {cfg.objective} per start (red: best feasible; hatched: infeasible)")  # fmt: skip
    row["surrogate_checkpoint"] = _checkpoint_id(ctx.surrogate)
    row["warnings"] = []
    if result.cd <= 0:
        row["warnings"].append(f"the surrogate predicts Cd = {result.cd:.5f} <= 0 at the optimum: it extrapolates beyond its "
                               "training data; check with verify: openfoam, bound the design (constraints, latent_weight) "
                               "or refine the surrogate with the SBO loop (aero-opt sbo)")  # fmt: skip
    if cfg.verify == "openfoam":
        # The two runs are independent subprocesses: with 2 workers they run side by side.
        with ThreadPoolExecutor(max(1, min(2, cfg.verify_workers))) as pool:
            f0 = pool.submit(_verify, ctx, _decoded_mesh(ctx, z0), folder / "cfd-initial.json")
            f1 = pool.submit(_verify, ctx, mesh1, folder / "cfd-optimized.json")
            r0, r1 = f0.result(), f1.result()
        row["cfd"] = {"initial": r0.summary(), "optimized": r1.summary()}
        row["cd_cfd_initial"] = r0.cd if r0.ok else None
        row["cd_cfd_optimized"] = r1.cd if r1.ok else None
        row["cl_cfd_initial"], row["cl_cfd_optimized"] = (r0.cl if r0.ok else None), (r1.cl if r1.ok else None)
        if r0.ok and len(r0.cp) == len(s0):
            curves.append(("initial, OpenFOAM", s0, np.asarray(r0.cp)))
        if r1.ok and len(r1.cp) == len(s1):
            curves.append(("optimised, OpenFOAM", s1, np.asarray(r1.cp)))
    plot_cp_curves(curves, folder / "cp.png", title=f"{cfg.name}: {spec}")
    atomic_write_text(folder / "summary.md", _airfoil_markdown(cfg, row, result))
    atomic_write_text(done, json.dumps(row, indent=2) + "\n")
    state_path.unlink(missing_ok=True)
    return row


def multi_start(ctx: StudyContext, problem, spec: str, z0: torch.Tensor, folder: Path, progress: bool):
    """The study's optimiser from the initial code and from every extra start (``starts`` in the YAML).

    Returns ``(result, winner, rows)``: the feasible result with the lowest objective (the least
    violating one when none is feasible), its start's name, and one summary row per start. Each
    finished start is kept in ``folder/starts/NAME.pt``, so a resumed run skips it.
    """
    from aero_opt.optimize import minimize
    from aero_opt.study.starts import start_codes

    codes = [("initial", z0.detach().cpu().numpy())]
    codes += [(f"start{i + 1}", z) for i, z in enumerate(start_codes(ctx, spec, z0, folder, progress=progress))]
    keep = folder / "starts"
    keep.mkdir(exist_ok=True)
    results = []
    for name, z in tqdm(codes, desc=f"{ctx.settings.algorithm} {spec}: {len(codes)} starts", unit="start",
                        disable=not progress):  # fmt: skip
        path = keep / f"{name}.pt"
        if path.is_file():
            r = torch.load(path, weights_only=False)
        else:
            r = minimize(problem, ctx.settings, z_start=torch.as_tensor(z, dtype=torch.float32).to(ctx.model.device))
            atomic_write(path, lambda tmp, r=r: torch.save(r, tmp))
        results.append((name, r))
    rows = [{"start": n, "objective": r.objective, "cd": r.cd, "cl": r.cl, "feasible": r.feasible,
             "max_violation": max((c["max_value"] for c in r.constraints.values()), default=0.0),
             "iterations": r.iterations, "seconds": r.seconds} for n, r in results]  # fmt: skip
    feasible = [i for i, row in enumerate(rows) if row["feasible"]]
    if feasible:
        i = min(feasible, key=lambda i: rows[i]["objective"])
    else:
        i = min(range(len(rows)), key=lambda i: rows[i]["max_violation"])
    return results[i][1], rows[i]["start"], rows


def _checkpoint_id(surrogate) -> str | None:
    """``NAME sha1 HASH12`` of a trained surrogate's checkpoint, plus ``symmetrized`` when the gcnn averages
    each surface with its mirror (a batch resumed after a retrain or a change of mode shows it), else None."""
    import hashlib

    path = getattr(surrogate, "path", None)
    if path is None or not Path(path).is_file():
        return None
    mode = ", symmetrized" if getattr(surrogate, "symmetrize", False) else ""
    return f"{Path(path).name} sha1 {hashlib.sha1(Path(path).read_bytes()).hexdigest()[:12]}{mode}"


def _pct(a, b) -> str:
    return f"{100 * (b - a) / a:+.1f} %" if (a and b is not None) else "n/a"


def _airfoil_markdown(cfg: StudyConfig, row: dict, result) -> str:
    lines = [f"# {cfg.name}: {row['spec']}", "",
             f"Optimiser {row['algorithm']}: {row['status']} after {row['iterations']} iterations in {row['seconds']:.2f} s "
             f"({row['message']}). Surrogate `{cfg.surrogate}` ({row.get('surrogate_checkpoint') or 'no checkpoint'}), "
             f"conditions {cfg.conditions}, objective `{cfg.objective}`.", "",
             "| | initial | optimised | change |", "|---|---|---|---|",
             f"| Cd (surrogate) | {row['cd_initial']:.5f} | {row['cd_optimized']:.5f} | {_pct(row['cd_initial'], row['cd_optimized'])} |",
             f"| Cl (surrogate) | {row['cl_initial']:.4f} | {row['cl_optimized']:.4f} | |"]  # fmt: skip
    if cfg.verify == "openfoam":
        c0, c1 = row["cd_cfd_initial"], row["cd_cfd_optimized"]
        f = lambda v: f"{v:.5f}" if v is not None else "failed"  # noqa: E731
        lines.append(f"| Cd (OpenFOAM) | {f(c0)} | {f(c1)} | {_pct(c0, c1)} |")
        for k in ("initial", "optimized"):
            c = row["cfd"][k]
            lines.append(f"\nOpenFOAM {k}: {c['status']} ({c['reason']}), {c['iterations']} iterations, {c['wall_time']:.0f} s.")
    lines += [f"\n**Warning:** {w}." for w in row.get("warnings", [])]
    lines += ["", "## Constraints", "", "```", result.constraint_table(), "```", ""]
    if row.get("starts"):
        lines += ["## Starts", "",
                  f"{len(row['starts'])} starts ({cfg.starts.doe} design of experiments around the initial airfoil); "
                  f"the best feasible one, **{row['start']}**, is the optimum above (`starts.png`).", "",
                  f"| start | {cfg.objective} (surrogate) | Cd (surrogate) | max constraint value | feasible | s |",
                  "|---|---|---|---|---|---|"]  # fmt: skip
        for r in row["starts"]:
            mark = "**" if r["start"] == row["start"] else ""
            lines.append(f"| {mark}{r['start']}{mark} | {r['objective']:.5f} | {r['cd']:.5f} | {r['max_violation']:.2e} "
                         f"| {'yes' if r['feasible'] else 'no'} | {r['seconds']:.1f} |")  # fmt: skip
        lines.append("")
    return "\n".join(lines)


def _batch_markdown(cfg: StudyConfig, rows: list[dict]) -> str:
    lines = [f"# {cfg.name}: {len(rows)} airfoils", "",
             "| airfoil | Cd init (sur.) | Cd opt (sur.) | change | Cd init (CFD) | Cd opt (CFD) | change | feasible | s |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    f = lambda v: f"{v:.5f}" if v is not None else "-"  # noqa: E731
    for r in rows:
        lines.append(f"| {r['spec']} | {r['cd_initial']:.5f} | {r['cd_optimized']:.5f} | {_pct(r['cd_initial'], r['cd_optimized'])} "
                     f"| {f(r['cd_cfd_initial'])} | {f(r['cd_cfd_optimized'])} | {_pct(r['cd_cfd_initial'], r['cd_cfd_optimized'])} "
                     f"| {'yes' if r['feasible'] else 'no'} | {r['seconds']:.1f} |")  # fmt: skip
    ids = sorted({str(r.get("surrogate_checkpoint")) for r in rows})
    if len(ids) > 1:  # resumed across a retrain of the shipped surrogate: say which rows used which
        lines += ["", "The rows used more than one surrogate checkpoint:", ""]
        lines += [f"- {i}: {', '.join(r['spec'] for r in rows if str(r.get('surrogate_checkpoint')) == i)}" for i in ids]
    return "\n".join(lines) + "\n"


def run_study(cfg: StudyConfig, force: bool = False, progress: bool = True) -> Path:
    """Run every initial airfoil of the study; returns the output folder."""
    from aero_opt.study.plots import plot_batch

    final = Path(cfg.out)
    work = final.with_name(final.name + ".partial")
    if final.exists() and not force:
        raise ConfigError(f"{final} already exists; remove it or pass --force to overwrite it")
    ctx = prepare(cfg)
    settings = {k: v for k, v in dataclasses.asdict(cfg).items() if k != "verify_workers"}  # resources, not results
    if settings.get("starts") is None:
        settings.pop("starts", None)  # a single-start study keeps the stamp it had before the key existed
    stamp = json.dumps(settings, sort_keys=True, default=str)
    marker = work / "study.json"
    if work.exists() and marker.is_file() and marker.read_text() != stamp:
        raise ConfigError(f"{work} holds an interrupted run of another configuration; remove it to start afresh")
    work.mkdir(parents=True, exist_ok=True)
    atomic_write_text(marker, stamp)
    batch = len(cfg.initial) > 1
    rows = []
    for spec in cfg.initial:
        folder = work / slug(spec) if batch else work
        rows.append(optimise_airfoil(ctx, spec, folder, progress=progress))
    if batch:
        atomic_write_text(work / "summary.json", json.dumps({"study": cfg.name, "rows": rows}, indent=2) + "\n")
        atomic_write_text(work / "summary.md", _batch_markdown(cfg, rows))
        plot_batch(rows, work / "batch.png", title=cfg.name)
    if final.exists():
        shutil.rmtree(final)
    work.rename(final)
    return final
