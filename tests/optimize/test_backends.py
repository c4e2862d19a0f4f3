"""Every optimiser on a small real design problem, with native and penalty constraints.

The problem is the project's own: the shipped auto-decoder's surface on the ``coarse`` template, the
shipped GCNN ensemble at Mach 0.85, drag minimisation. Each optimiser must end where the constraint
holds, with the drag no higher than at the start.
"""

from __future__ import annotations

import pytest
import torch

from aero_opt.errors import ConfigError, OptimizationError
from aero_opt.optimize import ConstraintTerm, DesignProblem, OptimizationStatus, OptimizerSettings, evaluate, minimize
from aero_opt.optimize.nlopt_backend import METHODS, NATIVE
from aero_opt.surrogate.base import FlowConditions
from constraints import build_constraint
from surrogates import build_surrogate
from tests.paths import ROOT

pytestmark = pytest.mark.skipif(not (ROOT / "surrogates/gcnn/weights/default.pt").is_file(), reason="no shipped GCNN")

ALGORITHMS = ("adam", *METHODS)
CASES = [(a, "penalty") for a in ALGORITHMS] + [(a, "native") for a in NATIVE]


@pytest.fixture(scope="module")
def parts():
    from aero_opt.representation.autodecoder import AutoDecoder

    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # beside a running solver, 2 threads are 20x slower here
    model = AutoDecoder.load(ROOT / "aero_opt/representation/weights/default.pt", template="coarse", device="cpu")
    surrogate = build_surrogate("gcnn", device="cpu")
    yield model, surrogate, model.codes[0].detach().clone()
    torch.set_num_threads(threads)


def _problem(parts, constraint, mode):
    model, surrogate, z0 = parts
    term = ConstraintTerm(constraint, weight=1e6, mode=mode)
    return DesignProblem(model.surface, surrogate, FlowConditions(mach=0.85, alpha=0.0), z0, terms=[term])


@pytest.mark.parametrize(("algorithm", "mode"), CASES, ids=[f"{a}-{m}" for a, m in CASES])
def test_spar_thickness_is_restored_from_an_infeasible_start(parts, algorithm, mode):
    """min Cd s.t. thickness at 0.25 c and 0.7 c >= 3 mm/m more than the start's: the start violates it."""
    model, _, z0 = parts
    from constraints.geometry import thickness

    with torch.no_grad():
        t0 = thickness(model.surface(z0).reshape(-1, 2).double(), torch.tensor([0.25, 0.7], dtype=torch.float64))
    spar = build_constraint("min_thickness", x=[0.25, 0.7], values=[float(t) + 0.003 for t in t0])
    problem = _problem(parts, spar, mode)
    start = problem.evaluate(z0)
    assert float(start.values["min_thickness"].max()) == pytest.approx(0.003, abs=1e-6)
    lr = {"lr": 2e-3} if algorithm == "adam" else {}
    r = minimize(problem, OptimizerSettings(algorithm=algorithm, max_iter=80, trust_radius=0.1, **lr))
    c = r.constraints["min_thickness"]
    assert c["mode"] == mode
    assert c["holds"], f"{algorithm} {mode}: max c {c['max_value']:.2e} after {r.iterations} iterations ({r.message})"
    assert r.iterations >= 2


@pytest.mark.parametrize(("algorithm", "mode"), CASES, ids=[f"{a}-{m}" for a, m in CASES])
def test_bounding_holds_and_drag_does_not_rise(parts, algorithm, mode):
    """ADODG case 1's bounding constraint (160 vertex values; native: one KS-aggregated row)."""
    problem = _problem(parts, build_constraint("bounding"), mode)
    cd0 = float(problem.evaluate(problem.z0).prediction.cd)
    r = minimize(problem, OptimizerSettings(algorithm=algorithm, max_iter=40, trust_radius=0.05))
    assert r.constraints["bounding"]["holds"], r.constraint_table()
    assert r.cd <= cd0 + 1e-7


def test_evaluate_keeps_the_start_as_it_is(parts):
    """``evaluate``: the start's own Cd, Cl and constraint values, no step (a study's ``region: 0``)."""
    _, _, z0 = parts
    problem = _problem(parts, build_constraint("bounding"), "penalty")
    z = z0 + 0.01 * torch.randn(generator=torch.Generator().manual_seed(0), size=z0.shape)
    r = evaluate(problem, OptimizerSettings(), z)
    ev = problem.evaluate(z)
    assert r.status == OptimizationStatus.EVALUATED and r.iterations == 0 and len(r.history) == 1
    assert torch.equal(torch.as_tensor(r.z), z.float())
    assert r.cd == pytest.approx(float(ev.prediction.cd)) and r.cl == pytest.approx(float(ev.prediction.cl))
    assert r.constraints["bounding"]["max_value"] == pytest.approx(float(ev.values["bounding"].max()), rel=1e-6)


@pytest.mark.parametrize("algorithm", [a for a in ALGORITHMS if a not in NATIVE])
def test_native_mode_is_refused_where_the_optimiser_has_no_native_constraints(parts, algorithm):
    problem = _problem(parts, build_constraint("bounding"), "native")
    with pytest.raises(OptimizationError, match=f"mode native needs .* '{algorithm}': use mode: penalty"):
        minimize(problem, OptimizerSettings(algorithm=algorithm, max_iter=2))


def test_study_schema_names_the_field_and_resolves_auto():
    import yaml

    from aero_opt.study.schema import parse_study

    raw = yaml.safe_load((ROOT / "studies/naca0012-bounding.yaml").read_text())
    raw["constraints"] = [{"name": "bounding", "mode": "native"}]
    with pytest.raises(ConfigError, match=r"constraints\[0\]\.mode: mode native needs .*'adam'"):
        parse_study(raw)
    raw["constraints"] = [{"name": "bounding", "mode": "auto"}]
    assert parse_study(raw).constraints[0].mode == "penalty"
    raw["optimizer"] = {"algorithm": "LD_CCSAQ"}
    assert parse_study(raw).constraints[0].mode == "native"


def test_the_registry_holds_every_builtin_and_refuses_unknown_names():
    from aero_opt.optimize import get_optimizer, optimizer_names

    assert set(ALGORITHMS) <= set(optimizer_names())
    assert [n for n in ALGORITHMS if get_optimizer(n).native_constraints] == list(NATIVE)
    with pytest.raises(ConfigError, match="unknown optimizer 'LD_FOO'; choose one of: .*LD_MMA.*adam"):
        OptimizerSettings(algorithm="LD_FOO")


@pytest.mark.parametrize("algorithm", ["adam", "LD_MMA"])
def test_a_resumed_run_continues_from_its_own_state(parts, algorithm):
    """Each back-end owns its resume state: stopped by the callback and resumed, Adam takes the same steps
    as one unbroken run; nlopt starts afresh at its last point. A state of the other back-end is ignored."""
    problem = _problem(parts, build_constraint("bounding"), "penalty")
    settings = OptimizerSettings(algorithm=algorithm, max_iter=12, trust_radius=0.05)
    whole = minimize(problem, settings)
    saved = {}

    def stop_at_6(p):
        if p.iteration == 6:
            saved.update(p.resume_state())
            return True
        return False

    first = minimize(problem, settings, callback=stop_at_6)
    assert first.status.value == "stopped" and saved["optimizer"] == algorithm
    resumed = minimize(problem, settings, resume=saved)
    if algorithm == "adam":
        assert resumed.iterations == whole.iterations
        assert torch.allclose(torch.as_tensor(resumed.z), torch.as_tensor(whole.z), atol=1e-6)
    else:
        assert resumed.history[0]["cd"] == pytest.approx(first.history[6]["cd"], rel=1e-6)
    other = minimize(problem, settings, resume={"optimizer": "LD_SLSQP" if algorithm == "adam" else "adam",
                                                "z": torch.zeros_like(problem.z0)})  # fmt: skip
    assert other.history[0]["cd"] == pytest.approx(whole.history[0]["cd"], rel=1e-6)


def test_bump_modes_are_optimised_with_the_latent_code(parts, templates):
    """A design vector with Hicks-Henne surface modes after the latent code: the optimiser moves both,
    from a latent-only start padded with zero coefficients, and bounding holds against the outline."""
    from aero_opt.airfoils import load_airfoil
    from aero_opt.representation.outline import DesignSurface, surface_on_outline
    from aero_opt.representation.surface_modes import BumpModes

    model, surrogate, z0 = parts
    outline = surface_on_outline(load_airfoil("naca:0012"), templates["coarse"])
    design = DesignSurface.on_outline(model, z0, outline, modes=BumpModes(count=6))
    term = ConstraintTerm(build_constraint("bounding"), weight=1e6, mode="penalty")
    problem = DesignProblem(design, surrogate, FlowConditions(mach=0.85, alpha=0.0), z0, terms=[term])
    assert problem.z0.shape == (len(z0) + 12,)
    torch.testing.assert_close(problem.initial_surface.double(), torch.as_tensor(outline), atol=1e-6, rtol=0)
    cd0 = float(problem.evaluate(problem.z0).prediction.cd)
    r = minimize(problem, OptimizerSettings(algorithm="adam", max_iter=60, lr=1e-3), start=z0)
    assert r.constraints["bounding"]["holds"], r.constraint_table()
    assert r.cd < cd0 - 0.001, (r.cd, cd0)
    assert len(r.z) == len(z0) + 12 and float(abs(torch.as_tensor(r.z[-12:])).max()) > 1e-3
