"""Algorithm 1: train the GCNN on the CFD dataset, optimise from many airfoils, run OpenFOAM on the
optimised shapes, add them to the dataset, retrain, optimise again, for a configured number of rounds.

Everything is resumable after ``kill -9``: the loop's dataset is a copy of the base dataset in the
output folder (the base is never modified) and every CFD sample is committed as it ends; training
resumes from its ``latest.pt``; each optimisation result is saved when it ends; ``state.json``
records finished stages.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aero_opt.config_utils import is_number, read_yaml_mapping
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.sbo.stages import run_doe, shape_name, start_loop


STRATEGIES = ("global", "trust_region")


@dataclass(frozen=True)
class SBOConfig:
    """Attributes:
        study: A study YAML whose representation, conditions, objective, constraints and optimiser are used;
            its ``initial`` is replaced by ``initial`` here and its surrogate by each round's retrained one.
        dataset: The base CFD dataset (copied into ``out``, never modified).
        surrogate_config: The trainer's config file; ``epochs`` overrides its epochs for every round.
        trainer: The registered :class:`~aero_opt.surrogate.training.SurrogateTrainer` that retrains the
            surrogate each round (``gcnn``); its checkpoints load into the surrogate it names.
        rounds: Optimise-simulate-retrain rounds.
        initial: Airfoil specs to optimise from in every round.
        workers / scheduler: CFD executor (local processes, or a dask.distributed scheduler address).
            ``workers`` is also how many members of an ensemble surrogate config train at once.
        controls: Solver-control overrides for the new CFD runs (e.g. ``{max_iter: 40000}``).
        doe_samples: Round 0, a local design of experiments: this many feasible variants of each initial
            airfoil are simulated before the first training.
        doe: ``latent`` (random latent perturbations of radius ``doe_radius``) or ``bumps`` (the outline
            thickened by one or two random Hicks-Henne bumps up to ``doe_height`` chords, centred in
            ``doe_centres`` (x/c), then encoded).
        strategy: ``global`` (Algorithm 1: retrain, optimise each initial airfoil freely, simulate the
            optima) or ``trust_region`` (:mod:`aero_opt.sbo.trust_loop`: one initial airfoil, the surrogate
            fine-tuned each round and optimised within a region around the incumbent that grows or shrinks
            with how well it predicted).
        trust_region: The region's settings (:class:`~aero_opt.sbo.trust_region.TrustRegionSpec`).
        start: (trust_region) A design vector (``.npy``: another loop's ``incumbent_z.npy``, a latent code or a
            design vector of the study's design space) that round 0 simulates after the initial airfoil (a
            stored run of the same surface is not repeated). One that violates the study's geometric
            constraints is first projected onto them (penalty descent, as the design of experiments' shapes);
            it becomes the first incumbent when its CFD Cd is lower. The reduction is still measured from the
            initial airfoil.
        surrogate_init: (trust_region) The weights round 1 fine-tunes (``.pt``, e.g. another loop's last
            ``surrogate.pt``), instead of the surrogate config's ``init``.
        warm_start: (trust_region) When the dataset has no template solution (``DATASET.warmstart.npz``),
            compute it first: every run then starts from the converged fields of the nearest stored sample
            (in a trust region: the incumbent's neighbourhood) or from it, whichever surface is nearer.
    """

    name: str
    study: str
    dataset: str
    surrogate_config: str
    out: str
    initial: tuple[str, ...]
    trainer: str = "gcnn"
    rounds: int = 2
    epochs: int = 0
    workers: int = 1
    scheduler: str | None = None
    controls: dict = dataclasses.field(default_factory=dict)
    doe_samples: int = 0
    doe_radius: float = 0.1
    doe: str = "latent"
    doe_height: float = 0.02
    doe_centres: tuple[float, float] = (0.2, 0.95)
    strategy: str = "global"
    trust_region: object = None
    start: str | None = None
    surrogate_init: str | None = None
    warm_start: bool = True
    source: str = "sbo"


def load_sbo(path: str | Path) -> SBOConfig:
    raw = read_yaml_mapping(path)
    w = f"{path}: "
    fields = {f.name for f in dataclasses.fields(SBOConfig)} - {"source"}
    unknown = sorted(set(raw) - fields)
    if unknown:
        raise ConfigError(f"{w}unknown key(s) {unknown}; expected some of {sorted(fields)}")
    for key in ("name", "study", "dataset", "surrogate_config", "out", "initial"):
        if key not in raw:
            raise ConfigError(f"{w}missing required key '{key}'")
    for key in ("study", "dataset", "surrogate_config"):
        if not isinstance(raw[key], str) or not Path(raw[key]).is_file():
            raise ConfigError(f"{w}{key}: {raw[key]!r}: no such file")
    init = raw["initial"]
    if isinstance(init, str):
        init = [init]
    if not isinstance(init, list) or not init or not all(isinstance(s, str) for s in init):
        raise ConfigError(f"{w}initial: expected a list of airfoil specs (got {init!r})")
    for key, low in (("rounds", 1), ("epochs", 0), ("workers", 1), ("doe_samples", 0)):
        v = raw.get(key, {"rounds": 2, "epochs": 0, "workers": 1, "doe_samples": 0}[key])
        if not isinstance(v, int) or isinstance(v, bool) or v < low:
            raise ConfigError(f"{w}{key}: expected an integer >= {low} (got {v!r})")
    controls = raw.get("controls", {}) or {}
    if not isinstance(controls, dict):
        raise ConfigError(f"{w}controls: expected a mapping of solver controls (got {controls!r})")
    radius = raw.get("doe_radius", 0.1)
    if not is_number(radius) or not radius > 0:
        raise ConfigError(f"{w}doe_radius: expected a positive number (got {radius!r})")
    from aero_opt.airfoils.perturb import check_bumps
    from aero_opt.study.doe import DOE_KINDS

    doe = raw.get("doe", "latent")
    if doe not in DOE_KINDS:
        raise ConfigError(f"{w}doe: unknown design of experiments {doe!r}; choose one of: {', '.join(DOE_KINDS)}")
    height, centres = check_bumps(raw.get("doe_height", 0.02), raw.get("doe_centres", [0.2, 0.95]), f"{w}doe_height",
                                  f"{w}doe_centres")  # fmt: skip
    sched = raw.get("scheduler")
    if sched is not None and not isinstance(sched, str):
        raise ConfigError(f"{w}scheduler: expected a scheduler address such as tcp://host:8786 (got {sched!r})")
    from aero_opt.sbo.trust_region import TrustRegionSpec
    from aero_opt.study.schema import load_study
    from aero_opt.surrogate.training import build_trainer

    strategy = raw.get("strategy", "global")
    if strategy not in STRATEGIES:
        raise ConfigError(f"{w}strategy: unknown strategy {strategy!r}; choose one of: {', '.join(STRATEGIES)}")
    if strategy == "global" and "trust_region" in raw:
        raise ConfigError(f"{w}trust_region: only used with strategy: trust_region")
    region = TrustRegionSpec.from_mapping(raw.get("trust_region"), f"{w}trust_region")
    if strategy == "trust_region" and len(init) != 1:
        raise ConfigError(f"{w}initial: strategy trust_region follows one incumbent; give one airfoil (got {len(init)})")
    start = {}
    for key, ext in (("start", ".npy"), ("surrogate_init", ".pt")):
        v = raw.get(key)
        if v is None:
            continue
        if strategy != "trust_region":
            raise ConfigError(f"{w}{key}: only used with strategy: trust_region")
        if not isinstance(v, str) or not v.endswith(ext) or not Path(v).is_file():
            raise ConfigError(f"{w}{key}: expected an existing {ext} file (got {v!r})")
        start[key] = v
    warm_start = raw.get("warm_start", True)
    if not isinstance(warm_start, bool):
        raise ConfigError(f"{w}warm_start: expected true or false (got {warm_start!r})")
    trainer = raw.get("trainer", "gcnn")
    if not isinstance(trainer, str):
        raise ConfigError(f"{w}trainer: expected the name of a surrogate trainer such as gcnn (got {trainer!r})")
    try:
        recipe = build_trainer(trainer)
    except ConfigError as exc:
        raise ConfigError(f"{w}trainer: {exc}") from None
    recipe.check_config(raw["surrogate_config"])
    study = load_study(raw["study"])
    _check_dataset_template(raw["dataset"], study.template, f"{w}dataset")
    return SBOConfig(trainer=trainer, name=str(raw["name"]), study=raw["study"], dataset=raw["dataset"],
                     surrogate_config=raw["surrogate_config"], out=str(raw["out"]), initial=tuple(init),
                     rounds=raw.get("rounds", 2), epochs=raw.get("epochs", 0), workers=raw.get("workers", 1),
                     scheduler=sched, controls=dict(controls), doe_samples=raw.get("doe_samples", 0),
                     doe_radius=float(radius), doe=doe, doe_height=height,
                     doe_centres=centres, strategy=strategy, trust_region=region, **start,
                     warm_start=warm_start, source=str(path))  # fmt: skip


def _check_dataset_template(path: str, template: str, where: str) -> None:
    """The loop adds runs on the study's template to the base dataset and trains on the union: a dataset
    of other templates' runs (another referee's Cd) is an error, an empty one is not."""
    from aero_opt.cfd.store import SampleStore

    with SampleStore(path, readonly=True) as store:
        templates = store.templates()
    other = [t for t in templates if t != template]
    if other:
        raise ConfigError(f"{where}: {path!r} holds runs on template(s) {', '.join(other)} but the study runs on "
                          f"'{template}'; use a dataset of '{template}' runs (aero-opt cfd-dataset with template: {template})")  # fmt: skip


def run_sbo(cfg: SBOConfig, progress: bool = True) -> str:
    """Run (or resume) the loop; returns the per-round table as markdown (also ``OUT/rounds.md``)."""
    import torch

    from aero_opt.cfd.store import SampleStore
    from aero_opt.samples.build import payloads, run_samples
    from aero_opt.study.context import prepare, slug
    from aero_opt.study.schema import VerifySpec

    if cfg.strategy == "trust_region":
        from aero_opt.sbo.trust_loop import run_trust_region

        return run_trust_region(cfg, progress=progress)
    ls = start_loop(cfg)
    out, state, db, study, trainer, dcfg = ls.out, ls.state, ls.db, ls.study, ls.trainer, ls.dcfg
    rows = state.data.get("rows", [])
    warm = db.with_suffix(".warmstart.npz")
    if cfg.doe_samples and not state.done("doe"):
        run_doe(cfg, study, dcfg, db, warm if warm.is_file() else None, progress)
        state.mark("doe")
    for k in range(1, cfg.rounds + 1):
        rdir = out / f"round-{k}"
        model_path = rdir / "surrogate" / "model.pt"
        if not state.done(f"train-{k}"):
            # every sample of the loop's dataset (a shipped config's max_samples pins the shipped checkpoint, not a
            # round's); an ensemble's members side by side
            trainer.train(cfg.surrogate_config, rdir / "surrogate", data=db, epochs=cfg.epochs, progress=progress,
                          jobs=cfg.workers, max_samples=0)  # fmt: skip
            state.mark(f"train-{k}")
        scfg = dataclasses.replace(study, initial=tuple(cfg.initial), surrogate=trainer.surrogate,
                                   surrogate_options={"checkpoint": str(model_path)}, verify=VerifySpec(),
                                   out=str(rdir / "optimised"))  # fmt: skip
        ctx = prepare(scfg)
        latents: dict[str, np.ndarray] = {}
        surfaces: dict[str, np.ndarray] = {}
        predicted: dict[str, float] = {}
        for spec in cfg.initial:
            f = rdir / "optimised" / f"{slug(spec)}.npz"
            from aero_opt.study.context import encode_initial, initial_design

            z0 = encode_initial(ctx, spec, rdir / "optimised" / slug(spec))
            design = initial_design(ctx, spec, z0, rdir / "optimised" / slug(spec))
            if not f.is_file():
                from aero_opt.optimize import DesignProblem, minimize

                f.parent.mkdir(parents=True, exist_ok=True)
                prob = DesignProblem(design, ctx.surrogate, ctx.conditions, z0, scfg.objective, ctx.terms,
                                     scfg.latent_weight)  # fmt: skip
                if scfg.starts is not None:  # the study's multi-start: its best feasible start goes to CFD
                    from aero_opt.study.optimise import multi_start

                    res = multi_start(ctx, prob, spec, z0, rdir / "optimised" / slug(spec), progress)[0]
                else:
                    res = minimize(prob, ctx.settings)
                atomic_write(f, lambda tmp, r=res: np.savez(open(tmp, "wb"), z=r.z, cd=r.cd, cl=r.cl,
                                                            cd0=r.history[0]["cd"]))  # fmt: skip
            with np.load(f) as d:
                name = shape_name(spec, "sbo", k, d["z"])
                latents[name] = d["z"]
                predicted[name] = float(d["cd"])
                with torch.no_grad():
                    surfaces[name] = design(torch.as_tensor(d["z"], dtype=torch.float32)).reshape(-1, 2).double().numpy()
        items = [(f"sbo-round-{k}", key) for key in latents]
        tasks = payloads(dcfg, items, warm if warm.is_file() else None, db, latents=latents,
                         surfaces=surfaces if scfg.baseline == "outline" else None)  # fmt: skip
        with SampleStore(db) as store:
            run_samples(store, tasks, workers=cfg.workers, scheduler=cfg.scheduler, progress=progress,
                        desc=f"SBO round {k} CFD")  # fmt: skip
            # this loop's shapes only: the base dataset may hold another loop's samples of the same source
            new = {s.spec: s for s in store.samples(status=None, source=f"sbo-round-{k}") if s.spec in latents}
        ok = [s for s in new.values() if s.status == "converged"]
        errs = [abs(predicted[s.spec] - s.cd) for s in ok]
        best = min(ok, key=lambda s: s.cd) if ok else None
        row = {"round": k, "optimised": len(latents), "cfd_converged": len(ok), "cfd_failed": len(new) - len(ok),
               "cd_mae_counts": 1e4 * float(np.mean(errs)) if errs else None,
               "best_cfd_cd": best.cd if best else None, "best_spec": best.spec if best else None}  # fmt: skip
        if not state.done(f"round-{k}"):
            rows = [r for r in rows if r["round"] != k] + [row]
            state.data["rows"] = rows
            state.mark(f"round-{k}")
    table = ["| round | optimised | CFD converged | CFD failed | surrogate Cd error on new samples (counts) | best CFD Cd | airfoil |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        mae = f"{r['cd_mae_counts']:.1f}" if r["cd_mae_counts"] is not None else "-"
        best = f"{r['best_cfd_cd']:.5f}" if r["best_cfd_cd"] is not None else "-"
        table.append(f"| {r['round']} | {r['optimised']} | {r['cfd_converged']} | {r['cfd_failed']} | {mae} | {best} | {r['best_spec'] or '-'} |")
    text = f"# SBO: {cfg.name}\n\n" + "\n".join(table) + "\n"
    atomic_write_text(out / "rounds.md", text)
    atomic_write_text(out / "rounds.json", json.dumps(rows, indent=2) + "\n")
    return text
