"""Gradient optimisers over the latent code behind one interface: torch Adam, nlopt's methods, plug-ins."""

from __future__ import annotations

import torch

from aero_opt.optimize.backend import Callback, Optimizer, Progress, get_optimizer, optimizer_names, register_optimizer
from aero_opt.optimize.problem import OBJECTIVES, ConstraintTerm, DesignProblem
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.optimize.settings import OptimizerSettings


def minimize(problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor | None = None,
             callback: Callback | None = None, resume: dict | None = None) -> OptimizationResult:  # fmt: skip
    """Run the registered optimizer ``settings.algorithm`` on ``problem`` (see :meth:`Optimizer.minimize`)."""
    if start is not None:
        start = problem.start_vector(torch.as_tensor(start))
    return get_optimizer(settings.algorithm).minimize(problem, settings, start, callback, resume)


__all__ = ["OBJECTIVES", "Callback", "ConstraintTerm", "DesignProblem", "OptimizationResult", "OptimizationStatus",
           "Optimizer", "OptimizerSettings", "Progress", "get_optimizer", "minimize", "optimizer_names",
           "register_optimizer"]  # fmt: skip
