"""The optimisation stage: encode the initial airfoil, run the study's optimiser (or its multi-start) with a
resume state saved every ``STATE_EVERY`` iterations, and write every output that needs no CFD."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import torch
from tqdm.auto import tqdm

from aero_opt.checkpoint import load_checkpoint
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.mesh.loops import protrusion
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.study.context import StudyContext, design_mesh, encode_initial, initial_design, selig
from aero_opt.study.schema import settings_stamp

STATE_EVERY = 25
REGION_WEIGHT = 1e6  # penalty weight of starts.region (the trust-region loop's default, TrustRegionSpec.weight)


def write_history(history: list[dict], path: Path) -> None:
    keys = list(history[0]) if history else ["iteration"]

    def write(tmp: Path) -> None:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(history)

    atomic_write(path, write)


def design_name(ctx: StudyContext, spec: str) -> str:
    """What names an airfoil's optimisation in the run store: the study's settings (its ``.partial`` stamp),
    the representation's weights and the surrogate's trained state, hashed, and the airfoil."""
    import hashlib

    h = hashlib.sha1(settings_stamp(ctx.cfg).encode())
    h.update(hashlib.sha1(Path(ctx.cfg.model_path()).read_bytes()).digest())
    h.update(str(ctx.surrogate.checkpoint_id()).encode())
    return f"{h.hexdigest()[:16]}:{spec}"


def kept_design(ctx: StudyContext, name: str) -> dict | None:
    """The optimisation record kept under ``name`` in the study's run store (``verify.store`` with
    ``add_runs``), or ``None``."""
    v = ctx.cfg.verify
    if not (v.store and v.add_runs and Path(v.store).is_file()):
        return None
    from aero_opt.cfd.store import SampleStore

    with SampleStore(v.store) as store:
        return store.design(name)


def keep_design(ctx: StudyContext, name: str, record: dict) -> None:
    """Keep an airfoil's optimisation in the study's run store, which is committed with the study's runs,
    so that a resume elsewhere verifies the same design instead of optimising again (float32 Adam is not
    bit-reproducible across machines)."""
    v = ctx.cfg.verify
    if v.store and v.add_runs:
        from aero_opt.cfd.store import SampleStore

        with SampleStore(v.store) as store:
            store.put_design(name, record)


def optimise_design(ctx: StudyContext, spec: str, folder: Path, progress: bool) -> dict:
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
    design = initial_design(ctx, spec, z0, folder)
    problem = DesignProblem(design, ctx.surrogate, ctx.conditions, z0.to(ctx.model.device),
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

    start_rows, winner, histories = None, "initial", {}
    name = design_name(ctx, spec)
    record_kept = kept_design(ctx, name)
    try:
        if record_kept is not None:  # optimised before, perhaps on another machine: verify that very design
            result, winner = OptimizationResult.from_record(record_kept["result"]), record_kept["winner"]
            start_rows, histories = record_kept["starts"], record_kept["histories"]
        elif cfg.starts is not None:
            result, winner, start_rows, histories = multi_start(ctx, problem, spec, z0, folder, progress)
        else:
            result = minimize(problem, ctx.settings, callback=callback, resume=state)
    finally:
        bar.close()
    if record_kept is None:
        keep_design(ctx, name, {"result": result.to_record(), "winner": winner, "starts": start_rows,
                                "histories": histories})  # fmt: skip
    z_opt = torch.as_tensor(result.z, dtype=torch.float32)
    with torch.no_grad():
        s0 = problem.surface(problem.z0).cpu().double().numpy()
        s1 = problem.surface(z_opt.to(ctx.model.device)).cpu().double().numpy()
    dense = dense_outline(spec)
    repaired = repaired_surface(ctx, s1, dense)
    repair_move = float(np.linalg.norm(repaired - s1, axis=1).max())
    s1 = repaired
    with torch.no_grad():
        p0 = ctx.surrogate.predict(torch.as_tensor(s0), ctx.conditions)
        p1 = ctx.surrogate.predict(torch.as_tensor(s1), ctx.conditions)
    if repair_move:
        result = _with_constraints_on(result, problem, s1, p1, ctx.settings.feasibility_tol)
    np.save(folder / "latent_optimized.npy", result.z)
    for which, surf in (("initial", s0), ("optimized", s1)):  # the designs' surfaces: what the CFD runs mesh
        atomic_write(folder / f"surface_{which}.npy", lambda tmp, surf=surf: np.save(open(tmp, "wb"), surf))
    write_dat(folder / "initial.dat", f"{spec} ({'on its outline' if cfg.baseline == 'outline' else 'encoded'})", selig(s0))
    write_dat(folder / "optimized.dat", f"{spec} optimised ({cfg.name})", selig(s1))
    write_history(result.history, folder / "history.csv")
    mesh1 = design_mesh(ctx, s1, z_opt)
    export_all(mesh1, folder / "mesh")
    plot_mesh(mesh1, folder / "mesh_zoom.png", zoom=(-0.05, 0.35, -0.14, 0.14),
              title=f"{spec} optimised: mesh near the leading edge")  # fmt: skip
    title = f"{cfg.name}: {spec}" + ("" if winner == "initial" else f" (best start: {winner})")
    plot_shape_evolution(result.snapshots, s0, s1, folder / "shapes.png", title=title)
    kept = result.status == OptimizationStatus.EVALUATED
    plot_history(result.history, folder / "cd_history.png", others={n: h for n, h in histories.items() if n != winner},
                 label=f"Cd (surrogate), {winner}", title=f"{cfg.name}: {spec} ({'kept as it is' if kept else result.algorithm})")
    cp0, cp1 = p0.cp[0].detach().cpu().numpy(), p1.cp[0].detach().cpu().numpy()
    row = {"spec": spec, "status": result.status.value, "algorithm": result.algorithm, "iterations": result.iterations,
           "seconds": result.seconds, "cd_initial": float(p0.cd[0]), "cl_initial": float(p0.cl[0]),
           "cd_optimized": float(p1.cd[0]) if repair_move else result.cd,
           "cl_optimized": float(p1.cl[0]) if repair_move else result.cl, "feasible": result.feasible,
           "constraints": result.constraints, "message": result.message,
           "cd_cfd_initial": None, "cd_cfd_optimized": None, "cfd": {}}  # fmt: skip
    if start_rows is not None:
        from aero_opt.study.plots import plot_starts

        row["start"], row["starts"] = winner, start_rows
        plot_starts(start_rows, winner, folder / "starts.png",
                    title=f"{cfg.name}: {spec}\noptimised {cfg.objective} per start (red: best feasible; hatched: infeasible)")  # fmt: skip
    row["outline_protrusion"] = float(np.max(protrusion(dense, s1)))  # 0: the design contains the outline everywhere
    row["repair_max_move"] = repair_move  # how far a constraint's repair moved a vertex of the optimum (chords)
    row["surrogate_checkpoint"] = ctx.surrogate.checkpoint_id()
    row["bump_modes"] = cfg.bumps.record() if cfg.bumps is not None else None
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


def repaired_surface(ctx: StudyContext, surface: np.ndarray, outline: np.ndarray) -> np.ndarray:
    """The optimised ``surface`` ``(S, 2)`` after each constraint's repair (:meth:`Constraint.repair`, e.g.
    bounding's ``contain`` pushing it out to the dense ``outline`` ``(P, 2)``): what the CFD mesh is built on.
    Only where the mesh follows the surface (``baseline: outline``); otherwise ``surface`` as it is."""
    if ctx.cfg.baseline == "outline":
        for t in ctx.terms:
            surface = t.constraint.repair(surface, outline)
    return surface


def _with_constraints_on(result, problem, surface: np.ndarray, prediction, tol: float):
    """``result`` with its constraint report measured on ``surface`` ``(S, 2)`` (a repaired optimum)."""
    import dataclasses

    from aero_opt.constraint.base import ConstraintContext

    cctx = ConstraintContext(surface=torch.as_tensor(surface, dtype=torch.float64),
                             initial=problem.initial_surface.detach().cpu().to(torch.float64), prediction=prediction)  # fmt: skip
    report = {}
    with torch.no_grad():
        for t in problem.terms:
            mx = float(t.constraint.values(cctx).max())
            report[t.constraint.name] = {**result.constraints[t.constraint.name], "max_value": mx,
                                         "penalty": float(t.constraint.penalty(cctx)), "holds": mx <= tol}  # fmt: skip
    return dataclasses.replace(result, constraints=report)


def dense_outline(spec: str, n: int = 2000) -> np.ndarray:
    """``n`` points ``(n, 2)`` evenly along a spline through the outline of ``spec``: what the outline-protrusion
    check and a constraint's repair measure the design against (not only its vertices)."""
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.airfoils.spline import OutlineSpline

    sp = OutlineSpline(load_airfoil(spec))
    return sp.at_arc_length(np.linspace(0.0, sp.length, n))


def _in_region(ctx: StudyContext, problem, start: torch.Tensor):
    """``problem`` with one more constraint: every surface vertex within ``starts.region`` chords of the
    surface of ``start`` (a native inequality where the optimiser has them, else a penalty)."""
    from aero_opt.constraint.region import SurfaceTrustRegion
    from aero_opt.optimize import DesignProblem
    from aero_opt.optimize.problem import ConstraintTerm
    from aero_opt.optimize.settings import supports_native

    with torch.no_grad():
        centre = problem.surface(problem.start_vector(start)).detach()
    term = ConstraintTerm(SurfaceTrustRegion(centre, ctx.cfg.starts.region), weight=REGION_WEIGHT,
                          mode="native" if supports_native(ctx.settings.algorithm) else "penalty")  # fmt: skip
    return DesignProblem(problem.surface_fn, problem.surrogate, problem.conditions, problem.z0, problem.objective_name,
                         [*problem.terms, term], problem.latent_weight)  # fmt: skip


def multi_start(ctx: StudyContext, problem, spec: str, z0: torch.Tensor, folder: Path, progress: bool):
    """The study's optimiser from the initial code (unless ``starts.initial`` is false) and from every extra
    start (``starts`` in the YAML; the saved designs of ``starts: {from: FILE, region: 0}`` are evaluated as
    they are, not optimised).

    Returns ``(result, winner, rows, histories)``: the feasible result with the lowest objective whose CFD mesh
    passes the mesh checks (:func:`pick_start`), its start's name, one summary row per start and each start's
    optimiser history by name. Each
    finished start is kept in ``folder/starts/NAME.pt``, so a resumed run skips it.
    """
    from aero_opt.optimize import evaluate, minimize
    from aero_opt.study.starts import start_codes

    codes = [("initial", z0.detach().cpu().numpy())] if ctx.cfg.starts.initial else []
    codes += start_codes(ctx, spec, z0, folder, progress=progress, surface_fn=problem.surface_fn)
    keep = folder / "starts"
    keep.mkdir(exist_ok=True)
    results = []
    for name, z in tqdm(codes, desc=f"{ctx.settings.algorithm} {spec}: {len(codes)} starts", unit="start",
                        disable=not progress):  # fmt: skip
        path = keep / f"{name}.pt"
        start = torch.as_tensor(z, dtype=torch.float32).to(ctx.model.device)
        if path.is_file():
            r = load_checkpoint(path)
        else:
            region = ctx.cfg.starts.region if name.startswith("from") else None
            if region == 0:
                r = evaluate(problem, ctx.settings, start)
            else:
                r = minimize(_in_region(ctx, problem, start) if region else problem, ctx.settings, start=start)
            atomic_write(path, lambda tmp, r=r: torch.save(r, tmp))
        results.append((name, r))
    rows = [{"start": n, "objective": r.objective, "cd": r.cd, "cl": r.cl, "feasible": r.feasible,
             "max_violation": max((c["max_value"] for c in r.constraints.values()), default=0.0),
             "iterations": r.iterations, "seconds": r.seconds} for n, r in results]  # fmt: skip
    outline = dense_outline(spec)

    def mesh_ok(i: int) -> bool:  # the mesh the CFD run would get: on the repaired surface
        from aero_opt.mesh.quality import mesh_quality
        from aero_opt.study.context import design_mesh

        z = torch.as_tensor(results[i][1].z, dtype=torch.float32).to(ctx.model.device)
        with torch.no_grad():
            surface = problem.surface(z).cpu().double().numpy()
        return mesh_quality(design_mesh(ctx, repaired_surface(ctx, surface, outline), z)).ok

    i = pick_start(rows, mesh_ok)
    return results[i][1], rows[i]["start"], rows, {n: r.history for n, r in results}


def pick_start(rows: list[dict], mesh_ok) -> int:
    """The index of the winning start among ``rows`` (each with ``feasible``, ``objective``, ``max_violation``):
    the feasible one with the lowest objective whose CFD mesh passes the mesh checks (``mesh_ok(i)``, tried
    in the order of the objective, each result noted in the row as ``mesh_ok``), else the best feasible
    one, else the least violating one. An optimum whose mesh fails checkMesh cannot be verified, so a
    valid runner-up wins over it."""
    feasible = sorted((i for i, row in enumerate(rows) if row["feasible"]), key=lambda i: rows[i]["objective"])
    if not feasible:
        return min(range(len(rows)), key=lambda i: rows[i]["max_violation"])
    for i in feasible:
        rows[i]["mesh_ok"] = bool(mesh_ok(i))
        if rows[i]["mesh_ok"]:
            return i
    return feasible[0]
