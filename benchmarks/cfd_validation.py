"""OpenFOAM validation: Euler (ADODG case 1) with mesh refinement, RANS vs NeuralFoil, parallel throughput.

Run: .venv/bin/python benchmarks/cfd_validation.py [--only euler|sequenced|decoded|rans|parallel] [--skip-tm-a]
Each finished run's result is kept in benchmarks/results/cfd_validation/KEY.json (the key names the mesh and
its cell count), so an interrupted or partial run resumes, also from a fresh clone; the final fields that the
grid sequencing maps onto the next mesh are kept in runs/bench-cfd-fields/ (a missing one reruns that mesh).

The refinement study runs twice: every mesh from uniform flow, and grid-sequenced (each mesh starts from
the previous, coarser mesh's converged solution mapped by aero_opt.cfd.mapping), which is how the
115k-cell ``tm-a`` is affordable on 2 cores.
Writes benchmarks/results/cfd_validation.{md,json}.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from aero_opt.airfoils import naca
from aero_opt.cfd.conditions import EulerConditions, RansConditions, SolverControls
from aero_opt.cfd.foam_files import latest_fields, read_force_coefficients, time_dirs
from aero_opt.cfd.mapping import map_cell_fields
from aero_opt.cfd.references import neuralfoil_polar
from aero_opt.cfd.result import CFDResult, CFDStatus
from aero_opt.cfd.runner import run_cfd
from aero_opt.io_utils import atomic_write_text
from aero_opt.mesh.templates import build_template
from md_table import general, table_lines  # benchmarks/md_table.py
from published import SU2_MEDIUM_CD as SU2_MEDIUM  # benchmarks/published.py

ROOT = Path(__file__).resolve().parents[1]
CD_REF_EULER = 0.047  # ADODG case 1, fine-mesh inviscid reference quoted in the project notes


CACHE = ROOT / "benchmarks" / "results" / "cfd_validation"


class RunCache:
    """Finished runs by key: ``CACHE/KEY.json`` (the result without its histories)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)

    def result(self, key: str) -> CFDResult | None:
        path = self.folder / f"{key}.json"
        return CFDResult.from_json(path.read_text()) if path.is_file() else None

    def put_result(self, key: str, r: CFDResult) -> None:
        r.case_dir = None
        atomic_write_text(self.folder / f"{key}.json", r.to_json() + "\n")


def cached(store: RunCache, key: str, fn) -> CFDResult:
    r = store.result(key)
    if r is None:
        print(f"running {key} ...", flush=True)
        r = fn()
        store.put_result(key, r)
    print(f"{key}: {r.status.value} Cd={r.cd:.5f} Cl={r.cl:.5f} it={r.iterations} {r.wall_time:.0f}s", flush=True)
    return r


def euler_rows(store: RunCache, skip_tm_a: bool) -> list[dict]:
    rows = []
    for name, n_proc in (("coarse", 1), ("default", 1), ("tm-a", 2)):
        if name == "tm-a" and skip_tm_a:
            continue
        mesh = build_template(name)
        ctl = SolverControls(**{**EulerConditions.default_controls().__dict__, "n_proc": n_proc, "wall_time": 5400.0})
        # The key carries the cell count: a template rebuilt differently (its farfield moved) is another run.
        # coarse from uniform flow is also the sequenced table's first run: one run serves both (the finer
        # sequenced runs start from mapped fields, so they are not this table's uniform-flow runs).
        key = f"euler-{name}-{mesh.n_cells}"
        if name == "coarse" and store.result(seq := f"seq-euler-{name}-{mesh.n_cells}") is not None:
            key = seq
        r = cached(store, key, lambda: run_cfd(mesh, EulerConditions(), ctl, keep_case="never"))
        rows.append({"mesh": name, "cells": mesh.n_cells, "n_proc": n_proc, "status": r.status.value,
                     "iterations": r.iterations, "wall_s": round(r.wall_time, 1), "Cd": r.cd, "Cl": r.cl,
                     "Cd_ref": CD_REF_EULER, "Cd_err_%": 100 * (r.cd - CD_REF_EULER) / CD_REF_EULER,
                     "stop": r.reason})  # fmt: skip
    return rows


FIELDS = ["U", "p", "T"]


def _segments(root: Path) -> list[Path]:
    return sorted(root.glob("segment-*"), key=lambda q: int(q.name.split("-")[1]))


def _written_progress(segments: list[Path]) -> tuple[int, float]:
    """Iterations and wall seconds up to each segment's last complete written solution, summed.

    A segment's wall time is derived from the files: from writing its case (``system/controlDict``)
    to writing that solution, so a segment killed with the session needs no bookkeeping of its own.
    """
    its, wall = 0, 0.0
    for seg in segments:
        for t, folder in reversed(time_dirs(seg)):
            if t > 0 and all((folder / n).is_file() for n in FIELDS):
                its += int(t)
                wall += folder.stat().st_mtime - (seg / "system" / "controlDict").stat().st_mtime
                break
    return its, wall


def with_window_stats(r: CFDResult, window: int) -> CFDResult:
    """Append Cd's mean and range over the last ``window`` iterations to ``r.reason`` (the stored
    result keeps no force history)."""
    cd = np.asarray(r.history.get("Cd", []), dtype=float)[-window:]
    if len(cd):
        r.reason = (f"{r.reason}: over the last {len(cd):,} iterations Cd has mean {cd.mean():.5f} "
                    f"and range {100 * np.ptp(cd) / abs(cd.mean()):.2f} % of it")  # fmt: skip
    return r


def segmented_run(mesh, ctl: SolverControls, key: str, init: dict | None) -> CFDResult:
    """``run_cfd`` that survives the end of a session: the case lives in runs/bench-cfd-cases/KEY/segment-N.

    A rerun after an interruption starts a new segment from the last solution the previous segment
    wrote (every ``write_interval`` iterations). The stop rule applies within a segment; the reported
    iterations and wall time add up all segments.
    """
    root = ROOT / "runs" / "bench-cfd-cases" / key
    root.mkdir(parents=True, exist_ok=True)
    segments = _segments(root)
    done_its, done_wall = _written_progress(segments)
    for seg in reversed(segments):  # the newest segment with a readable solution
        last = latest_fields(seg, FIELDS, mesh.n_cells)
        if last is not None:
            init = last[1]
            break
    if segments:
        print(f"{key}: resuming after {done_its} iterations in {len(segments)} segment(s)", flush=True)
    # ctl.max_iter caps the iterations of all segments together (at least one stop-rule window more).
    remaining = max(ctl.max_iter - done_its, ctl.window + 1)
    seg_ctl = SolverControls(**{**ctl.__dict__, "max_iter": remaining, "min_iter": min(ctl.min_iter, remaining)})
    r = run_cfd(mesh, EulerConditions(), seg_ctl, case_dir=root / f"segment-{len(segments)}", keep_case="on_failure",
                initial_fields=init, return_fields=True)  # fmt: skip
    r.iterations += done_its
    r.wall_time += done_wall
    if r.status is CFDStatus.MAX_ITER:
        with_window_stats(r, ctl.window)
    if segments:
        r.reason = f"{r.reason} ({len(segments) + 1} segments)"
    return r


def unfinished_runs(store: RunCache) -> str:
    """A line per segmented run that has started but has no result yet (it resumes when the command reruns)."""
    lines = []
    for root in sorted((ROOT / "runs" / "bench-cfd-cases").glob("*")):
        if store.result(root.name) is not None:
            continue
        segments = _segments(root)
        its, _ = _written_progress(segments[:-1])  # the last segment restarted from these
        hist = read_force_coefficients(segments[-1]) if segments and (segments[-1] / "postProcessing").exists() else {}
        cd = hist.get("Cd", [])
        its += len(cd)
        lines.append(f"- `{root.name}`: not converged yet; {its} iterations so far, Cd {cd[-1] if len(cd) else float('nan'):.5f} "
                     "at the last one (the run continues from its last written solution when the command is rerun).")  # fmt: skip
    return ("\nIn progress:\n\n" + "\n".join(lines) + "\n") if lines else ""


def sequenced_rows(store: RunCache, skip_tm_a: bool) -> list[dict]:
    """coarse from uniform flow, then default and tm-a each from the previous mesh's mapped solution."""
    fields_dir = ROOT / "runs" / "bench-cfd-fields"
    fields_dir.mkdir(parents=True, exist_ok=True)
    rows, prev_mesh, prev_fields, prev_name = [], None, None, None
    names = ("coarse", "default") if skip_tm_a else ("coarse", "default", "tm-a")
    for i, name in enumerate(names):
        mesh = build_template(name)
        key = f"seq-euler-{name}-{mesh.n_cells}"
        npz = fields_dir / f"{key}.npz"
        init = map_cell_fields(prev_mesh, prev_fields, mesh) if prev_fields is not None else None
        base = EulerConditions.default_controls().__dict__
        # 70,000 iterations in all: the default mesh's uniform-start run was capped at 60,000; tm-a
        # stopped settling (Cd range 5-7 % over every 9,000-iteration window from 45,000 to 60,000).
        ctl = SolverControls(**{**base, "max_iter": 70_000, "wall_time": 4 * 3600.0})

        def run():
            r = segmented_run(mesh, ctl, key, init)
            if r.cell_fields:
                tmp = npz.with_suffix(".tmp.npz")
                np.savez(tmp, **r.cell_fields)
                tmp.replace(npz)
            return r

        prior = store.result(key)
        following = names[i + 1] if i + 1 < len(names) else None
        needs_fields = following is not None and store.result(f"seq-euler-{following}-{build_template(following).n_cells}") is None
        if needs_fields and not npz.exists() and prior is not None and prior.ok:
            store.put_result(key, run())  # a cached result without its saved fields: the next mesh needs them
        r = cached(store, key, run)
        rows.append({"mesh": name, "cells": mesh.n_cells, "start": f"mapped from {prev_name}" if prev_name else "uniform",
                     "status": r.status.value, "iterations": r.iterations, "wall_s": round(r.wall_time, 1),
                     "Cd": r.cd, "Cl": r.cl, "Cd_ref": CD_REF_EULER,
                     "Cd_err_%": 100 * (r.cd - CD_REF_EULER) / CD_REF_EULER, "stop": r.reason})  # fmt: skip
        prev_mesh, prev_name = mesh, name
        if npz.exists():
            prev_fields = dict(np.load(npz))
        elif needs_fields:
            break  # the run failed: nothing to map onto the next mesh
        else:
            prev_fields = None  # the next mesh's result is cached: it needs no start
    return rows


DECODED = ("naca:0012", "uiuc:clarky", "uiuc:rae2822", "naca:4412")


def decoded_rows(store: RunCache) -> list[dict]:
    """Euler from uniform flow on ``coarse`` meshes of airfoils as studies build them: the template's surface
    on the airfoil's own outline, interior by the exact energy solve (``outline``, the default); and, for
    NACA 0012, the paper's latent-only mesh (the shipped auto-decoder encodes 200 random surface points,
    AM layer). Same controls and stop rule as the template row (the sequenced table's coarse run)."""
    import torch

    from aero_opt.airfoils import load_airfoil
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.representation import EncodeSettings, load_representation
    from aero_opt.representation.outline import SurfaceMesher, surface_on_outline

    torch.set_num_threads(1)
    model = load_representation(ROOT / "aero_opt/representation/weights/default.pt", template="coarse", device="cpu")
    ctl = EulerConditions.default_controls()
    template = model.template
    rows = []
    variants = [("template", None), *((spec, "outline") for spec in DECODED), ("naca:0012", "latent")]
    for spec, how in variants:
        if spec == "template":
            mesh, key = template, f"seq-euler-coarse-{template.n_cells}"
            label = "coarse template (NACA 0012)"
        elif how == "outline":
            mesh = SurfaceMesher(template).mesh(surface_on_outline(load_airfoil(spec), template), name=spec)
            key, label = f"outline-euler-{spec}-{template.n_cells}", f"{spec}, on its outline"
        else:
            enc = model.encode(random_points(load_airfoil(spec), 200, seed=0), EncodeSettings(init="nearest"))
            mesh = enc.mesh
            key, label = f"latent-euler-{spec}-{template.n_cells}", f"{spec}, latent-only (AM layer)"
        if spec == "template" and store.result(key) is None:
            key = f"decoded-euler-template-{template.n_cells}"
        run = lambda: with_window_stats(run_cfd(mesh, EulerConditions(), ctl, keep_case="never"), ctl.window)  # noqa: E731
        r = cached(store, key, run)
        rows.append({"mesh": label, "status": r.status.value, "iterations": r.iterations, "wall_s": round(r.wall_time, 1),
                     "Cd": r.cd, "Cl": r.cl, "stop": r.reason})  # fmt: skip
    return rows


SUBCRITICAL_MACH = (0.5, 0.7)  # below NACA 0012's critical Mach at alpha 0 (about 0.73): no shock, exact Cd 0


def subcritical_rows(store: RunCache) -> list[dict]:
    """NACA 0012 at alpha 0 below its critical Mach on ``coarse``, from uniform flow, shipped controls.

    Subcritical inviscid flow has no drag (d'Alembert), so the Cd these runs give is the numerical drag of
    the scheme and mesh alone: the entropy the flux and limiter create at the leading edge, which at
    Mach 0.85 adds to the wave drag. The controls are the CFD dataset's (``aero_opt/samples/configs/default.yaml``:
    drift and trend tests, a limit cycle stopped from 40,000 iterations with its mean and band) with a 0.1-count
    floor instead of 1 count, which would let a Cd of a few counts settle on noise."""
    from aero_opt.samples.build import DatasetConfig

    mesh = build_template("coarse")
    dataset = DatasetConfig.from_yaml(ROOT / "aero_opt" / "samples" / "configs" / "default.yaml")
    ctl = dataclasses.replace(dataset.make_controls(), cd_abs_tol=1e-5)
    rows = []
    for mach in SUBCRITICAL_MACH:
        key = f"subcritical-euler-coarse-{mesh.n_cells}-m{mach:g}"
        run = lambda: with_window_stats(run_cfd(mesh, EulerConditions(mach=mach), ctl, keep_case="never"), ctl.window)  # noqa: E731
        r = cached(store, key, run)
        rows.append({"mesh": "coarse", "Mach": mach, "status": r.status.value, "iterations": r.iterations,
                     "wall_s": round(r.wall_time, 1), "Cd": r.cd, "Cd_counts": 1e4 * r.cd, "band_counts": 1e4 * r.cd_band, "Cl": r.cl,
                     "stop": r.reason})  # fmt: skip
    return rows


def rans_rows(store: RunCache) -> list[dict]:
    mesh = build_template("default")
    ref = neuralfoil_polar(naca("0012", 201).coords, 1e5, [0.0, 4.0, 8.0])
    rows = []
    for alpha in (0.0, 4.0, 8.0):
        cond = RansConditions(alpha=alpha)
        r = cached(store, f"rans-default-a{alpha:g}", lambda: run_cfd(mesh, cond, keep_case="never"))
        nf = ref[alpha]
        rows.append({"alpha": alpha, "status": r.status.value, "iterations": r.iterations, "wall_s": round(r.wall_time, 1),
                     "Cd": r.cd, "Cl": r.cl, "Cd_neuralfoil": nf["cd"], "Cl_neuralfoil": nf["cl"],
                     "nf_confidence": nf["confidence"]})  # fmt: skip
    return rows


def parallel_rows() -> list[dict]:
    """Wall time of one run on 2 processes against two serial runs side by side, with the 1-minute load
    average before each (above about 0.5, other jobs shared the cores and the comparison is not clean)."""
    mesh = build_template("coarse")
    iters = 4000
    base = dict(max_iter=iters, min_iter=iters, window=10, cd_tol=1e-12)
    load_par = os.getloadavg()[0]
    t0 = time.perf_counter()
    run_cfd(mesh, EulerConditions(), SolverControls(**base, n_proc=2), keep_case="never")
    t_par = time.perf_counter() - t0
    load_side = os.getloadavg()[0]
    t0 = time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda _: run_cfd(mesh, EulerConditions(), SolverControls(**base), keep_case="never"), range(2)))
    t_side = time.perf_counter() - t0
    return [{"mode": "1 run, mpirun -np 2", "runs": 1, "wall_s": round(t_par, 1), "s_per_run": round(t_par, 1),
             "load_before": round(load_par, 2)},
            {"mode": "2 serial runs side by side", "runs": 2, "wall_s": round(t_side, 1), "s_per_run": round(t_side / 2, 1),
             "load_before": round(load_side, 2)}]  # fmt: skip


def table(rows: list[dict]) -> str:
    if not rows:
        return "(not run)\n"
    return "\n".join(table_lines(rows, fmt=general(5))) + "\n"


def offset_section(data: dict) -> str:
    """Why NACA 0012's Euler Cd sits above SU2's: mesh refinement (this file's rows), the farfield distance
    (``farfield.json``) and the flux scheme and limiter (``schemes.json``), each measured by its benchmark."""
    res = ROOT / "benchmarks" / "results"
    seq = {r["mesh"]: r for r in data.get("sequenced", [])}
    lines = ["\n### Where the offset to SU2 comes from\n",
             f"SU2 gives {SU2_MEDIUM} on its medium grid (other codes about 0.047). Each cause is measured on its own:\n"]
    if "coarse" in seq and "default" in seq:
        c, d = seq["coarse"]["Cd"], seq["default"]["Cd"]
        lines.append(f"- Mesh: `coarse` {c:.5f} ({100 * (c / SU2_MEDIUM - 1):+.1f} %) and `default` (2.8 times the cells, 260 wall vertices against 160) {d:.5f} "
                     f"({100 * (d / SU2_MEDIUM - 1):+.1f} %), grid-sequenced rows above: refinement moves Cd by "
                     f"{100 * (d / c - 1):+.2f} %: the offset does not shrink with this refinement.")  # fmt: skip
    left, left_counts = None, 0.0  # the "Left:" line and its counts, once the farfield and both meshes are measured
    sch = res / "schemes.json"
    if sch.is_file():
        s = json.loads(sch.read_text())
        base = s["rows"][0]
        lines.append(f"- Numerics (`benchmarks/results/schemes.md`, `coarse`): the shipped Kurganov flux with the vanLeer "
                     f"limiter gives {base['Cd_mean_last_9k']:.5f} with a total-pressure loss of "
                     f"{base['p0_loss_upstream_%']:.2f} % in the wall cells ahead of the shock (none in exact Euler flow); "
                     + "; ".join(f"{r['variant']} {r['Cd_mean_last_9k']:.5f} ({r['vs_shipped_%']:+.2f} %, loss "
                                 f"{r['p0_loss_upstream_%']:.2f} %)" for r in s["rows"][1:]) + ".")  # fmt: skip
        far = s.get("farfield")
        if far:
            lines.append(f"- Farfield (`benchmarks/results/farfield.md`): Cd = Cd_inf + a / R through the {far['radii'][0]:g} c and "
                         f"{far['radii'][1]:g} c meshes gives {1e4 * far['share_of_100c']:.1f} counts still owed to the "
                         f"100 c farfield ({100 * far['share_of_100c'] / SU2_MEDIUM:.1f} % of SU2's value).")  # fmt: skip
        if far and "coarse" in seq and "default" in seq:
            rest = [100 * ((x - far["share_of_100c"]) / SU2_MEDIUM - 1) for x in (seq["coarse"]["Cd"], seq["default"]["Cd"])]
            more = all(r["vs_shipped_%"] >= 0 for r in s["rows"][1:])
            left_counts = 1e4 * (seq["coarse"]["Cd"] - far["share_of_100c"] - SU2_MEDIUM)
            left = (f"- Left: without the farfield's share, {rest[0]:+.1f} % on `coarse` ({left_counts:.1f} counts) and "
                    f"{rest[1]:+.1f} % on `default`, which neither this refinement nor the flux and limiter choices remove"
                    + (" (every other pair gives more drag, not less)" if more else ""))  # fmt: skip
    else:
        lines.append("- Numerics: `benchmarks/schemes.py` has not been run (no `schemes.json`).")
    sub = [r for r in data.get("subcritical", []) if r["status"] in ("converged", "oscillating")]
    if sub:
        lines.append("- Numerical drag (the subcritical rows above, exact inviscid Cd 0): "
                     + ", ".join(f"{r['Cd_counts']:.1f} counts at Mach {r['Mach']:g}" for r in sub)
                     + " on `coarse`: the drag this scheme creates on this mesh with no shock at all.")  # fmt: skip
    if left and sub:
        lo, hi = min(r["Cd_counts"] for r in sub), max(r["Cd_counts"] for r in sub)
        share = f"{100 * lo / left_counts:.0f}-{100 * hi / left_counts:.0f} %" if hi > lo else f"{100 * lo / left_counts:.0f} %"
        lines.append(left + f". The numerical drag measured without a shock ({lo:.1f}-{hi:.1f} counts) is {share} of it: "
                     + ("most of" if lo >= 0.5 * left_counts else "part of")
                     + " the offset that remains is this discretisation's own drag (the entropy the central flux and limiter "
                     "create at the leading edge), not the flow model. The refined mesh stays above the 3 % target for that "
                     "reason; a scheme or grid family with less numerical dissipation (SU2's) is what would close it.")  # fmt: skip
    elif left:
        lines.append(left + ": the rest of the gap lies outside the settings measured here (SU2's own scheme and grid "
                     "family are the next suspects), and the refined mesh stays above the 3 % target.")  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=("euler", "sequenced", "decoded", "subcritical", "rans", "parallel", "offset"),
                    help="rerun one section (the others come from cfd_validation.json); offset: no run, only the "
                         "section on the offset to SU2, from schemes.json and farfield.json")  # fmt: skip
    ap.add_argument("--skip-tm-a", action="store_true")
    args = ap.parse_args()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    previous = json.loads((out / "cfd_validation.json").read_text()) if (out / "cfd_validation.json").exists() else {}
    data = {k: previous.get(k, []) for k in ("euler", "sequenced", "decoded", "subcritical", "rans", "parallel")}
    store = RunCache(CACHE)
    # sequenced first: its coarse run from uniform flow is also the uniform table's and the decoded table's template row
    if args.only in (None, "sequenced"):
        data["sequenced"] = sequenced_rows(store, args.skip_tm_a)
    if args.only in (None, "decoded"):
        data["decoded"] = decoded_rows(store)
    if args.only in (None, "subcritical"):
        data["subcritical"] = subcritical_rows(store)
    if args.only in (None, "rans"):
        data["rans"] = rans_rows(store)
    if args.only in (None, "euler"):
        data["euler"] = euler_rows(store, args.skip_tm_a)
    in_progress = unfinished_runs(store)
    if args.only in (None, "parallel"):
        data["parallel"] = parallel_rows()
    machine = f"{platform.machine()}, 2 cores, OpenFOAM v1912 (Debian), Python {platform.python_version()}"
    data["machine"] = machine
    tm_a = " (`tm-a` left out: `--skip-tm-a`)" if args.skip_tm_a else ""
    md = (f"# OpenFOAM validation\n\nCommand: `.venv/bin/python benchmarks/cfd_validation.py {' '.join(sys.argv[1:])}`"
          f"{tm_a}; machine: {machine}.\n\n"
          "## Euler, NACA 0012, Mach 0.85, alpha 0 (ADODG case 1), rhoCentralFoam with local time stepping\n\n"
          "Stop rule: Cd range over the last 9,000 iterations below 1 % of its mean. Reference Cd 0.047 (fine meshes).\n\n"
          + table(data["euler"])
          + "\n### Grid-sequenced: each mesh starts from the previous mesh's converged solution, mapped\n\n"
          "Same stop rule; the start does not change the steady answer, only the iteration count.\n\n"
          + table(data["sequenced"])
          + "\nA run that did not settle gives, under `stop`, the mean and range of Cd over its last 9,000 "
          "iterations: its last-iteration Cd is one sample of that band.\n" + in_progress
          + "\n### Airfoil meshes: the same Euler case from uniform flow on `coarse` meshes of other airfoils\n\n"
          "`on its outline`: the template's surface placed on the airfoil's outline and the interior by the exact energy "
          "solve, as studies and the CFD dataset build meshes. `latent-only`: the paper's reconstruction (the shipped "
          "auto-decoder, trained on `default`, encodes 200 random surface points and decodes on `coarse`, AM layer). "
          "Same controls and stop rule as the template row.\n\n"
          + table(data["decoded"])
          + "\n### Numerical drag: NACA 0012 below its critical Mach, where exact inviscid drag is zero\n\n"
          "`coarse`, alpha 0, from uniform flow, the shipped scheme, the CFD dataset's stop rule with a 0.1-count floor: without a shock "
          "the measured Cd is the drag the discretisation itself creates.\n\n"
          + table(data["subcritical"])
          + offset_section(data)
          + "\n## RANS k-omega SST, NACA 0012, Re 1e5, simpleFoam on `default`, vs NeuralFoil (xxxlarge)\n\n"
          "OpenFOAM is fully turbulent; NeuralFoil is trained on XFoil (free transition, Ncrit 9), so laminar runs "
          "and separation bubbles at Re 1e5 explain part of the difference.\n\n"
          + table(data["rans"])
          + "\n## Parallel: coarse mesh, 4,000 Euler iterations\n\n" + table(data["parallel"]))  # fmt: skip
    (out / "cfd_validation.md").write_text(md)
    (out / "cfd_validation.json").write_text(json.dumps(data, indent=2) + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
