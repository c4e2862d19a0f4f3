"""Run a study, stage by stage: load its parts (:mod:`~aero_opt.study.context`), optimise
(:mod:`~aero_opt.study.optimise`), verify with CFD (:mod:`~aero_opt.study.verify`), report
(:mod:`~aero_opt.study.report`); a verified batch pipelines them (:mod:`~aero_opt.study.batch`).

The work happens in ``OUT.partial`` and is renamed to ``OUT`` at the end, so ``OUT`` is either a
complete study or absent. Rerunning an interrupted study resumes: each airfoil's encoding, the
optimiser's resume state (saved every 25 iterations), each optimised airfoil still waiting for its CFD
(``optimized.json``) and each finished CFD run are kept in ``OUT.partial``; with ``verify.add_runs`` each
airfoil's optimisation and CFD runs are kept in the run store too, so a resume on another machine verifies
the same designs.
"""

from __future__ import annotations

import json
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write_text
from aero_opt.study import optimise, verify
from aero_opt.study.batch import run_batch_verified
from aero_opt.study.context import StudyContext, prepare, slug
from aero_opt.study.report import batch_markdown, finish_airfoil
from aero_opt.study.schema import StudyConfig, settings_stamp


def optimise_airfoil(ctx: StudyContext, spec: str, folder: Path, progress: bool = True) -> dict:
    """One optimisation from ``spec`` into ``folder``, verified with CFD when the study asks; returns its
    summary row. A batch study pipelines these steps instead (:func:`~aero_opt.study.batch.run_batch_verified`)."""
    done = folder / "summary.json"
    if done.is_file():
        return json.loads(done.read_text())
    stage = optimise.optimise_design(ctx, spec, folder, progress)
    runs = None
    if ctx.cfg.verify.solver == "openfoam":
        # The two runs are independent subprocesses: with 2 workers they run side by side.
        with ThreadPoolExecutor(max(1, min(2, ctx.cfg.verify.workers))) as pool:
            runs = tuple(f.result() for f in verify.submit_verify(pool, ctx, folder, spec, bars=progress))
            others = verify.verify_on_templates(pool, ctx, folder, spec, bars=progress) if ctx.cfg.verify.templates else {}
        return finish_airfoil(ctx, folder, stage, runs, others)
    return finish_airfoil(ctx, folder, stage, runs)


def report_so_far(cfg: StudyConfig) -> Path:
    """Write the table of a batch study's airfoils finished so far (``summary.md``, ``summary.json`` and
    ``batch.png`` in ``OUT.partial``, heading ``k of n airfoils finished``) without running any more of it;
    returns that folder. A rerun of the study resumes it and replaces these files with the whole batch's."""
    work = Path(cfg.out).with_name(Path(cfg.out).name + ".partial")
    if len(cfg.initial) < 2:
        raise ConfigError(f"{cfg.source}: initial: one airfoil; a table of the airfoils finished so far needs a batch")
    if not (work / "study.json").is_file():
        raise ConfigError(f"{work}: no interrupted run of this study to report on")
    if (work / "study.json").read_text() != settings_stamp(cfg):
        raise ConfigError(f"{work} holds an interrupted run of another configuration")
    done = [work / slug(spec) / "summary.json" for spec in cfg.initial]
    rows = [json.loads(f.read_text()) for f in done if f.is_file()]
    if not rows:
        raise ConfigError(f"{work}: no airfoil of the batch has finished yet")
    write_batch_report(cfg, work, rows)
    return work


def write_batch_report(cfg: StudyConfig, work: Path, rows: list[dict]) -> None:
    """A batch's ``summary.json``, ``summary.md`` and ``batch.png`` in ``work``; ``rows`` may be the airfoils
    finished so far (the files then say how many of the batch's)."""
    from aero_opt.study.plots import plot_batch

    record, title = {"study": cfg.name, "rows": rows}, cfg.name
    if len(rows) < len(cfg.initial):
        record = {"study": cfg.name, "finished": len(rows), "airfoils": len(cfg.initial), "rows": rows}
        title = f"{cfg.name}: {len(rows)} of {len(cfg.initial)} airfoils finished"
    atomic_write_text(work / "summary.json", json.dumps(record, indent=2) + "\n")
    atomic_write_text(work / "summary.md", batch_markdown(cfg, rows, total=len(cfg.initial)))
    plot_batch(rows, work / "batch.png", title=title)


def run_study(cfg: StudyConfig, force: bool = False, progress: bool = True) -> Path:
    """Run every initial airfoil of the study; returns the output folder."""
    final = Path(cfg.out)
    work = final.with_name(final.name + ".partial")
    if final.exists() and not force:
        raise ConfigError(f"{final} already exists; remove it or pass --force to overwrite it")
    ctx = prepare(cfg)
    if cfg.verify.store and cfg.verify.add_runs:
        from aero_opt.cfd.store import SampleStore

        # Created (or checked) here, before any worker: a worker that found the file already made by another
        # one, but not yet its table, would fail to read it.
        with SampleStore(cfg.verify.store):
            pass
    stamp = settings_stamp(cfg)
    marker = work / "study.json"
    if work.exists() and marker.is_file() and marker.read_text() != stamp:
        raise ConfigError(f"{work} holds an interrupted run of another configuration; remove it to start afresh")
    work.mkdir(parents=True, exist_ok=True)
    atomic_write_text(marker, stamp)
    batch = len(cfg.initial) > 1
    folders = [(spec, work / slug(spec) if batch else work) for spec in cfg.initial]
    if batch and cfg.verify.solver == "openfoam":
        rows = run_batch_verified(ctx, folders, progress)
    else:
        rows = [optimise_airfoil(ctx, spec, folder, progress=progress) for spec, folder in folders]
    if batch:
        write_batch_report(cfg, work, rows)
    if final.exists():
        shutil.rmtree(final)
    work.rename(final)
    return final
