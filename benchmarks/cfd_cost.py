"""Cost and accuracy of the Euler runs: reference runs of 100,000 iterations on 20 stored shapes.

Run: .venv/bin/python benchmarks/cfd_cost.py [--shapes 20] [--iterations 100000] [--jobs 1] [--limit N] [--from-end]
     [--nearest]

The shapes are latent codes of the shipped GCNN's dataset (``data/cfd-dataset-r20.sqlite``): 15 that
converged there, spread over its Cd range and densest at low drag, and 5 that hit the
60,000-iteration cap. Each is decoded by the shipped auto-decoder on the ``coarse`` template
(farfield 100 c) and run a fixed number of iterations (no stop rule) from the template's own converged
solution, as the dataset builder starts its runs. NACA 0012 itself (the template) runs first from
uniform flow; its final fields are the others' start.

Every finished run is kept under benchmarks/results/cfd_cost/histories/ (Cd and Cl every 10 iterations, wall
clock against iteration, final Cd), so the benchmark resumes where it stopped and the stop rules can be
replayed on the histories (``benchmarks/stop_rules.py``). One core per run; ``--jobs`` runs that many at once.
Writes benchmarks/results/cfd_cost/references.{md,json}, and benchmarks/results/cfd_cost.{md,json}: the
former procedure against the shipped one on the same runs (``benchmarks/stop_rules.py`` replays both rules
on each reference run's history; both start from the same fields, so a run stopped at iteration N is the
reference run up to N).

``--nearest`` adds the dataset builder's start (grid sequencing by the nearest stored sample) as a third
procedure, run for real: each shape starts from the converged fields of the sample of the 100 c store
(``data/cfd-dataset.sqlite``, fields in ``data/cfd-dataset.fields/``) whose surface is nearest its own, the
shape itself (same spec) left out, or from NACA 0012's where that is nearer, and stops by the dataset's rule. The chosen start is kept beside the run
(benchmarks/results/cfd_cost/nearest/), so a rerun from a fresh clone starts where the kept run did.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import platform
import sqlite3
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)
OUT = ROOT / "benchmarks" / "results" / "cfd_cost"
RUNS = OUT / "histories"
DATA = ROOT / "data" / "cfd-dataset-r20.sqlite"
TEMPLATE = "coarse"
STORE = ROOT / "data" / "cfd-dataset.sqlite"  # the 100 c store whose converged fields start the --nearest runs
NEAREST = OUT / "nearest"
DATASET_CONFIG = ROOT / "aero_opt" / "samples" / "configs" / "default.yaml"  # its stop rule and conditions
STRIDE = 10  # history kept every STRIDE iterations


def pick_shapes(n: int, data: Path = DATA) -> list[dict]:
    """``n`` stored shapes: a fourth formerly capped, the rest converged ones spread over the Cd ranks, densest
    at low drag."""
    con = sqlite3.connect(f"file:{data}?mode=ro", uri=True)
    rows = con.execute("SELECT key, status, cd, latent FROM samples WHERE latent IS NOT NULL AND status IN "
                       "('converged', 'max_iter') ORDER BY key").fetchall()  # fmt: skip
    con.close()
    conv = sorted((r for r in rows if r[1] == "converged"), key=lambda r: r[2])
    capped = sorted((r for r in rows if r[1] == "max_iter"), key=lambda r: r[2])
    n_cap = min(len(capped), n // 4)
    n_conv = n - n_cap
    # Ranks denser at low drag, where designs go (rank ~ u^2 for evenly spaced u).
    take = [conv[i] for i in np.unique(np.round(np.linspace(0, 1, n_conv) ** 2 * (len(conv) - 1)).astype(int))]
    take += [capped[i] for i in np.unique(np.round(np.linspace(0, len(capped) - 1, n_cap)).astype(int))]
    return [{"key": r[0], "status_r20": r[1], "cd_r20": r[2], "latent": np.frombuffer(r[3], dtype=np.float64).tolist()}
            for r in take]  # fmt: skip


def run_order(shapes: list[dict]) -> list[dict]:
    """The order to run ``shapes`` in: the formerly capped ones interleaved with the others from the start,
    so that a benchmark stopped part-way holds both kinds."""
    capped = [s for s in shapes if s["status_r20"] == "max_iter"]
    rest = [s for s in shapes if s["status_r20"] != "max_iter"]
    out = []
    while capped or rest:
        out += rest[:1] + capped[:1]
        rest, capped = rest[1:], capped[1:]
    return out


def _path(name: str, folder: Path = RUNS) -> Path:
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return folder / f"{safe}.json.gz"


def read_gz(path: Path) -> dict | None:
    """A kept run (gzipped JSON), ``None`` when there is none."""
    if not path.is_file():
        return None
    with gzip.open(path, "rt") as fh:
        return json.load(fh)


def write_gz(path: Path, row: dict) -> None:
    """Keep ``row`` at ``path`` (gzipped JSON, written whole or not at all)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with gzip.open(tmp, "wt") as fh:
        json.dump(row, fh)
    tmp.replace(path)


def load_run(name: str, folder: Path = RUNS) -> dict | None:
    return read_gz(_path(name, folder))


def claim(name: str, folder: Path = RUNS) -> bool:
    """Take the run ``name`` for this process: ``False`` when another live process holds it (two benchmark
    processes side by side, one of them started with ``--from-end``, never run the same shape)."""
    path = _path(name, folder).with_suffix(".claim")
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(path.read_text() or 0)
                os.kill(pid, 0)
                return pid == os.getpid()
            except (ValueError, ProcessLookupError, FileNotFoundError):
                path.unlink(missing_ok=True)  # left by a process that is gone
                continue
            except PermissionError:
                return False
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
        return True
    return False


def release(name: str, folder: Path = RUNS) -> None:
    _path(name, folder).with_suffix(".claim").unlink(missing_ok=True)


def fields_path() -> Path:
    return RUNS / "naca0012-fields.npz"


def save_fields(path: Path, fields: dict) -> None:
    """Cell fields as float32 ``.npz``, written whole or not at all."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **{k: np.asarray(v, dtype=np.float32) for k, v in fields.items()})
    tmp.replace(path)


def load_fields(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as f:
        return {k: f[k].astype(float) for k in f.files}


def decoded_mesh(latent, template):
    """The shipped auto-decoder's mesh of ``latent`` ``(d,)`` on ``template`` (a name or a Mesh), AM layer."""
    import torch

    from aero_opt.representation import load_representation

    model = load_representation(None, template=template, device="cpu")
    with torch.no_grad():
        v = model.decode(torch.tensor(latent, dtype=torch.float32), post="am")
    return model.template.with_vertices(v.double().numpy(), name=f"{model.template.name}-decoded")


def clocked_run(mesh, controls, init, return_fields: bool = False):
    """``run_cfd`` (Euler, Mach 0.85, alpha 0) and its wall clock against iteration ``[(it, s), ...]``."""
    from aero_opt.cfd.conditions import EulerConditions
    from aero_opt.cfd.runner import run_cfd

    clock: list[tuple[int, float]] = []
    t0 = time.perf_counter()
    r = run_cfd(mesh, EulerConditions(), controls, keep_case="never", initial_fields=init, return_fields=return_fields,
                progress=lambda it, cd: clock.append((it, round(time.perf_counter() - t0, 2))))  # fmt: skip
    return r, clock


def kept_history(r) -> dict:
    """Cd and Cl of the run ``r`` every ``STRIDE`` iterations, as the replays read them."""
    cd = np.asarray(r.history.get("Cd", []), dtype=float)
    cl = np.asarray(r.history.get("Cl", []), dtype=float)
    return {"stride": STRIDE, "Cd": cd[STRIDE - 1 :: STRIDE].round(8).tolist(),
            "Cl": cl[STRIDE - 1 :: STRIDE].round(8).tolist()}  # fmt: skip


def run_reference(shape: dict | None, iterations: int) -> dict | None:
    """One fixed-length run (``shape`` None: the template NACA 0012 from uniform flow); ``None`` when another
    benchmark process is running that shape."""
    name = "naca0012-template" if shape is None else shape["key"]
    done = load_run(name)
    if done is not None:
        return done
    if not claim(name):
        return None
    try:
        return _run_reference(shape, name, iterations)
    finally:
        release(name)


def _run_reference(shape: dict | None, name: str, iterations: int) -> dict:
    import torch

    from aero_opt.cfd.conditions import SolverControls
    from aero_opt.mesh.templates import build_template

    torch.set_num_threads(1)
    if shape is None:
        mesh, init = build_template(TEMPLATE), None
    else:
        mesh, init = decoded_mesh(shape["latent"], TEMPLATE), load_fields(fields_path())
    ctl = SolverControls(max_iter=iterations, min_iter=iterations, window=1000, cd_tol=1e-12,
                         wall_time=6 * 3600.0, write_interval=iterations)  # fmt: skip
    r, clock = clocked_run(mesh, ctl, init, return_fields=shape is None)
    if shape is None:
        if r.status.value != "max_iter" or not r.cell_fields:
            raise SystemExit(f"the NACA 0012 reference run ended {r.status.value}: {r.reason}")
        save_fields(fields_path(), r.cell_fields)
    row = {"name": name, "template": TEMPLATE, "cells": mesh.n_cells, "iterations": r.iterations,
           "status": r.status.value, "reason": r.reason, "wall_s": round(r.wall_time, 1), "Cd_final": r.cd,
           "Cl_final": r.cl, **kept_history(r), "clock": clock,
           "start": "uniform flow" if shape is None else "NACA 0012 converged fields",
           **({} if shape is None else {k: shape[k] for k in ("key", "status_r20", "cd_r20", "latent")})}  # fmt: skip
    write_gz(_path(name), row)
    return row


def spec_of(name: str) -> str:
    """The airfoil spec a run's name holds (``naca:0012`` for the template)."""
    return "naca:0012" if name == "naca0012-template" else name.split("|")[0]


def nearest_start(name: str, surface: np.ndarray) -> tuple[dict, str, float]:
    """The start of the ``--nearest`` run ``name``, as the dataset builder chooses it: the converged fields
    of the nearest sample of the 100 c store (the shape's own spec left out) or the template's solution,
    whichever surface is nearer ``surface`` ``(S, 2)``. Kept beside the run once chosen. Returns the
    fields, the start's name and its RMS vertex distance from ``surface`` in chords."""
    from aero_opt.mesh.templates import build_template
    from aero_opt.samples.build import DatasetConfig, nearest_stored_fields, surface_distance

    kept = NEAREST / _path(name).name.replace(".json.gz", ".start.npz")
    if kept.is_file():
        with np.load(kept) as f:
            fields = {k: f[k].astype(float) for k in f.files if not k.startswith("_")}
            spec, dist = str(f["_spec"]), float(f["_distance"])
        return fields or load_fields(fields_path()), spec, dist  # the template's solution is not kept twice
    cfg = DatasetConfig.from_yaml(DATASET_CONFIG)
    found = nearest_stored_fields(STORE, STORE.with_suffix(".fields"), TEMPLATE, cfg.sample_conditions(), surface,
                                  exclude={spec_of(name)})  # fmt: skip
    template = build_template(TEMPLATE)
    d_template = surface_distance(template.vertices[template.surface], surface)
    if name != "naca0012-template" and (found is None or d_template < found[2]):
        found = (load_fields(fields_path()), "template NACA 0012", d_template)
    if found is None:
        raise SystemExit(f"{STORE}: no converged sample with kept fields to start {name} from; run "
                         "`aero-opt cfd-dataset aero_opt/samples/configs/default.yaml` first")  # fmt: skip
    fields, spec, d2 = found
    kept.parent.mkdir(parents=True, exist_ok=True)
    tmp = kept.with_suffix(".tmp.npz")
    keep = {} if spec == "template NACA 0012" else fields
    np.savez_compressed(tmp, **{k: np.asarray(v, dtype=np.float32) for k, v in keep.items()},
                        _spec=np.array(spec), _distance=np.array(np.sqrt(d2)))  # fmt: skip
    tmp.replace(kept)
    return fields, spec, float(np.sqrt(d2))


def run_nearest(shape: dict | None) -> dict | None:
    """The shape's run from the nearest stored sample's fields, stopped by the dataset's rule; ``None`` when
    another benchmark process is running it."""
    name = _name(shape)
    done = load_run(name, NEAREST)
    if done is not None:
        return done
    if not claim(name, NEAREST):
        return None
    try:
        return _run_nearest(shape, name)
    finally:
        release(name, NEAREST)


def _run_nearest(shape: dict | None, name: str) -> dict:
    import torch

    from aero_opt.mesh.templates import build_template
    from aero_opt.samples.build import DatasetConfig

    torch.set_num_threads(1)
    mesh = build_template(TEMPLATE) if shape is None else decoded_mesh(shape["latent"], TEMPLATE)
    init, spec, dist = nearest_start(name, mesh.vertices[mesh.surface])
    r, clock = clocked_run(mesh, DatasetConfig.from_yaml(DATASET_CONFIG).make_controls(), init)
    row = {"name": name, "template": TEMPLATE, "cells": mesh.n_cells, "iterations": r.iterations,
           "status": r.status.value, "reason": r.reason, "wall_s": round(r.wall_time, 1), "Cd": r.cd, "Cl": r.cl,
           "start": spec, "start_rms_c": dist, "history": kept_history(r), "clock": clock}  # fmt: skip
    write_gz(_path(name, NEAREST), row)
    return row


VERDICT = {"max_iter": "capped"}  # the runner's status as the replays name it


def tail_stats(row: dict, n: int = 9000) -> tuple[float, float]:
    """Mean Cd over the last ``n`` iterations and its band (range) in % of the mean."""
    cd = np.asarray(row["Cd"], dtype=float)[-n // row["stride"] :]
    mean = float(np.mean(cd))
    return mean, float(100 * np.ptp(cd) / max(abs(mean), 1e-9))


def write_report(rows: list[dict], args: list[str]) -> None:
    table = []
    for r in rows:
        mean, band = tail_stats(r)
        table.append({"shape": r["name"], "dataset_status": r.get("status_r20", "-"),
                      "Cd_r20": round(r["cd_r20"], 6) if r.get("cd_r20") is not None else "-",
                      "cells": r["cells"], "iterations": r["iterations"], "wall_s": r["wall_s"],
                      "Cd_mean_last_9k": round(mean, 6), "band_last_9k_%": round(band, 3),
                      "Cl_final": round(r["Cl_final"], 5)})  # fmt: skip
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "references.json").write_text(json.dumps(table, indent=2) + "\n")
    cols = list(table[0])
    cmd = " ".join(["benchmarks/cfd_cost.py", *args])
    lines = ["# Reference Euler runs on the `coarse` template (farfield 100 c)", "",
             f"Command: `.venv/bin/python {cmd}`; machine: {platform.machine()}, OpenFOAM v1912 (Debian), "
             f"Python {sys.version.split()[0]}.", "",
             "Fixed-length rhoCentralFoam runs (LTS, maxCo 0.2, one core each), Mach 0.85, alpha 0. `Cd_r20` is the "
             "shape's Cd in the 20 c dataset (`coarse-r20`), `dataset_status` how that run ended there. The reference "
             "Cd of a shape is the mean of its last 9,000 iterations; `band` is Cd's range over them.", "",
             *table_lines(table, cols)]  # fmt: skip
    (OUT / "references.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def _misses(table: list[dict], tag: str) -> str:
    """The runs of ``table`` outside the target under procedure ``tag``, with their error in counts."""
    out = [f"{row['shape']} ({1e4 * (row[f'{tag}_Cd'] - row['reference_Cd']):+.2f} count, {row[f'{tag}_err_%']:+.2f} %)"
           for row in table if not row[f"{tag}_within"]]  # fmt: skip
    return "; ".join(out) if out else "none"


def nearest_columns(ref_row: dict, near: dict, old_wall: float) -> dict:
    """The ``--nearest`` run ``near`` of the reference run ``ref_row`` as report columns: its start, cost,
    Cd, verdict, and its wall time at the reference run's pace (``seq_wall_at_ref_pace_s``: the reference
    run's clock at the same iteration, which cancels how loaded the machine was in either run)."""
    import stop_rules  # benchmarks/stop_rules.py

    ref = stop_rules.reference(ref_row)[0]
    clock = np.asarray(ref_row["clock"], dtype=float)
    paced = float(np.interp(near["iterations"], clock[:, 0], clock[:, 1]))
    return {"seq_start": near["start"], "seq_start_rms_c": f"{near['start_rms_c']:.1e}",
            "seq_iterations": near["iterations"], "seq_wall_s": near["wall_s"],
            "seq_wall_at_ref_pace_s": round(paced, 1), "seq_Cd": round(near["Cd"], 6),
            "seq_err_%": round(100 * (near["Cd"] - ref) / ref, 3),
            "seq_verdict": VERDICT.get(near["status"], near["status"]),
            "seq_within": stop_rules.within(near["Cd"], ref), "seq_paced_ratio": paced / old_wall}  # fmt: skip


def write_procedures(rows: list[dict], args: list[str], nearest: dict[str, dict] | None = None) -> dict:
    """The former stop rule against the shipped one, replayed on the reference runs ``rows``; with
    ``nearest`` (run name -> ``--nearest`` run), the nearest-sample start beside them."""
    import stop_rules  # benchmarks/stop_rules.py

    old, new = stop_rules.RULES[0], stop_rules.rule_named(stop_rules.SHIPPED)
    halves = stop_rules.split()
    table = []
    for r in rows:
        ref = stop_rules.reference(r)[0]
        spread = stop_rules.reference_spread(r)
        row = {"shape": r["name"].split("|")[0], "half": halves.get(r["name"], "-"),
               "dataset_status": r.get("status_r20", "-"), "reference_Cd": round(ref, 6),
               "ref_spread_count": round(1e4 * spread, 2), "ref_known": spread <= stop_rules.target(ref)}
        for tag, rule in (("old", old), ("new", new)):
            v = stop_rules.replay(r, rule)
            row.update({f"{tag}_iterations": v["iterations"], f"{tag}_wall_s": v["wall_s"],
                        f"{tag}_Cd": round(v["cd"], 6), f"{tag}_err_%": round(100 * (v["cd"] - ref) / ref, 3),
                        f"{tag}_verdict": v["verdict"], f"{tag}_within": stop_rules.within(v["cd"], ref)})  # fmt: skip
        if nearest and r["name"] in nearest:
            row.update(nearest_columns(r, nearest[r["name"]], row["old_wall_s"]))
        table.append(row)
    med = {t: float(np.median([row[f"{t}_wall_s"] for row in table])) for t in ("old", "new")}
    summary = {"runs": len(table), "old_rule": old.name, "new_rule": new.name,
               "median_wall_s_old": round(med["old"], 1), "median_wall_s_new": round(med["new"], 1),
               "median_wall_ratio": round(med["new"] / med["old"], 3),
               "median_per_run_wall_ratio": round(float(np.median([row["new_wall_s"] / row["old_wall_s"] for row in table])), 3),
               "median_iterations_old": int(np.median([row["old_iterations"] for row in table])),
               "median_iterations_new": int(np.median([row["new_iterations"] for row in table])),
               "within_target_old": sum(row["old_within"] for row in table),
               "within_target_new": sum(row["new_within"] for row in table),
               "capped_old": sum(row["old_verdict"] == "capped" for row in table),
               "capped_new": sum(row["new_verdict"] == "capped" for row in table),
               "reference_not_known": [row["shape"] for row in table if not row["ref_known"]]}  # fmt: skip
    seq = [row for row in table if "seq_iterations" in row]
    if seq:
        summary.update({"seq_runs": len(seq), "seq_of": len(table),
                        "median_wall_s_old_on_seq": round(float(np.median([row["old_wall_s"] for row in seq])), 1),
                        "median_wall_s_seq": round(float(np.median([row["seq_wall_s"] for row in seq])), 1),
                        "median_wall_s_seq_at_ref_pace": round(float(np.median([row["seq_wall_at_ref_pace_s"] for row in seq])), 1),
                        "median_iterations_seq": int(np.median([row["seq_iterations"] for row in seq])),
                        "median_per_run_paced_ratio_seq": round(float(np.median([row["seq_paced_ratio"] for row in seq])), 3),
                        "within_target_seq": sum(row["seq_within"] for row in seq),
                        "capped_seq": sum(row["seq_verdict"] == "capped" for row in seq)})  # fmt: skip
        summary["median_wall_ratio_seq"] = round(summary["median_wall_s_seq"] / summary["median_wall_s_old_on_seq"], 3)
        summary["median_wall_ratio_seq_at_ref_pace"] = round(summary["median_wall_s_seq_at_ref_pace"]
                                                             / summary["median_wall_s_old_on_seq"], 3)  # fmt: skip
    root = OUT.parent
    (root / "cfd_cost.json").write_text(json.dumps({"summary": summary, "runs": table}, indent=2) + "\n")
    cols = [c for c in (seq or table)[0] if not c.endswith(("_within", "_ratio")) and c != "ref_known"]
    unknown = summary["reference_not_known"]
    known = [row for row in table if row["ref_known"]]
    cmd = " ".join(["benchmarks/cfd_cost.py", *args])
    lines = ["# Cost and accuracy of an Euler run: the former procedure against the shipped one", "",
             f"Command: `.venv/bin/python {cmd}`; machine: {platform.machine()}, OpenFOAM v1912 (Debian), "
             f"Python {sys.version.split()[0]}.", "",
             f"{len(table)} shapes on `coarse` (farfield 100 c), Mach 0.85, alpha 0, each run once for 100,000 "
             "iterations from NACA 0012's converged fields (NACA 0012 itself from uniform flow; "
             "[references](cfd_cost/references.md)); both procedures "
             "are replayed on those runs (`benchmarks/stop_rules.py`: the runner's verdict every 100 iterations), so "
             "their iterations and wall times are those of the same run, one core each. The reference Cd is the mean "
             "of the run's last 9,000 iterations; the target is 0.5 % of it or 0.5 count.", "",
             f"- rules: {old.name}; shipped (the dataset's): {new.name}.",
             f"- median wall time per run: {summary['median_wall_s_old']} s former, {summary['median_wall_s_new']} s "
             f"shipped (ratio **{summary['median_wall_ratio']}**); median iterations {summary['median_iterations_old']} "
             f"and {summary['median_iterations_new']}; the median of each run's own ratio (both procedures timed on the "
             f"same run, so other jobs on the machine cancel): {summary['median_per_run_wall_ratio']}.",
             f"- within the target: {summary['within_target_old']}/{len(table)} former, "
             f"{summary['within_target_new']}/{len(table)} shipped; capped without a verdict: "
             f"{summary['capped_old']} former, {summary['capped_new']} shipped.",
             f"- outside the target with the shipped rule: {_misses(table, 'new')}.",
             f"- `ref_spread_count`: the range of the reference run's last four 9,000-iteration means (iterations "
             f"64,000-100,000), in counts. Where it exceeds the target the reference itself is not known to it and "
             f"the target cannot be judged: "
             + (", ".join(unknown) if unknown else "none")
             + f". On the other {len(known)} runs: within the target {sum(row['old_within'] for row in known)}/"
             f"{len(known)} former, {sum(row['new_within'] for row in known)}/{len(known)} shipped.",
             *(_seq_lines(summary, table) if seq else []), "",
             *table_lines(table, cols)]  # fmt: skip
    (root / "cfd_cost.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return summary


def _seq_lines(summary: dict, table: list[dict]) -> list[str]:
    """The report's lines on the ``--nearest`` procedure."""
    seq = [row for row in table if "seq_iterations" in row]
    known = [row for row in seq if row["ref_known"]]
    return [f"- **nearest-sample start** (`seq_*`, `--nearest`; run for real, {summary['seq_runs']} of "
            f"{summary['seq_of']} shapes), the dataset builder's start: each shape starts from the converged fields "
            "of the nearest sample of the 100 c store or from NACA 0012's, whichever surface is nearer (`seq_start`, "
            "RMS vertex distance `seq_start_rms_c`; the shape itself left out), and stops by the shipped rule "
            "(its verdict as it ran). Median wall time "
            f"{summary['median_wall_s_seq']} s against {summary['median_wall_s_old_on_seq']} s for the former "
            f"procedure on the same shapes (ratio **{summary['median_wall_ratio_seq']}**); at the reference runs' "
            f"pace (the reference's clock at the same iteration, which cancels the machine's load in either run) "
            f"{summary['median_wall_s_seq_at_ref_pace']} s (ratio **{summary['median_wall_ratio_seq_at_ref_pace']}**, "
            f"median of each run's own ratio {summary['median_per_run_paced_ratio_seq']}); median iterations "
            f"{summary['median_iterations_seq']}. Within the target {summary['within_target_seq']}/{len(seq)} "
            f"({sum(row['seq_within'] for row in known)}/{len(known)} where the reference is known); capped "
            f"without a verdict: {summary['capped_seq']}; outside the target: {_misses(seq, 'seq')}."]


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shapes", type=int, default=20)
    ap.add_argument("--iterations", type=int, default=100_000)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--limit", type=int, default=None, help="run at most this many missing shapes, then report")
    ap.add_argument("--from-end", action="store_true",
                    help="take the missing shapes from the end of the run order (a second process beside a first)")
    ap.add_argument("--nearest", action="store_true",
                    help="also run each shape from the nearest stored sample's fields with the dataset's rule")
    args = ap.parse_args(argv)
    rows = [run_reference(None, args.iterations)]
    if rows[0] is None:
        raise SystemExit("another benchmark process is running the NACA 0012 reference; start this one after it")
    print(f"NACA 0012 template: Cd {rows[0]['Cd_final']:.6f} after {rows[0]['iterations']} iterations", flush=True)
    shapes = pick_shapes(args.shapes)
    todo = [s for s in run_order(shapes) if load_run(s["key"]) is None]
    todo = (todo[::-1] if args.from_end else todo)[: args.limit]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for shape, row in zip(todo, pool.map(run_reference, todo, [args.iterations] * len(todo))):
            if row is None:
                print(f"{shape['key']}: run by another benchmark process, not here", flush=True)
                continue
            print(f"{row['name']}: Cd {row['Cd_final']:.6f} ({row['wall_s']} s)", flush=True)
    rows += [r for r in (load_run(s["key"]) for s in shapes) if r is not None]
    argl = ["--shapes", str(args.shapes), "--iterations", str(args.iterations)]
    nearest = None
    if args.nearest:
        argl.append("--nearest")
        todo = [s for s in [None, *run_order(shapes)] if load_run(_name(s), NEAREST) is None]
        todo = (todo[::-1] if args.from_end else todo)[: args.limit]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for shape, row in zip(todo, pool.map(run_nearest, todo)):
                if row is None:
                    print(f"{_name(shape)}: run by another benchmark process, not here", flush=True)
                    continue
                print(f"{row['name']} from {row['start']}: {row['status']} at {row['iterations']}, Cd {row['Cd']:.6f} "
                      f"({row['wall_s']} s)", flush=True)  # fmt: skip
        nearest = {r["name"]: r for r in (load_run(_name(s), NEAREST) for s in [None, *shapes]) if r is not None}
    write_report(rows, argl)
    write_procedures(rows, argl, nearest)


def _name(shape: dict | None) -> str:
    return "naca0012-template" if shape is None else shape["key"]


if __name__ == "__main__":
    main()
