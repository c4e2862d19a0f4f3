"""Gradient optimisers over the latent code behind one interface: torch Adam, nlopt's methods, plug-ins."""

from __future__ import annotations

import time

import torch

from aero_opt.optimize.backend import Callback, Optimizer, Progress, get_optimizer, optimizer_names, register_optimizer
from aero_opt.optimize.problem import OBJECTIVES, ConstraintTerm, DesignProblem, as_numpy
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.optimize.settings import OptimizerSettings


def minimize(problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor | None = None,
             callback: Callback | None = None, resume: dict | None = None) -> OptimizationResult:  # fmt: skip
    """Run the registered optimizer ``settings.algorithm`` on ``problem`` (see :meth:`Optimizer.minimize`)."""
    if start is not None:
        start = problem.start_vector(torch.as_tensor(start))
    return get_optimizer(settings.algorithm).minimize(problem, settings, start, callback, resume)


def evaluate(problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor) -> OptimizationResult:
    """``start`` ``(d,)`` itself as a result, without a step: the surrogate's Cd and Cl and the constraints
    there (status ``evaluated``, 0 iterations, one history row and one snapshot), for a design that is kept
    as it is (a study's ``starts: {from: FILE, region: 0}``)."""
    t0 = time.perf_counter()
    z = problem.start_vector(torch.as_tensor(start)).detach().float()
    with torch.no_grad():
        ev = problem.evaluate(z)
    return problem.result(z, ev, settings.feasibility_tol, status=OptimizationStatus.EVALUATED, algorithm="none",
                          iterations=0, message="taken as it is", seconds=time.perf_counter() - t0,
                          history=[problem.record(0, ev)], snapshots={0: as_numpy(ev.surface)})  # fmt: skip


__all__ = ["OBJECTIVES", "Callback", "ConstraintTerm", "DesignProblem", "OptimizationResult", "OptimizationStatus",
           "Optimizer", "OptimizerSettings", "Progress", "evaluate", "get_optimizer", "minimize", "optimizer_names",
           "register_optimizer"]  # fmt: skip
