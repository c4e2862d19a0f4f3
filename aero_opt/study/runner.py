"""Run a study: encode the initial airfoil, optimise the latent code, write every output, verify with CFD.

The work happens in ``OUT.partial`` and is renamed to ``OUT`` at the end, so ``OUT`` is either a
complete study or absent. Rerunning an interrupted study resumes: each airfoil's encoding, the
Adam state (saved every 25 iterations; nlopt methods restart from the best code saved), each
optimised airfoil still waiting for its CFD (``optimized.json``) and each finished CFD run are kept
in ``OUT.partial``. A verified batch is a pipeline: the next airfoil is optimised while the CFD runs
of the earlier ones go on, ``verify.workers`` at a time.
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

from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.study.schema import StudyConfig, conditions_record

STATE_EVERY = 25


@dataclass
class StudyContext:
    cfg: StudyConfig
    model: object
    surrogate: object
    terms: list
    settings: object
    conditions: object

    @property
    def cfd_case(self) -> str:
        """The OpenFOAM case the verification runs: ``rans`` with a Reynolds number, else ``euler``."""
        return "rans" if self.conditions.reynolds else "euler"


def prepare(cfg: StudyConfig) -> StudyContext:
    """Load everything a study needs (model, surrogate, constraints); any problem is a ConfigError before work starts."""
    from aero_opt.representation.autodecoder import AutoDecoder

    if cfg.verify.solver == "openfoam":
        from aero_opt.openfoam_env import openfoam_available

        if not openfoam_available():
            raise ConfigError(f"{cfg.source}: verify: openfoam needs OpenFOAM: run 'apt-get install -y openfoam' "
                              "(Debian's v1912 package), or set verify: none")  # fmt: skip
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    model = AutoDecoder.load(cfg.model_path(), template=cfg.template, device=cfg.device)
    surrogate = cfg.build_surrogate()
    conditions = cfg.conditions
    surrogate.check_conditions(conditions)
    n_surf = len(model.template.surface)
    if surrogate.required_vertices is not None and surrogate.required_vertices != n_surf:
        raise ConfigError(f"{cfg.source}: the surrogate takes {surrogate.required_vertices} surface vertices but "
                          f"template '{cfg.template}' has {n_surf}")  # fmt: skip
    return StudyContext(cfg, model, surrogate, cfg.build_terms(), cfg.optimizer, conditions)


def slug(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(spec).stem if spec.endswith(".dat") else spec).strip("-")


def _selig(surface: np.ndarray) -> np.ndarray:
    from aero_opt.mesh.loops import to_selig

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


def _verify(ctx: StudyContext, mesh, path: Path, z: np.ndarray | None = None, spec: str = ""):
    """The CFD run of ``mesh`` (decoded from latent code ``z``, shape ``(d,)``), stored at ``path``.

    With ``verify.store`` the run of the same case (latent code, template, conditions) is read from that
    sample store when it holds one; with ``verify.add_runs: true`` a new run is also added to it at once
    (never by default: a shipped study does not write into a tracked file unless its YAML says so).
    """
    from aero_opt.cfd.result import CFDResult
    from aero_opt.samples.openfoam import OpenFOAMEvaluator

    store = ctx.cfg.verify.store if z is not None else None
    if path.is_file():
        result = CFDResult.from_json(path.read_text())
    elif store and (result := _stored_run(ctx, z)) is not None:
        atomic_write_text(path, result.to_json() + "\n")
        return result  # it is in the store already
    else:
        warm = Path("data/cfd-dataset.warmstart.npz")
        evaluator = OpenFOAMEvaluator(template=ctx.cfg.template, case=ctx.cfd_case,
                                      controls=ctx.cfg.verify.controls, warm_start=str(warm) if warm.is_file() else None)  # fmt: skip
        result = evaluator.predict_mesh(mesh, ctx.conditions)
        atomic_write_text(path, result.to_json() + "\n")
    if store and ctx.cfg.verify.add_runs:
        _store_run(ctx, z, spec, path.stem.removeprefix("cfd-"), result)
    return result


def _stored_run(ctx: StudyContext, z: np.ndarray):
    """The run of latent code ``z`` from ``verify.store`` as a CFD result, or ``None`` (also for a solver
    crash or a wall-time limit, which may be transient and is run again). The case decides, not the solver
    controls it ran with: a stored run settled by the same Cd rule (or capped) is the same answer within that
    rule's tolerance."""
    from aero_opt.cfd.result import CFDResult, CFDStatus
    from aero_opt.samples.build import SOLVER_CRASH
    from aero_opt.samples.store import SampleStore

    if not Path(ctx.cfg.verify.store).is_file():
        return None
    with SampleStore(ctx.cfg.verify.store, readonly=True) as st:
        s = st.find_case(z, conditions_record(ctx.cfg.conditions), ctx.cfg.template)
    if s is None or (s.status == "failed" and SOLVER_CRASH.match(s.reason or "")):
        return None
    return CFDResult(status=CFDStatus(s.status), case=ctx.cfd_case,
                     conditions=conditions_record(ctx.cfg.conditions), cd=s.cd, cl=s.cl, iterations=s.iterations,
                     wall_time=s.wall_time, reason=s.reason, openfoam=s.openfoam or "unknown",
                     case_dir=f"{ctx.cfg.verify.store}:{s.key}", cp=np.asarray(s.cp), p_surface=np.asarray(s.p),
                     log_tail=f"reused from {ctx.cfg.verify.store} (sample {s.key})")  # fmt: skip


def _store_run(ctx: StudyContext, z: np.ndarray, spec: str, which: str, result) -> None:
    """Add the run to ``verify.store`` unless that case is there already (``SampleStore.add_new``); a run
    of a case stored as a transient failure (solver crash, wall-time limit) takes that sample's place."""
    from aero_opt.samples.build import SOLVER_CRASH
    from aero_opt.samples.from_study import run_sample
    from aero_opt.samples.store import SampleStore

    sample = run_sample(ctx.model, ctx.cfg.name, spec, which, result, z, conditions_record(ctx.cfg.conditions), ctx.cfg.template)
    with SampleStore(ctx.cfg.verify.store) as st:
        old = st.find_case(z, conditions_record(ctx.cfg.conditions), ctx.cfg.template)
        if old is not None and old.status == "failed" and SOLVER_CRASH.match(old.reason or ""):
            st.put(dataclasses.replace(sample, key=old.key))  # the same key: a dataset build sees it done
        else:
            st.add_new([sample])


def optimise_airfoil(ctx: StudyContext, spec: str, folder: Path, progress: bool = True) -> dict:
    """One optimisation from ``spec`` into ``folder``, verified with CFD when the study asks; returns its
    summary row. A batch study pipelines these steps instead (:func:`_run_batch_verified`)."""
    done = folder / "summary.json"
    if done.is_file():
        return json.loads(done.read_text())
    stage = _optimised(ctx, spec, folder, progress)
    runs = None
    if ctx.cfg.verify.solver == "openfoam":
        # The two runs are independent subprocesses: with 2 workers they run side by side.
        with ThreadPoolExecutor(max(1, min(2, ctx.cfg.verify.workers))) as pool:
            runs = tuple(f.result() for f in _submit_verify(pool, ctx, folder, spec))
    return _finish(ctx, folder, stage, runs)


def _optimised(ctx: StudyContext, spec: str, folder: Path, progress: bool) -> dict:
    """Encode and optimise ``spec`` into ``folder`` and write every output that needs no CFD; returns the
    stage record (the row so far, the constraint table, the surfaces and surrogate Cp before and after).

    The record is kept in ``optimized.json`` + ``optimized.npz`` until the airfoil is finished, so a
    resumed study goes straight to the CFD runs it still lacks.
    """
    from aero_opt.airfoils.writers import write_dat
    from aero_opt.mesh.io import export_all, plot_mesh
    from aero_opt.optimize import DesignProblem, minimize
    from aero_opt.study.plots import plot_history, plot_shape_evolution

    record, arrays = folder / "optimized.json", folder / "optimized.npz"
    if record.is_file() and arrays.is_file():
        with np.load(arrays) as a:
            return {**json.loads(record.read_text()), **{k: a[k] for k in a.files}}
    folder.mkdir(parents=True, exist_ok=True)
    cfg = ctx.cfg
    z0 = encode_initial(ctx, spec, folder)
    problem = DesignProblem(ctx.model.surface_fast, ctx.surrogate, ctx.conditions, z0.to(ctx.model.device),
                            objective=cfg.objective, terms=ctx.terms, latent_weight=cfg.latent_weight)  # fmt: skip
    state_path = folder / "state.pt"
    state = load_checkpoint(state_path) if state_path.is_file() else None
    resumed = state["iteration"] if state and state.get("optimizer", "adam") == "adam" and "optim" in state else 0
    bar = tqdm(total=ctx.settings.max_iter, desc=f"{ctx.settings.algorithm} {spec}", unit="it",
               disable=not progress or cfg.starts is not None,  # multi_start shows a bar over the starts
               initial=resumed)  # fmt: skip

    def callback(p) -> bool:
        bar.update(1)
        bar.set_postfix(cd=f"{p.history[-1]['cd']:.5f}")
        if p.iteration % STATE_EVERY == 0:
            st = p.resume_state()
            atomic_write(state_path, lambda tmp: torch.save(st, tmp))
        return False

    start_rows, winner = None, "initial"
    try:
        if cfg.starts is not None:
            result, winner, start_rows = multi_start(ctx, problem, spec, z0, folder, progress)
        else:
            result = minimize(problem, ctx.settings, callback=callback, resume=state)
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
    row["surrogate_checkpoint"] = ctx.surrogate.checkpoint_id()
    row["warnings"] = []
    if result.cd <= 0:
        row["warnings"].append(f"the surrogate predicts Cd = {result.cd:.5f} <= 0 at the optimum: it extrapolates beyond its "
                               "training data; check with verify: openfoam, bound the design (constraints, latent_weight) "
                               "or refine the surrogate with the SBO loop (aero-opt sbo)")  # fmt: skip
    stage = {"row": row, "constraint_table": result.constraint_table()}
    atomic_write(arrays, lambda tmp: np.savez(open(tmp, "wb"), s0=s0, s1=s1, cp0=cp0, cp1=cp1))
    atomic_write_text(record, json.dumps(stage, indent=2) + "\n")  # written last: it marks the stage done
    state_path.unlink(missing_ok=True)
    return {**stage, "s0": s0, "s1": s1, "cp0": cp0, "cp1": cp1}


def _submit_verify(pool: ThreadPoolExecutor, ctx: StudyContext, folder: Path, spec: str) -> list:
    """Submit the CFD runs of the initial and the optimised decoded mesh; a run already done returns at once."""
    zs = {k: np.load(folder / f"latent_{k}.npy") for k in ("initial", "optimized")}
    meshes = {k: _decoded_mesh(ctx, torch.as_tensor(z)) for k, z in zs.items()}
    return [pool.submit(_verify, ctx, meshes[k], folder / f"cfd-{k}.json", zs[k], spec) for k in ("initial", "optimized")]


def _finish(ctx: StudyContext, folder: Path, stage: dict, runs: tuple | None) -> dict:
    """Add the CFD runs ``(initial, optimised)`` (or none) to the stage record; write ``cp.png``,
    ``summary.md`` and, last, ``summary.json``. Returns the row."""
    from aero_opt.surrogate.plot import plot_cp_curves

    cfg, row = ctx.cfg, dict(stage["row"])
    row.setdefault("surrogate", cfg.surrogate)
    s0, s1 = stage["s0"], stage["s1"]
    curves = [(f"initial, {cfg.surrogate}", s0, stage["cp0"]), (f"optimised, {cfg.surrogate}", s1, stage["cp1"])]
    if runs is not None:
        r0, r1 = runs
        row["cfd"] = {"initial": r0.summary(), "optimized": r1.summary()}
        row["cd_cfd_initial"] = r0.cd if r0.ok else None
        row["cd_cfd_optimized"] = r1.cd if r1.ok else None
        row["cl_cfd_initial"], row["cl_cfd_optimized"] = (r0.cl if r0.ok else None), (r1.cl if r1.ok else None)
        if r0.ok:
            curves.append(("initial, OpenFOAM", s0, np.asarray(r0.cp)))
        if r1.ok:
            curves.append(("optimised, OpenFOAM", s1, np.asarray(r1.cp)))
    plot_cp_curves(curves, folder / "cp.png", title=f"{cfg.name}: {row['spec']}")
    atomic_write_text(folder / "summary.md", _airfoil_markdown(cfg, row, stage["constraint_table"]))
    atomic_write_text(folder / "summary.json", json.dumps(row, indent=2) + "\n")
    for name in ("optimized.json", "optimized.npz"):
        (folder / name).unlink(missing_ok=True)
    return row


def wait_for_one_more(pending: dict[int, tuple[dict, list]]) -> None:
    """Block until one more of the pending CFD futures ends.

    Only the futures still running are waited on: ``concurrent.futures.wait`` with ``FIRST_COMPLETED``
    returns at once when any future given is already done, so waiting on an airfoil whose first run has
    ended while its second goes on would spin a core that the solvers need.
    """
    import concurrent.futures as cf

    running = [f for _, fs in pending.values() for f in fs if not f.done()]
    if running:
        cf.wait(running, return_when=cf.FIRST_COMPLETED)


def _run_batch_verified(ctx: StudyContext, folders: list[tuple[str, Path]], progress: bool) -> list[dict]:
    """A verified batch as a pipeline: while the CFD runs of one airfoil go on (``verify.workers`` at once,
    across airfoils), the next airfoil is already encoded and optimised, so no core waits for the slowest
    run of an airfoil. Each airfoil is finished as soon as both its runs are; returns the rows in order."""
    rows: list[dict | None] = [None] * len(folders)
    pending: dict[int, tuple[dict, list]] = {}
    todo = [i for i, (_, folder) in enumerate(folders) if not (folder / "summary.json").is_file()]
    for i, (_, folder) in enumerate(folders):
        if i not in todo:
            rows[i] = json.loads((folder / "summary.json").read_text())
    bar = tqdm(total=2 * len(todo), desc=f"{ctx.cfg.name}: CFD runs", unit="run", disable=not progress or not todo)

    def collect(block: bool) -> None:
        while pending:
            ready = [i for i, (_, fs) in pending.items() if all(f.done() for f in fs)]
            if not ready and block:
                wait_for_one_more(pending)
                continue
            if not ready:
                return
            for i in ready:
                stage, fs = pending.pop(i)
                rows[i] = _finish(ctx, folders[i][1], stage, tuple(f.result() for f in fs))

    pool = ThreadPoolExecutor(max(1, ctx.cfg.verify.workers))
    try:
        for i in todo:
            spec, folder = folders[i]
            stage = _optimised(ctx, spec, folder, progress)
            fs = _submit_verify(pool, ctx, folder, spec)
            for f in fs:
                f.add_done_callback(lambda _f: bar.update(1))
            pending[i] = (stage, fs)
            collect(block=False)
        collect(block=True)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)  # queued runs never start; finished ones are on disk
        raise
    finally:
        bar.close()
    pool.shutdown()
    return rows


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
            r = load_checkpoint(path)
        else:
            r = minimize(problem, ctx.settings, start=torch.as_tensor(z, dtype=torch.float32).to(ctx.model.device))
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


def _pct(a, b) -> str:
    return f"{100 * (b - a) / a:+.1f} %" if (a and b is not None) else "n/a"


def _command(cfg: StudyConfig) -> str:
    return f"Command: `aero-opt run {cfg.source}`."


def _airfoil_markdown(cfg: StudyConfig, row: dict, constraint_table: str) -> str:
    lines = [f"# {cfg.name}: {row['spec']}", "", _command(cfg), "",
             f"Optimiser {row['algorithm']}: {row['status']} after {row['iterations']} iterations in {row['seconds']:.2f} s "
             f"({row['message']}). Surrogate `{cfg.surrogate}` ({row.get('surrogate_checkpoint') or 'no checkpoint'}), "
             f"conditions {conditions_record(cfg.conditions)}, objective `{cfg.objective}`.", "",
             "| | initial | optimised | change |", "|---|---|---|---|",
             f"| Cd (surrogate) | {row['cd_initial']:.5f} | {row['cd_optimized']:.5f} | {_pct(row['cd_initial'], row['cd_optimized'])} |",
             f"| Cl (surrogate) | {row['cl_initial']:.4f} | {row['cl_optimized']:.4f} | |"]  # fmt: skip
    if cfg.verify.solver == "openfoam":
        c0, c1 = row["cd_cfd_initial"], row["cd_cfd_optimized"]
        f = lambda v: f"{v:.5f}" if v is not None else "failed"  # noqa: E731
        lines.append(f"| Cd (OpenFOAM) | {f(c0)} | {f(c1)} | {_pct(c0, c1)} |")
        for k in ("initial", "optimized"):
            c = row["cfd"][k]
            lines.append(f"\nOpenFOAM {k}: {c['status']} ({c['reason']}), {c['iterations']} iterations, {c['wall_time']:.0f} s.")
    lines += [f"\n**Warning:** {w}." for w in row.get("warnings", [])]
    lines += ["", "## Constraints", "", "```", constraint_table, "```", ""]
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
    lines = [f"# {cfg.name}: {len(rows)} airfoils", "", _command(cfg), "",
             "| airfoil | Cd init (sur.) | Cd opt (sur.) | change | Cd init (CFD) | Cd opt (CFD) | change | feasible | s |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip

    def cfd(r: dict, which: str) -> str:
        v = r.get(f"cd_cfd_{which}")
        return "-" if v is None else f"{v:.5f}" + (" *" if _capped(r, which) else "")

    for r in rows:
        lines.append(f"| {r['spec']} | {r['cd_initial']:.5f} | {r['cd_optimized']:.5f} | {_pct(r['cd_initial'], r['cd_optimized'])} "
                     f"| {cfd(r, 'initial')} | {cfd(r, 'optimized')} | {_pct(r.get('cd_cfd_initial'), r.get('cd_cfd_optimized'))} "
                     f"| {'yes' if r['feasible'] else 'no'} | {r['seconds']:.1f} |")  # fmt: skip
    lines += ["", *_batch_totals(rows)]
    ids = sorted({str(r.get("surrogate_checkpoint")) for r in rows})
    if len(ids) > 1:  # resumed across a retrain of the shipped surrogate: say which rows used which
        lines += ["", "The rows used more than one surrogate checkpoint:", ""]
        lines += [f"- {i}: {', '.join(r['spec'] for r in rows if str(r.get('surrogate_checkpoint')) == i)}" for i in ids]
    return "\n".join(lines) + "\n"


def _capped(row: dict, which: str) -> bool:
    """Whether the row's ``which`` (initial/optimized) CFD run stopped at the iteration cap."""
    return (row.get("cfd") or {}).get(which, {}).get("status") == "max_iter"


def _batch_totals(rows: list[dict]) -> list[str]:
    """Median relative Cd change (surrogate and CFD), how many airfoils CFD confirms as improved, and
    a note on runs that hit the iteration cap (their Cd is the last value, marked ``*``)."""
    sur = [(r["cd_optimized"] - r["cd_initial"]) / r["cd_initial"] for r in rows]
    both = [r for r in rows if r.get("cd_cfd_initial") and r.get("cd_cfd_optimized") is not None]
    out = [f"Median Cd change, surrogate: {100 * float(np.median(sur)):+.1f} % over {len(rows)} airfoils."]
    if both:
        cfd = [(r["cd_cfd_optimized"] - r["cd_cfd_initial"]) / r["cd_cfd_initial"] for r in both]
        better = sum(c < 0 for c in cfd)
        out.append(f"Median Cd change, OpenFOAM: {100 * float(np.median(cfd)):+.1f} % over {len(both)} airfoils; "
                   f"OpenFOAM confirms a lower Cd for {better} of {len(both)}.")  # fmt: skip
    capped = sum(_capped(r, w) for r in rows for w in ("initial", "optimized"))
    if capped:
        out.append(f"`*` {capped} CFD run(s) reached the iteration cap without settling; their Cd is the last value.")
    return out


def run_study(cfg: StudyConfig, force: bool = False, progress: bool = True) -> Path:
    """Run every initial airfoil of the study; returns the output folder."""
    from aero_opt.study.plots import plot_batch

    final = Path(cfg.out)
    work = final.with_name(final.name + ".partial")
    if final.exists() and not force:
        raise ConfigError(f"{final} already exists; remove it or pass --force to overwrite it")
    ctx = prepare(cfg)
    if cfg.verify.store and cfg.verify.add_runs:
        from aero_opt.samples.store import SampleStore

        # Created (or checked) here, before any worker: a worker that found the file already made by another
        # one, but not yet its table, would fail to read it.
        with SampleStore(cfg.verify.store):
            pass
    # resources, not results: how many CFD runs at once, and the store runs are reused from and kept in
    settings = dataclasses.asdict(cfg)
    settings["verify"] = {k: settings["verify"][k] for k in ("solver", "controls")}
    settings["conditions"] = conditions_record(cfg.conditions)
    if settings.get("starts") is None:
        settings.pop("starts", None)  # a single-start study keeps the stamp it had before the key existed
    stamp = json.dumps(settings, sort_keys=True, default=str)
    marker = work / "study.json"
    if work.exists() and marker.is_file() and marker.read_text() != stamp:
        raise ConfigError(f"{work} holds an interrupted run of another configuration; remove it to start afresh")
    work.mkdir(parents=True, exist_ok=True)
    atomic_write_text(marker, stamp)
    batch = len(cfg.initial) > 1
    folders = [(spec, work / slug(spec) if batch else work) for spec in cfg.initial]
    if batch and cfg.verify.solver == "openfoam":
        rows = _run_batch_verified(ctx, folders, progress)
    else:
        rows = [optimise_airfoil(ctx, spec, folder, progress=progress) for spec, folder in folders]
    if batch:
        atomic_write_text(work / "summary.json", json.dumps({"study": cfg.name, "rows": rows}, indent=2) + "\n")
        atomic_write_text(work / "summary.md", _batch_markdown(cfg, rows))
        plot_batch(rows, work / "batch.png", title=cfg.name)
    if final.exists():
        shutil.rmtree(final)
    work.rename(final)
    return final
