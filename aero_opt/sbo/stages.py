"""What both SBO strategies share: the loop's state file, its own copy of the dataset, sample names and the
design of experiments of round 0."""

from __future__ import annotations

import dataclasses
import json
import shutil
import sqlite3
from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write, atomic_write_text


class State:
    """``state.json``: the stages finished (each marked when it ends) and what they recorded."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.data = json.loads(path.read_text()) if path.is_file() else {"done": []}

    def done(self, stage: str) -> bool:
        return stage in self.data["done"]

    def mark(self, stage: str, **info) -> None:
        self.data["done"].append(stage)
        self.data.setdefault("info", {})[stage] = info
        self.save()

    def save(self) -> None:
        atomic_write_text(self.path, json.dumps(self.data, indent=2) + "\n")


def shape_name(spec: str, stage: str, index: int, z: np.ndarray) -> str:
    """``SPEC@STAGEINDEX-HASH``: the sample name of a decoded shape, with a hash of its latent code.

    The hash makes the name (and so the sample key) content-addressed: a base dataset that already
    holds another run's ``naca:0012@sbo1`` (merged from an earlier loop) does not pass that sample off
    as this round's, while the very same code is still recognised as done after a restart.
    """
    from aero_opt.cfd.store import latent_hash

    return f"{spec}@{stage}{index}-{latent_hash(z)}"


@dataclasses.dataclass
class LoopStart:
    """What every SBO strategy starts from: its output folder and state, its own dataset, the study, the
    surrogate trainer and the CFD runs' dataset settings."""

    out: Path
    state: State
    db: Path
    study: object  # StudyConfig
    trainer: object  # SurrogateTrainer
    dcfg: object  # DatasetConfig


def start_loop(cfg) -> LoopStart:
    """Create (or reopen) the loop's folder, state and dataset copy; load its study and trainer."""
    import torch

    from aero_opt.samples.build import DatasetConfig
    from aero_opt.study.schema import load_study
    from aero_opt.surrogate.training import build_trainer

    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    state = State(out / "state.json")
    db = prepare_dataset(cfg, out, state)
    study = load_study(cfg.study)
    if study.threads:
        torch.set_num_threads(study.threads)  # small graphs: one thread; more only oversubscribe next to CFD
    dcfg = DatasetConfig(db=str(db), template=study.template, model=study.model if study.model != "default" else "",
                         conditions={"mach": study.conditions.mach, "alpha": study.conditions.alpha},
                         controls=dict(cfg.controls), workers=cfg.workers)  # fmt: skip
    return LoopStart(out, state, db, study, build_trainer(cfg.trainer), dcfg)


def copy_db(src: Path, dst: Path) -> None:
    """A consistent copy of a live SQLite database (its WAL included)."""
    tmp = dst.with_suffix(".copying")
    tmp.unlink(missing_ok=True)
    with sqlite3.connect(f"file:{src}?mode=ro", uri=True) as a, sqlite3.connect(tmp) as b:
        a.backup(b)
    tmp.replace(dst)


def prepare_dataset(cfg, out: Path, state: State) -> Path:
    """The loop's own dataset ``out/dataset.sqlite``: a copy of the base (with its warm-start fields), made once."""
    db = out / "dataset.sqlite"
    if not state.done("copy-dataset"):
        copy_db(Path(cfg.dataset), db)
        warm = Path(cfg.dataset).with_suffix(".warmstart.npz")
        if warm.is_file():
            shutil.copyfile(warm, db.with_suffix(".warmstart.npz"))
        fields = Path(cfg.dataset).with_suffix(".fields")
        if fields.is_dir():  # converged fields of the base samples: warm starts for the new ones
            shutil.copytree(fields, db.with_suffix(".fields"), dirs_exist_ok=True)
        state.mark("copy-dataset")
    return db


def run_doe(cfg, study, dcfg, db: Path, warm: Path | None, progress: bool) -> dict[str, np.ndarray]:
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.cfd.store import SampleStore
    from aero_opt.samples.build import payloads, run_samples
    import torch

    from aero_opt.study.context import encode_initial, initial_design, prepare, slug
    from aero_opt.study.doe import feasible_bump_codes, feasible_perturbations

    ctx = prepare(dataclasses.replace(study, device="cpu"), surrogate=False)
    model = ctx.model
    latents: dict[str, np.ndarray] = {}
    surfaces: dict[str, np.ndarray] = {}
    for spec in cfg.initial:
        f = Path(cfg.out) / "doe" / f"{slug(spec)}{'' if cfg.doe == 'latent' else '-bumps'}.npz"
        z0 = encode_initial(ctx, spec, f.parent / slug(spec))
        design = initial_design(ctx, spec, z0, f.parent / slug(spec))
        if not f.is_file():
            if cfg.doe == "bumps":
                zs = feasible_bump_codes(model, load_airfoil(spec), z0, ctx.terms, cfg.doe_samples, cfg.doe_height,
                                         study.points, seed=study.seed, centres=cfg.doe_centres, progress=progress,
                                         surface_fn=design)  # fmt: skip
            else:
                zs = feasible_perturbations(design, z0, ctx.terms, cfg.doe_samples, cfg.doe_radius, seed=study.seed)
            f.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(f, lambda tmp, zs=zs: np.savez(open(tmp, "wb"), z=np.array(zs).reshape(len(zs), -1)))
        with np.load(f) as d:
            for i, z in enumerate(d["z"]):
                name = shape_name(spec, "doe" if cfg.doe == "latent" else "bump", i, z)
                latents[name] = z
                with torch.no_grad():
                    surfaces[name] = design(torch.as_tensor(z, dtype=torch.float32)).reshape(-1, 2).double().numpy()
    tasks = payloads(dcfg, [("sbo-doe", key) for key in latents], warm, db, latents=latents,
                     surfaces=surfaces if study.baseline == "outline" else None)  # fmt: skip
    with SampleStore(db) as store:
        run_samples(store, tasks, workers=cfg.workers, scheduler=cfg.scheduler, progress=progress, desc="SBO design of experiments")
    return latents
