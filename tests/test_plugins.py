"""Third-party plug-ins found through entry points, exactly as an installed package's would be.

The test writes three tiny distributions (each a package plus its ``.dist-info`` with ``entry_points.txt``)
into a folder on ``PYTHONPATH`` and runs a study YAML that names their surrogate, constraint and optimiser, in a fresh
process started in another working directory: no code of the project changes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import yaml

from tests.paths import ROOT

SURROGATE = '''
"""A toy inviscid drag model: Cd grows with the mean square ordinate (differentiable)."""
import torch

from aero_opt.surrogate.base import Prediction, Surrogate, as_batch
from aero_opt.surrogate.registry import register_surrogate


@register_surrogate("toy_thickness_drag")
class ToyThicknessDrag(Surrogate):
    differentiable = True

    def __init__(self, scale: float = 2.0) -> None:
        self.scale = scale

    def predict(self, surface, conditions):
        s, _ = as_batch(surface)
        cd = 0.005 + self.scale * (s[..., 1] ** 2).mean(dim=1)
        return Prediction(cp=s.new_zeros(s.shape[0], 0), cd=cd, cl=torch.zeros_like(cd))
'''

CONSTRAINT = '''
"""Every surface point at least ``h`` from the chord line where the initial shape was (a toy bound)."""
from aero_opt.constraint.base import Constraint
from aero_opt.constraint.registry import register_constraint


@register_constraint("toy_half_thickness")
class ToyHalfThickness(Constraint):
    params = {"fraction": 0.9}

    def values(self, ctx):
        return self.p["fraction"] * ctx.initial[:, 1].abs() - ctx.surface[:, 1].abs()
'''

OPTIMIZER = '''
"""Normalised steepest descent on the penalised objective, a toy back-end of the Optimizer interface."""
import time

import torch

from aero_opt.optimize import OptimizationResult, OptimizationStatus, Optimizer, Progress, register_optimizer
from aero_opt.optimize.problem import as_numpy, rank_key


@register_optimizer("toy_descent")
class ToyDescent(Optimizer):
    def minimize(self, problem, settings, start=None, callback=None, resume=None):
        t0 = time.perf_counter()
        z = (resume["z"] if resume and resume.get("optimizer") == self.name else
             start if start is not None else problem.z0).detach().clone().requires_grad_(True)
        history, best = [], None
        for it in range(settings.max_iter):
            ev = problem.evaluate(z)
            history.append(problem.record(it, ev))
            key = rank_key(ev, settings.feasibility_tol)
            if best is None or key < best[0]:
                best = (key, z.detach().clone())
            (g,) = torch.autograd.grad(ev.total, z)
            with torch.no_grad():
                z -= settings.lr * g / (g.norm() + 1e-12)
            state = lambda z=z: {"optimizer": self.name, "z": z.detach().clone()}
            if callback is not None and callback(Progress(it + 1, history, state)):
                break
        with torch.no_grad():
            ev = problem.evaluate(best[1])
        return OptimizationResult(status=OptimizationStatus.MAX_ITER, algorithm=self.name, iterations=len(history),
                                  z=as_numpy(best[1]), objective=float(ev.objective),
                                  cd=float(ev.prediction.cd.reshape(-1)[0]), cl=float(ev.prediction.cl.reshape(-1)[0]),
                                  constraints=problem.constraint_report(ev, settings.feasibility_tol),
                                  message="toy descent", seconds=time.perf_counter() - t0, history=history)
'''

PACKAGES = {  # three distributions, each with its own entry point, as three third parties would ship them
    "toysurrogate": ("surrogate", SURROGATE, "aero_opt.surrogates", "toy_thickness_drag"),
    "toyconstraint": ("constraint", CONSTRAINT, "aero_opt.constraints", "toy_half_thickness"),
    "toyoptimizer": ("optimizer", OPTIMIZER, "aero_opt.optimizers", "toy_descent"),
}


def _install(site):
    for dist, (module, source, group, name) in PACKAGES.items():
        pkg = site / dist
        pkg.mkdir(parents=True)
        (pkg / "__init__.py").write_text("")
        (pkg / f"{module}.py").write_text(textwrap.dedent(source))
        info = site / f"{dist}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text(f"[{group}]\n{name} = {dist}.{module}\n")


def test_third_party_surrogate_constraint_and_optimizer_run_from_a_study_yaml(tmp_path):
    site, work = tmp_path / "site", tmp_path / "elsewhere"
    _install(site)
    work.mkdir()
    study = {
        "name": "toy", "initial": "naca:0012", "points": 100,
        "representation": {"model": "default", "template": "coarse"},
        "surrogate": {"name": "toy_thickness_drag", "options": {"scale": 3.0}},
        "conditions": {"mach": 0.85, "alpha": 0.0}, "objective": "cd",
        "constraints": [{"name": "toy_half_thickness", "weight": 1e6, "params": {"fraction": 0.9}}],
        "optimizer": {"algorithm": "toy_descent", "max_iter": 20, "lr": 0.005}, "verify": "none", "out": "out",
    }  # fmt: skip
    (work / "toy.yaml").write_text(yaml.safe_dump(study))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    proc = subprocess.run([sys.executable, "-m", "aero_opt.cli.main", "run", "toy.yaml"], cwd=work, env=env,
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads((work / "out" / "summary.json").read_text())
    assert summary["surrogate"] == "toy_thickness_drag" and summary["algorithm"] == "toy_descent"
    c = summary["constraints"]["toy_half_thickness"]
    assert c["holds"] and summary["cd_optimized"] < summary["cd_initial"]


def test_an_unknown_plugin_name_lists_the_installed_ones(tmp_path):
    site = tmp_path / "site"
    _install(site)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    code = ("from aero_opt.surrogate.registry import surrogate_names; from aero_opt.optimize import OptimizerSettings\n"
            "print(surrogate_names())\nOptimizerSettings(algorithm='nope')")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert "toy_thickness_drag" in out.stdout, out.stderr
    assert "unknown optimizer 'nope'; choose one of: LD_CCSAQ, LD_LBFGS, LD_MMA, LD_SLSQP, adam, toy_descent" in out.stderr
