"""Build the surrogate's CFD dataset: encode airfoils, decode their meshes, run OpenFOAM, store samples.

Every sample runs the real solver on a mesh decoded by the auto-decoder (paper Sec. IV.D):
airfoil spec -> seeded surface point cloud -> latent code (Eq. 3) -> decoded mesh with the AM
layer -> OpenFOAM -> surface pressure at the decoded surface vertices. Euler runs start from the
converged solution on the template (every decoded mesh shares its cell order), which is
computed once per dataset and kept beside the database.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import functools
import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from aero_opt.cfd.store import Sample, SampleStore
from aero_opt.config_utils import YamlConfig, dataclass_from_mapping
from aero_opt.errors import AeroOptError, CFDError, ConfigError
from aero_opt.io_utils import atomic_write


@dataclass(frozen=True)
class DatasetConfig(YamlConfig):
    """What to simulate and how (read from YAML by :meth:`from_yaml`).

    Attributes:
        naca_train: How many of the auto-decoder's NACA training profiles (paper split, seed 0).
        uiuc: How many UIUC airfoils, a seeded draw that leaves out the 50 UIUC test airfoils.
        uiuc_where: Outline limits the drawn UIUC airfoils meet, ``{max_thickness: T, max_camber: M}``
            (chords; either may be left out): the draw takes the first ``uiuc`` of the seeded order that
            meet them (:func:`aero_opt.airfoils.dataset.uiuc_where`), e.g. the thin, flat airfoils whose
            wave drag is low, where drag-minimised designs end.
        specs: Extra airfoil specs (``naca:XXXX``, ``uiuc:NAME``, a ``.dat`` path).
        bumps: Thickened variants, as a study's bump design of experiments makes them
            (:func:`aero_opt.airfoils.perturb.bump_variants`: one or two outward Hicks-Henne bumps each):
            ``{count: N, height: H, centres: [lo, hi], of: [spec, ...]}``, ``count`` variants of each airfoil
            in ``of`` (default: every airfoil the config names), bump heights up to ``height`` chords, centres in
            ``centres`` (x/c, default [0.2, 0.95]). A variant's spec is ``PARENT@bump-<hash of its bumps>``, so
            it falls in its parent's shape family (:func:`surrogates.gcnn.training.family`); it is encoded
            from its own outline like any airfoil. The draw is seeded by ``seed`` and the parent's spec.
        latents_from: Shapes of another store run again here (e.g. on another template, or with another
            stop rule): ``{db: PATH, source: NAME, spec: GLOB, status: [..]}`` (all but ``db`` optional)
            selects its samples with a latent code; each is decoded from that code and keeps its spec and
            source. They run in order of the stored Cd, lowest first (where designs end); a spec the config
            also names is an error.
        model: Auto-decoder: a shipped model's name or a checkpoint path ("" = the default). template: Template to decode on.
        points: Surface points per airfoil for the encoding.
        case / conditions / controls: The OpenFOAM case, its conditions and solver-control overrides.
        warm_start: Start each Euler run from the converged fields of the stored sample with the nearest
            surface (kept beside the database) or from the template's converged solution, whichever surface
            is nearer (``benchmarks/results/cfd_cost.md``, ``seq_*``).
    """

    db: str = "data/cfd-dataset.sqlite"
    naca_train: int = 0
    uiuc: int = 0
    uiuc_where: dict = field(default_factory=dict)
    specs: tuple[str, ...] = ()
    bumps: dict = field(default_factory=dict)
    latents_from: dict = field(default_factory=dict)
    model: str = ""
    template: str = "coarse"
    points: int = 200
    case: str = "euler"
    conditions: dict = field(default_factory=lambda: {"mach": 0.85, "alpha": 0.0})
    controls: dict = field(default_factory=dict)
    warm_start: bool = True
    workers: int = 1
    seed: int = 0

    @classmethod
    def from_dict(cls, raw: dict, source: str = "config") -> "DatasetConfig":
        for key in ("conditions", "controls", "uiuc_where", "bumps"):
            if key in raw and not isinstance(raw[key], dict):
                raise ConfigError(f"{source}: expected a mapping for {key} (got {raw[key]!r})")
        specs = raw.get("specs", [])
        if not isinstance(specs, list) or not all(isinstance(s, str) for s in specs):
            raise ConfigError(f"{source}: expected a list of airfoil specs for specs (got {specs!r})")
        cfg = dataclass_from_mapping(cls, {**raw, "specs": tuple(specs)}, source, allow_zero=("naca_train", "uiuc", "seed"))
        _check_latents_from(cfg.latents_from, source)
        _check_uiuc_where(cfg.uiuc_where, source)
        _check_bumps(cfg.bumps, source)
        if cfg.uiuc_where and not cfg.uiuc:
            raise ConfigError(f"{source}: uiuc_where limits the UIUC draw, but uiuc is 0; set uiuc (how many to draw)")
        if cfg.latents_from:
            named = {spec for group in cfg._named_groups() for _, spec in group} | set(cfg.bump_variants)
            both = sorted(named & {spec for _, spec, _ in cfg.stored_latents()})
            if both:
                raise ConfigError(f"{source}: latents_from selects {len(both)} spec(s) the config also names "
                                  f"({', '.join(both[:3])}{', ...' if len(both) > 3 else ''}); a spec is either "
                                  "encoded from its airfoil or decoded from a stored code: drop it from one")  # fmt: skip
        cfg.make_conditions()
        cfg.make_controls()
        return cfg

    def make_conditions(self):
        from aero_opt.cfd.conditions import make_conditions

        return make_conditions(self.case, **self.conditions)

    def sample_conditions(self) -> dict:
        """The flow conditions as samples record them and their keys name them (the configured keys, with
        their full values; without any, ``mach`` and ``alpha``)."""
        full = dataclasses.asdict(self.make_conditions())
        return {k: full[k] for k in self.conditions} or {k: full[k] for k in ("mach", "alpha") if k in full}

    def make_controls(self):
        from aero_opt.cfd.conditions import SolverControls

        base = dataclasses.asdict(self.make_conditions().default_controls())
        unknown = sorted(set(self.controls) - set(base))
        if unknown:
            raise ConfigError(f"unknown solver control(s) {unknown}; expected some of {sorted(base)}")
        return SolverControls(**{**base, **self.controls})

    def model_path(self) -> Path:
        """The auto-decoder: a shipped model's name or a path ("": the default model)."""
        from aero_opt.representation.registry import resolve_model

        return resolve_model(self.model or None, "model")

    def airfoils(self) -> list[tuple[str, str]]:
        """``(source, spec)`` of every airfoil, in a fixed order."""
        groups = [*self._named_groups(), [("bumps", spec) for spec in self.bump_variants],
                  [(src, spec) for src, spec, _ in self.stored_latents()]]  # fmt: skip
        # interleave the sources in proportion, so that a partly built dataset has some of each
        ranked = [((i + 0.5) / len(g), k, item) for k, g in enumerate(groups) for i, item in enumerate(g)]
        return [item for *_, item in sorted(ranked)]

    def _named_groups(self) -> list[list[tuple[str, str]]]:
        """``(source, spec)`` of the airfoils the config names (NACA training profiles, UIUC draw, specs)."""
        from aero_opt.airfoils.dataset import paper_split, uiuc_pool, uiuc_where

        groups: list[list[tuple[str, str]]] = []
        if self.naca_train:
            train, _ = paper_split(seed=0)
            groups.append([("naca-train", f"naca:{d}") for d in train[: self.naca_train]])
        if self.uiuc:
            order = list(np.random.default_rng(self.seed).permutation(uiuc_pool()))
            names = uiuc_where(order, self.uiuc, **self.uiuc_where) if self.uiuc_where else order[: self.uiuc]
            groups.append([("uiuc", f"uiuc:{n}") for n in names])
        groups.append([("extra", s) for s in self.specs])
        return groups

    @functools.cached_property
    def bump_variants(self) -> dict[str, np.ndarray]:
        """The ``bumps`` variants: outline ``(n, 2)`` by spec (``PARENT@bump-<hash>``), parents in order; drawn
        once per config (each draw loads every parent airfoil)."""
        if not self.bumps:
            return {}
        from aero_opt.airfoils.perturb import bump_variants
        from aero_opt.airfoils.spec import load_airfoil

        parents = self.bumps.get("of") or [spec for group in self._named_groups() for _, spec in group]
        out = {}
        for parent in parents:
            seed = int(hashlib.sha1(f"{self.seed}:{parent}".encode()).hexdigest()[:8], 16)
            for bumps, foil in bump_variants(load_airfoil(parent), int(self.bumps["count"]), float(self.bumps["height"]),
                                             seed=seed, centres=tuple(self.bumps.get("centres", (0.2, 0.95)))):  # fmt: skip
                tag = hashlib.sha1(json.dumps([[round(c, 6), round(h, 6)] for c, h in bumps]).encode()).hexdigest()[:10]
                out[f"{parent}@bump-{tag}"] = foil.coords
        return out

    def stored_latents(self) -> list[tuple[str, str, np.ndarray]]:
        """``(source, spec, latent (d,))`` of the samples ``latents_from`` selects, lowest stored Cd first (a spec
        stored under several conditions once, at its lowest Cd)."""
        if not self.latents_from:
            return []
        sel = self.latents_from
        statuses = set(sel.get("status") or ())
        with SampleStore(sel["db"], readonly=True) as store:
            rows = [s for s in store.samples(status=None, source=sel.get("source"))
                    if len(s.latent) and (not statuses or s.status in statuses)
                    and fnmatch.fnmatchcase(s.spec, sel.get("spec", "*"))]  # fmt: skip
        rows.sort(key=lambda s: (s.cd if s.cd is not None and np.isfinite(s.cd) else np.inf, s.key))
        first = {}
        for s in rows:
            first.setdefault(s.spec, s)
        return [(s.source, s.spec, np.asarray(s.latent, dtype=float)) for s in first.values()]


_LATENTS_FROM_KEYS = {"db": str, "source": str, "spec": str, "status": list}


def _check_latents_from(sel: dict, source: str) -> None:
    """One clear error for a malformed ``latents_from`` (its keys, their types, a store that exists)."""
    if not isinstance(sel, dict):
        raise ConfigError(f"{source}: expected a mapping for latents_from (got {sel!r})")
    if not sel:
        return
    unknown = sorted(set(sel) - set(_LATENTS_FROM_KEYS))
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {unknown} in latents_from; expected some of {sorted(_LATENTS_FROM_KEYS)}")
    if "db" not in sel:
        raise ConfigError(f"{source}: latents_from needs db (the SQLite store to take the shapes from)")
    for key, kind in _LATENTS_FROM_KEYS.items():
        if key in sel and not isinstance(sel[key], kind):
            raise ConfigError(f"{source}: expected a {kind.__name__} for latents_from.{key} (got {sel[key]!r})")
    if not Path(sel["db"]).is_file():
        raise ConfigError(f"{source}: latents_from.db '{sel['db']}' does not exist")


def _check_uiuc_where(limits: dict, source: str) -> None:
    """One clear error for malformed ``uiuc_where`` limits (known keys, numbers in (0, 1))."""
    from aero_opt.airfoils.dataset import UIUC_LIMITS

    unknown = sorted(set(limits) - set(UIUC_LIMITS))
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {unknown} in uiuc_where; expected some of {list(UIUC_LIMITS)}")
    for key, value in limits.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
            raise ConfigError(f"{source}: expected a number of chords in (0, 1) for uiuc_where.{key} (got {value!r})")


_BUMPS_KEYS = ("count", "height", "centres", "of")


def _check_bumps(sel: dict, source: str) -> None:
    """One clear error for a malformed ``bumps`` option (its keys, a positive count, the bump range, parents
    that load)."""
    from aero_opt.airfoils.perturb import check_bumps
    from aero_opt.airfoils.spec import load_airfoil

    if not sel:
        return
    unknown = sorted(set(sel) - set(_BUMPS_KEYS))
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {unknown} in bumps; expected some of {list(_BUMPS_KEYS)}")
    for key in ("count", "height"):
        if key not in sel:
            raise ConfigError(f"{source}: bumps needs {key} ({'variants per airfoil' if key == 'count' else 'the largest bump, chords'})")
    count = sel["count"]
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ConfigError(f"{source}: expected a positive integer for bumps.count (got {count!r})")
    check_bumps(sel["height"], sel.get("centres", [0.2, 0.95]), f"{source}: bumps.height", f"{source}: bumps.centres")
    of = sel.get("of", [])
    if not isinstance(of, list) or not all(isinstance(s, str) for s in of):
        raise ConfigError(f"{source}: expected a list of airfoil specs for bumps.of (got {of!r})")
    for spec in of:
        try:
            load_airfoil(spec)
        except AeroOptError as exc:
            raise ConfigError(f"{source}: bumps.of names '{spec}', which does not load ({exc})") from None


def sample_key(spec: str, conditions: dict) -> str:
    cond = ",".join(f"{k}={conditions[k]:g}" for k in sorted(conditions))
    return f"{spec}|{cond}"


_MODELS: dict[tuple[str, str], object] = {}


def _model(path: str, template: str):
    from aero_opt.representation import load_representation

    key = (path, template)
    if key not in _MODELS:
        _MODELS[key] = load_representation(path, template=template, device="cpu")
    return _MODELS[key]


def run_sample(payload: dict) -> str:
    """Encode (or take the given latent code), decode, run CFD; the :class:`Sample` as JSON. Never raises
    for airfoil or CFD failures: they become ``failed`` samples with the reason."""
    import torch

    from aero_opt.airfoils.airfoil import Airfoil
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.cfd.conditions import SolverControls, make_conditions
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.representation import EncodeSettings
    from aero_opt.representation.outline import surface_mesher

    torch.set_num_threads(1)
    sample = Sample(key=payload["key"], spec=payload["spec"], source=payload["source"], status="failed",
                    conditions=payload["conditions"], template=payload["template"])  # fmt: skip
    try:
        model = _model(payload["model"], payload["template"])
        if payload.get("surface") is not None:
            z = np.asarray(payload["latent"] if payload.get("latent") is not None else [], dtype=float)
            mesh = surface_mesher(model.template).mesh(np.asarray(payload["surface"], dtype=float),
                                                name=f"{payload['template']}-design")  # fmt: skip
        elif payload.get("latent") is not None:
            z = torch.tensor(payload["latent"], dtype=torch.float32)
            with torch.no_grad():
                v = model.decode(z, post="am")
            mesh = model.template.with_vertices(v.double().numpy(), name=f"{payload['template']}-decoded")
        else:
            outline = payload.get("outline")
            foil = load_airfoil(payload["spec"]) if outline is None else Airfoil(payload["spec"], np.asarray(outline, dtype=float))
            pts = random_points(foil, payload["points"], seed=payload["seed"])
            enc = model.encode(pts, EncodeSettings(init="nearest"))
            z, mesh = enc.z, enc.mesh
        sample.latent = np.asarray(z, dtype=float)
        sample.surface = mesh.vertices[mesh.surface]
        conditions = make_conditions(payload["case"], **payload["conditions"])
        controls = SolverControls(**payload["controls"])
        init, sample_from = _initial_fields(payload, sample.surface, model.template.vertices[model.template.surface])
        result = run_cfd(mesh, conditions, controls, keep_case="on_failure", initial_fields=init,
                         return_fields=bool(payload.get("fields_dir")))  # fmt: skip
        if result.status.value == "converged" and payload.get("fields_dir"):
            _save_fields(Path(payload["fields_dir"]), sample.key, result.cell_fields)
        if sample_from:
            result.reason += f"; started from {sample_from}"
        sample.status, sample.reason = result.status.value, result.reason
        sample.cd, sample.cl, sample.iterations = result.cd, result.cl, result.iterations
        sample.wall_time, sample.openfoam = result.wall_time, result.openfoam
        sample.cp, sample.p = np.asarray(result.cp), np.asarray(result.p_surface)
    except AeroOptError as exc:
        sample.reason = str(exc)
    return json.dumps(_sample_to_dict(sample))


def _field_file(folder: Path, key: str) -> Path:
    return folder / f"{hashlib.sha1(key.encode()).hexdigest()[:20]}.npz"


def _save_fields(folder: Path, key: str, fields: dict[str, np.ndarray]) -> None:
    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **{k: v.astype(np.float32) for k, v in fields.items()})

    atomic_write(_field_file(folder, key), write)


def surface_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Mean squared distance of corresponding vertices of two surfaces ``(S, 2)`` (same template), ``c^2``."""
    return float(np.mean(np.sum((np.asarray(a) - np.asarray(b)) ** 2, axis=1)))


def nearest_stored_fields(db: str | Path, folder: str | Path, template: str, conditions: dict,
                          surface: np.ndarray, exclude: set[str] | frozenset[str] = frozenset()) -> tuple[dict, str, float] | None:  # fmt: skip
    """The converged cell fields of the stored sample whose surface is nearest ``surface`` ``(S, 2)``.

    Candidates are the converged samples of the store ``db`` on ``template`` (so the same cells) at
    ``conditions`` whose fields are kept in ``folder``, less those whose spec is in ``exclude``. Returns the
    fields, the sample's spec and the distance (mean squared vertex distance, ``c^2``), or ``None``.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return None
    try:
        with SampleStore(db, readonly=True) as store:
            cands = [s for s in store.samples(status="converged") if s.template == template and s.spec not in exclude
                     and s.conditions == conditions and len(s.surface) == len(surface)
                     and _field_file(folder, s.key).is_file()]  # fmt: skip
    except ConfigError:
        return None
    if not cands:
        return None
    d = [surface_distance(c.surface, surface) for c in cands]
    best = int(np.argmin(d))
    with np.load(_field_file(folder, cands[best].key)) as f:
        return {k: f[k].astype(float) for k in f.files}, cands[best].spec, d[best]


def _initial_fields(payload: dict, surface: np.ndarray, template_surface: np.ndarray) -> tuple[dict | None, str]:
    """Warm start: the converged fields of the stored sample whose surface is nearest ``surface`` (same
    template, so the same cells) or the template's own solution (surface ``template_surface``), whichever
    is nearer; else none."""
    found = None
    if payload.get("fields_dir") and payload.get("db"):
        found = nearest_stored_fields(payload["db"], payload["fields_dir"], payload["template"],
                                      payload["conditions"], surface)  # fmt: skip
    if found is not None and not (payload.get("warm_start") and surface_distance(template_surface, surface) < found[2]):
        return found[0], found[1]
    if payload.get("warm_start"):
        with np.load(payload["warm_start"]) as f:
            return {k: f[k] for k in f.files}, ""
    return None, ""


def _sample_to_dict(s: Sample) -> dict:
    d = dataclasses.asdict(s)
    for k in ("surface", "cp", "p", "latent"):
        d[k] = np.asarray(d[k]).tolist()
    return d


def _sample_from_dict(d: dict) -> Sample:
    d = dict(d)
    d["surface"] = np.asarray(d["surface"], dtype=float).reshape(-1, 2)
    for k in ("cp", "p", "latent"):
        d[k] = np.asarray(d[k], dtype=float)
    return Sample(**d)


def warm_start_fields(cfg: DatasetConfig, path: Path, progress: bool = True) -> Path | None:
    """The template's converged solution at ``path`` (computed once); ``None`` without warm start."""
    if not cfg.warm_start or cfg.case != "euler":
        return None
    if path.is_file():
        return path
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.mesh.templates import build_template

    bar = tqdm(desc=f"warm start on template {cfg.template}", unit="it", disable=not progress)

    def show(it: int, cd: float) -> None:
        bar.update(it - bar.n)
        bar.set_postfix(cd=f"{cd:.5f}")

    try:
        # A start for every other run: settled for real (no limit-cycle stop, no projected Cd: its fields are
        # the start, not its Cd), with room to get there.
        controls = dataclasses.replace(cfg.make_controls(), cycle_after=0, trend_tol=0.0, max_iter=max(cfg.make_controls().max_iter, 100_000),
                                       wall_time=max(cfg.make_controls().wall_time, 4 * 3600.0))  # fmt: skip
        result = run_cfd(build_template(cfg.template), cfg.make_conditions(), controls, progress=show,
                         return_fields=True)  # fmt: skip
    finally:
        bar.close()
    if result.status.value != "converged":
        raise CFDError(f"the warm-start run on template '{cfg.template}' did not converge ({result.reason})")

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **result.cell_fields)

    atomic_write(path, write)
    return path


def build_dataset(cfg: DatasetConfig, db: str | Path | None = None, workers: int | None = None,
                  scheduler=None, limit: int | None = None, progress: bool = True,
                  retry_failed: bool = False) -> dict[str, int]:  # fmt: skip
    """Simulate every airfoil of ``cfg`` not yet in the database (and, with ``retry_failed``, solver
    crashes again); returns counts by outcome."""
    db = Path(db or cfg.db)
    items = cfg.airfoils()
    if limit is not None:
        items = items[:limit]
    if not items:
        raise ConfigError("the dataset config selects no airfoils (set naca_train, uiuc or specs)")
    cfg.model_path()  # a missing checkpoint is an error before any run
    latents = {spec: z for _, spec, z in cfg.stored_latents()} or None
    with SampleStore(db) as store:
        warm = warm_start_fields(cfg, db.with_suffix(".warmstart.npz"), progress=progress)
        tasks = payloads(cfg, items, warm, db, latents=latents, outlines=cfg.bump_variants or None)
        return run_samples(store, tasks, workers=workers or cfg.workers, scheduler=scheduler,
                           progress=progress, retry_failed=retry_failed)  # fmt: skip


def payloads(cfg: DatasetConfig, items: list[tuple[str, str]], warm: Path | None, db: Path | None = None,
             latents: dict[str, np.ndarray] | None = None, surfaces: dict[str, np.ndarray] | None = None,
             outlines: dict[str, np.ndarray] | None = None) -> list[tuple[str, dict]]:  # fmt: skip
    """One task per ``(source, spec)``: encoded from the airfoil (from ``outlines[spec]``, ``(n, 2)`` in Selig order,
    where given, else from the spec), or decoded from ``latents[spec]``, or (with ``surfaces[spec]``, ``(S, 2)``)
    the template moved to that design surface by the exact energy solve."""
    controls = dataclasses.asdict(cfg.make_controls())
    conditions = cfg.sample_conditions()
    out = []
    for source, spec in items:
        key = sample_key(spec, conditions)
        out.append((key, {"key": key, "spec": spec, "source": source, "model": str(cfg.model_path()),
                          "template": cfg.template, "points": cfg.points, "seed": cfg.seed, "case": cfg.case,
                          "conditions": conditions, "controls": controls,
                          "warm_start": str(warm) if warm else None, "db": str(db) if db else None,
                          "fields_dir": str(db.with_suffix(".fields")) if (db and warm) else None,
                          "latent": None if latents is None or spec not in latents else np.asarray(latents[spec]).tolist(),
                          "surface": None if surfaces is None else np.asarray(surfaces[spec]).tolist(),
                          "outline": None if not outlines or spec not in outlines else np.asarray(outlines[spec]).tolist()}))  # fmt: skip
    return out


# Failures of the run, not of the case: a solver crash, the wall-time limit (which a loaded machine can reach on
# a case that a free one finishes), or a mesh that failed checkMesh (the mesher reaches surfaces far from the
# template in steps now; retrying a truly bad surface costs a mesh and a checkMesh). All are run again
# (``--retry-failed``, ``verify.store``).
RETRYABLE_FAILURE = re.compile(r"^((rhoCentralFoam|simpleFoam) failed \(exit code|wall-time limit of |mesh fails checkMesh)")


def pending(store: SampleStore, tasks: list[tuple[str, dict]], retry_failed: bool = False) -> list[tuple[str, dict]]:
    """The tasks without a sample in ``store``; with ``retry_failed`` also those whose solver crashed, ran
    out of wall time or whose mesh failed checkMesh (:data:`RETRYABLE_FAILURE`).

    A crash can be transient (before the runner replaced controlDict atomically, a settled run could
    read it half-written), the wall time depends on the load, and the mesher improves. Unreadable airfoils
    and iteration caps are not retried.
    """
    done = store.keys()
    if retry_failed:
        done -= {s.key for s in store.samples(status="failed") if RETRYABLE_FAILURE.match(s.reason or "")}
    return [t for t in tasks if t[0] not in done]


def run_samples(store: SampleStore, tasks: list[tuple[str, dict]], workers: int = 1, scheduler=None,
                progress: bool = True, desc: str = "CFD dataset", retry_failed: bool = False) -> dict[str, int]:  # fmt: skip
    """Run the tasks not yet in ``store`` (see :func:`pending`), committing each sample as it ends; counts by outcome."""
    from aero_opt.cfd.executor import execute

    todo = pending(store, tasks, retry_failed)
    counts = {"converged": 0, "max_iter": 0, "failed": 0, "skipped": len(tasks) - len(todo)}
    bar = tqdm(total=len(todo), desc=desc, unit="case", disable=not progress)

    def on_done(key: str, text: str) -> None:
        s = _sample_from_dict(json.loads(text))
        store.put(s)
        counts[s.status] = counts.get(s.status, 0) + 1
        bar.update(1)
        bar.set_postfix(ok=counts["converged"], max_iter=counts["max_iter"], failed=counts["failed"])

    try:
        execute(todo, run_sample, on_done, workers=workers, scheduler=scheduler)
    finally:
        bar.close()
    return counts
