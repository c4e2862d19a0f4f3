"""The study YAML schema: parsed into frozen, validated objects before any work starts.

Unknown keys are rejected, wrong types and unknown names are explained, and every path is
checked; the error names the file and the field (``study.yaml: optimizer.max_iter: expected
a positive integer (got -3)``).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from aero_opt.config_utils import is_number, read_yaml_mapping
from aero_opt.errors import ConfigError
from aero_opt.optimize.settings import OptimizerSettings
from aero_opt.surrogate.base import FlowConditions

DEFAULT = "default"  # the shipped checkpoint


@dataclass(frozen=True)
class ConstraintSpec:
    name: str
    weight: float = 1e3
    mode: str = "penalty"
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class VerifySpec:
    """``verify:``, the CFD check of the initial and optimised shapes.

    Attributes:
        solver: ``none`` or ``openfoam``.
        controls: Solver-control overrides (:class:`~aero_opt.cfd.conditions.SolverControls` fields).
        workers: CFD runs at once.
        store: A CFD sample store (``.sqlite``) whose runs of the same case are reused.
        add_runs: Also add each new run to ``store`` (by default it is only read).
        templates: Also run both shapes on these templates (independent meshes of the same outlines, e.g.
            the finer ``default``), each started from the study template's converged solution mapped onto
            it (grid sequencing). Single-airfoil studies.
    """

    solver: str = "none"
    controls: dict = field(default_factory=dict)
    workers: int = 2
    store: str | None = None
    add_runs: bool = False
    templates: tuple[str, ...] = ()

    @property
    def enabled(self) -> bool:
        return self.solver != "none"


def conditions_record(c: FlowConditions) -> dict:
    """The flow conditions as the CFD sample stores key them: ``{"mach": .., "alpha": ..}`` (+ ``reynolds``)."""
    return {"mach": c.mach, "alpha": c.alpha, **({"reynolds": c.reynolds} if c.reynolds is not None else {})}


@dataclass(frozen=True)
class StudyConfig:
    """A validated study, every section parsed into its typed object once. ``initial`` holds one or more
    airfoil specs (a batch study when more)."""

    name: str
    initial: tuple[str, ...]
    out: str
    points: int = 200
    model: str = DEFAULT
    template: str = "coarse"
    baseline: str = "outline"
    bumps: object = None  # aero_opt.representation.surface_modes.BumpModes or BumpStack, or None: the latent code alone
    symmetric: bool = False  # every design mirror-symmetric about the chord line (a symmetric initial airfoil)
    surrogate: str = "gcnn"
    surrogate_options: dict = field(default_factory=dict)
    conditions: FlowConditions = FlowConditions()
    objective: str = "cd"
    constraints: tuple[ConstraintSpec, ...] = ()
    optimizer: OptimizerSettings = OptimizerSettings()
    latent_weight: float = 0.0
    starts: object = None  # aero_opt.study.starts.StartsSpec, or None: one start (the encoded initial airfoil)
    verify: VerifySpec = VerifySpec()
    device: str = "auto"
    threads: int = 1
    seed: int = 0
    source: str = "study"

    # ------------------------------------------------------------------ build
    def model_path(self) -> Path:
        from aero_opt.representation.registry import resolve_model

        return resolve_model(self.model)

    def build_surrogate(self):
        from aero_opt.surrogate import build_surrogate

        return build_surrogate(self.surrogate, **self.surrogate_options)

    def build_terms(self):
        from aero_opt.constraint import build_constraint
        from aero_opt.optimize import ConstraintTerm

        return [ConstraintTerm(build_constraint(c.name, **c.params), weight=c.weight, mode=c.mode) for c in self.constraints]


_TOP = {"name", "initial", "out", "points", "representation", "surrogate", "conditions", "objective", "constraints",
        "optimizer", "latent_weight", "starts", "verify", "device", "threads", "seed"}  # fmt: skip


def _expect(cond: bool, where: str, what: str, got: Any) -> None:
    if not cond:
        raise ConfigError(f"{where}: expected {what} (got {got!r})")


def _mapping(raw: dict, key: str, where: str, allowed: set[str]) -> dict:
    v = raw.get(key, {}) or {}
    _expect(isinstance(v, dict), f"{where}{key}", "a mapping", v)
    unknown = sorted(set(v) - allowed)
    if unknown:
        raise ConfigError(f"{where}{key}: unknown key(s) {unknown}; expected some of {sorted(allowed)}")
    return v


def _parse_initial(raw: dict, w: str) -> tuple[str, tuple[str, ...], str, int]:
    from aero_opt.airfoils.spec import load_airfoil

    name = raw["name"]
    _expect(isinstance(name, str) and name.strip() != "", f"{w}name", "a non-empty string", name)
    initial = raw["initial"]
    if isinstance(initial, str):
        initial = [initial]
    _expect(isinstance(initial, list) and initial and all(isinstance(s, str) for s in initial), f"{w}initial",
            "an airfoil spec or a list of them (naca:0012, uiuc:NAME, a .dat path)", initial)  # fmt: skip
    for spec in initial:
        try:
            load_airfoil(spec)
        except Exception as exc:  # noqa: BLE001 - report any reader error as the study's
            raise ConfigError(f"{w}initial: {exc}") from None
    _expect(isinstance(raw["out"], str) and raw["out"], f"{w}out", "an output folder path", raw["out"])
    points = raw.get("points", 200)
    _expect(isinstance(points, int) and not isinstance(points, bool) and points >= 20, f"{w}points", "an integer >= 20", points)
    return name, tuple(initial), raw["out"], points


def _parse_representation(raw: dict, w: str) -> tuple[str, str, str, object, bool]:
    from aero_opt.mesh.templates import template_names
    from aero_opt.representation.outline import BASELINES
    from aero_opt.representation.registry import resolve_model
    from aero_opt.representation.surface_modes import parse_bumps

    rep = _mapping(raw, "representation", w, {"model", "template", "baseline", "bumps", "symmetric"})
    model = rep.get("model", DEFAULT)
    _expect(isinstance(model, str), f"{w}representation.model", "a shipped model's name or a model.pt path", model)
    resolve_model(model, f"{w}representation.model")
    template = rep.get("template", "coarse")
    _expect(template in template_names(), f"{w}representation.template", f"one of {template_names()}", template)
    baseline = rep.get("baseline", "outline")
    _expect(baseline in BASELINES, f"{w}representation.baseline", f"one of {BASELINES}", baseline)
    bumps = rep.get("bumps")
    if bumps is not None:
        bumps = parse_bumps(bumps, f"{w}representation.bumps")
        _expect(baseline == "outline", f"{w}representation.baseline",
                "outline with representation.bumps (the bumps move the outline mesh's surface)", baseline)  # fmt: skip
    symmetric = rep.get("symmetric", False)
    _expect(isinstance(symmetric, bool), f"{w}representation.symmetric", "true or false", symmetric)
    if symmetric:
        _expect(baseline == "outline", f"{w}representation.baseline",
                "outline with representation.symmetric (the design is made symmetric on the outline mesh's surface)", baseline)  # fmt: skip
    return model, template, baseline, bumps, symmetric


def _parse_surrogate(raw: dict, w: str) -> tuple[str, dict]:
    from aero_opt.surrogate import surrogate_class

    sur = raw.get("surrogate", {"name": "gcnn"})
    if isinstance(sur, str):
        sur = {"name": sur}
    _expect(isinstance(sur, dict), f"{w}surrogate", "a surrogate name or a mapping with name and options", sur)
    bad = sorted(set(sur) - {"name", "options"})
    if bad:
        raise ConfigError(f"{w}surrogate: unknown key(s) {bad}; expected some of ['name', 'options']")
    sname = sur.get("name", "gcnn")
    try:
        scls = surrogate_class(sname)
    except ConfigError as exc:
        raise ConfigError(f"{w}surrogate.name: {exc}") from None
    sopts = sur.get("options", {}) or {}
    _expect(isinstance(sopts, dict), f"{w}surrogate.options", "a mapping", sopts)
    ck = sopts.get("checkpoint")
    if ck not in (None, DEFAULT) and not Path(ck).is_file():
        raise ConfigError(f"{w}surrogate.options.checkpoint: {ck}: no such file")
    if not getattr(scls, "differentiable", False):
        raise ConfigError(f"{w}surrogate.name: '{sname}' is not differentiable; optimise with gcnn or neuralfoil "
                          "(use verify: openfoam for the real solver)")  # fmt: skip
    return sname, dict(sopts)


def _parse_conditions(raw: dict, w: str) -> FlowConditions:
    cond = _mapping(raw, "conditions", w, {"mach", "alpha", "reynolds"}) or {"mach": 0.85, "alpha": 0.0}
    for k, v in cond.items():
        _expect(is_number(v), f"{w}conditions.{k}", "a number", v)
    try:
        return FlowConditions(**cond)
    except Exception as exc:  # noqa: BLE001 - SurrogateError or ConfigError: the study's error
        raise ConfigError(f"{w}conditions: {exc}") from None


def _parse_constraints(raw: dict, w: str) -> list[ConstraintSpec]:
    from aero_opt.constraint import constraint_class

    cons_raw = raw.get("constraints", []) or []
    _expect(isinstance(cons_raw, list), f"{w}constraints", "a list of {name, weight, mode, params}", cons_raw)
    cons = []
    for i, c in enumerate(cons_raw):
        where = f"{w}constraints[{i}]"
        if isinstance(c, str):
            c = {"name": c}
        _expect(isinstance(c, dict) and "name" in c, where, "a constraint name or a mapping with a name", c)
        bad = sorted(set(c) - {"name", "weight", "mode", "params"})
        if bad:
            raise ConfigError(f"{where}: unknown key(s) {bad}; expected some of ['mode', 'name', 'params', 'weight']")
        try:
            ccls = constraint_class(c["name"])
            ccls(**(c.get("params") or {}))
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        weight = c.get("weight", 1e3)
        _expect(is_number(weight) and weight >= 0, f"{where}.weight", "a non-negative number", weight)
        mode = c.get("mode", "penalty")
        _expect(mode in ("penalty", "native", "auto"), f"{where}.mode",
                "penalty, native, or auto (native where the optimizer has native constraints, else penalty)", mode)
        params = c.get("params") or {}
        _expect(isinstance(params, dict), f"{where}.params", "a mapping", params)
        cons.append(ConstraintSpec(c["name"], float(weight), mode, dict(params)))
    names = [c.name for c in cons]
    if len(set(names)) != len(names):
        raise ConfigError(f"{w}constraints: a constraint is listed twice ({names})")
    return cons


def _parse_optimizer(raw: dict, w: str, cons: list[ConstraintSpec]) -> tuple[OptimizerSettings, tuple[ConstraintSpec, ...]]:
    """The optimiser settings, and the constraints with ``mode: auto`` resolved for that optimiser."""
    from aero_opt.optimize.settings import native_mode_error, supports_native

    opt = _mapping(raw, "optimizer", w, set(OptimizerSettings.__dataclass_fields__))
    try:
        settings = OptimizerSettings(**opt)
    except ConfigError as exc:
        raise ConfigError(f"{w}{exc}") from None
    native_ok = supports_native(settings.algorithm)
    for i, c in enumerate(cons):
        if c.mode == "native" and not native_ok:
            raise ConfigError(native_mode_error(settings.algorithm, f"{w}constraints[{i}].mode"))
    return settings, tuple(replace(c, mode=("native" if native_ok else "penalty")) if c.mode == "auto" else c for c in cons)


def _parse_verify(raw: dict, w: str) -> VerifySpec:
    from aero_opt.cfd.conditions import SolverControls

    verify = raw.get("verify", "none")
    if isinstance(verify, dict):
        bad = sorted(set(verify) - {"solver", "controls", "workers", "store", "add_runs", "templates"})
        if bad:
            raise ConfigError(f"{w}verify: unknown key(s) {bad}; expected some of "
                              "['add_runs', 'controls', 'solver', 'store', 'templates', 'workers']")  # fmt: skip
        vtemplates = verify.get("templates", []) or []
        vadd = verify.get("add_runs", False)
        _expect(isinstance(vadd, bool), f"{w}verify.add_runs",
                "true or false (true adds each new run to verify.store; by default the store is only read)", vadd)
        vcontrols = verify.get("controls", {}) or {}
        vworkers = verify.get("workers", 2)
        vstore = verify.get("store")
        verify = verify.get("solver", "openfoam")
    else:
        vcontrols, vworkers, vstore, vadd, vtemplates = {}, 2, None, False, []
    _expect(not vadd or vstore is not None, f"{w}verify.add_runs", "set only together with verify.store", vadd)
    _expect(vstore is None or (isinstance(vstore, str) and vstore.endswith(".sqlite")), f"{w}verify.store",
            "the path of a CFD sample store ending in .sqlite (runs are reused from it and added to it)", vstore)  # fmt: skip
    _expect(isinstance(vworkers, int) and not isinstance(vworkers, bool) and vworkers >= 1, f"{w}verify.workers",
            "a positive integer (CFD runs at once: the initial and the optimised shape)", vworkers)  # fmt: skip
    _expect(verify in ("none", "openfoam"), f"{w}verify", "none or openfoam", verify)
    _expect(isinstance(vcontrols, dict), f"{w}verify.controls", "a mapping of solver controls", vcontrols)
    bad = sorted(set(vcontrols) - set(SolverControls.__dataclass_fields__))
    if bad:
        raise ConfigError(f"{w}verify.controls: unknown key(s) {bad}; expected some of {sorted(SolverControls.__dataclass_fields__)}")
    _expect(isinstance(vtemplates, list) and all(isinstance(t, str) for t in vtemplates), f"{w}verify.templates",
            "a list of template names such as [default]", vtemplates)  # fmt: skip
    return VerifySpec(solver=verify, controls=dict(vcontrols), workers=vworkers, store=vstore, add_runs=vadd,
                      templates=tuple(vtemplates))


def _check_verify_templates(templates: tuple[str, ...], study_template: str, n_initial: int, w: str) -> None:
    from aero_opt.mesh.templates import template_names

    for t in templates:
        _expect(t in template_names(), f"{w}verify.templates", f"template names of {', '.join(template_names())}", t)
        _expect(t != study_template, f"{w}verify.templates", f"templates other than the study's own ('{study_template}')", t)
    _expect(not templates or n_initial == 1, f"{w}verify.templates", "set only in a single-airfoil study", list(templates))


def _parse_run(raw: dict, w: str) -> tuple[str, int, int]:
    device = raw.get("device", "auto")
    _expect(device in ("auto", "cpu", "cuda"), f"{w}device", "auto, cpu or cuda", device)
    threads = raw.get("threads", 1)
    _expect(isinstance(threads, int) and not isinstance(threads, bool) and threads >= 0, f"{w}threads",
            "a non-negative integer (torch threads; 0 keeps torch's default)", threads)  # fmt: skip
    seed = raw.get("seed", 0)
    _expect(isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0, f"{w}seed", "a non-negative integer", seed)
    return device, threads, seed


def parse_study(raw: dict, source: str = "study") -> StudyConfig:
    """Validate a study mapping (names, types, paths), one section at a time, into a :class:`StudyConfig`."""
    from aero_opt.optimize import OBJECTIVES
    from aero_opt.study.starts import parse_starts

    w = f"{source}: "
    _expect(isinstance(raw, dict), source, "a mapping of study settings", raw)
    unknown = sorted(set(raw) - _TOP)
    if unknown:
        raise ConfigError(f"{w}unknown key(s) {unknown}; expected some of {sorted(_TOP)}")
    for key in ("name", "initial", "out"):
        if key not in raw:
            raise ConfigError(f"{w}missing required key '{key}'")
    name, initial, out, points = _parse_initial(raw, w)
    model, template, baseline, bumps, symmetric = _parse_representation(raw, w)
    surrogate, surrogate_options = _parse_surrogate(raw, w)
    conditions = _parse_conditions(raw, w)
    objective = raw.get("objective", "cd")
    _expect(objective in OBJECTIVES, f"{w}objective", f"one of {sorted(OBJECTIVES)}", objective)
    optimizer, constraints = _parse_optimizer(raw, w, _parse_constraints(raw, w))
    lw = raw.get("latent_weight", 0.0)
    _expect(is_number(lw) and lw >= 0, f"{w}latent_weight", "a non-negative number", lw)
    starts = parse_starts(raw.get("starts"), f"{w}starts")
    verify = _parse_verify(raw, w)
    _check_verify_templates(verify.templates, template, len(initial), w)
    device, threads, seed = _parse_run(raw, w)
    return StudyConfig(name=name, initial=initial, out=out, points=points, model=model, template=template,
                       baseline=baseline, bumps=bumps, symmetric=symmetric, surrogate=surrogate, surrogate_options=surrogate_options, conditions=conditions,
                       objective=objective, constraints=constraints, optimizer=optimizer, latent_weight=float(lw),
                       starts=starts, verify=verify, device=device, threads=threads, seed=seed, source=source)  # fmt: skip


def load_study(path: str | Path) -> StudyConfig:
    """Read and validate a study YAML file."""
    return parse_study(read_yaml_mapping(path), source=str(path))


def settings_stamp(cfg: StudyConfig) -> str:
    """The study's settings as the JSON that marks its ``.partial`` folder: an interrupted run resumes only
    under the same stamp. Resources (CFD workers, the run store) and the YAML's location are left out, and
    so is a key at the default it had before it existed, so a run begun before the key resumes."""
    settings = dataclasses.asdict(cfg)
    settings["verify"] = {k: settings["verify"][k] for k in ("solver", "controls")}  # not its workers or store
    settings["conditions"] = conditions_record(cfg.conditions)
    settings.pop("source", None)  # where the YAML lies is no setting: a copy of it resumes the same run
    if not settings.get("symmetric"):
        settings.pop("symmetric", None)  # likewise representation.symmetric at its default
    if settings.get("starts") is None:
        settings.pop("starts", None)  # a single-start study keeps the stamp it had before the key existed
    elif settings["starts"].get("initial") is True:
        del settings["starts"]["initial"]  # likewise the default of starts.initial, added later
    from aero_opt.constraint import constraint_class

    revised = {c.name: constraint_class(c.name).revision for c in cfg.constraints}
    revised = {k: v for k, v in revised.items() if v > 1}
    if revised:  # a constraint whose definition changed: runs of the former definition do not resume
        settings["constraint_revisions"] = revised
    return json.dumps(settings, sort_keys=True, default=str)
