"""Gradient optimisers over the latent code: torch Adam and nlopt's gradient methods, one signature, one result."""

from __future__ import annotations

import torch

from aero_opt.optimize.problem import OBJECTIVES, ConstraintTerm, DesignProblem
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.optimize.settings import ALGORITHMS, OptimizerSettings


def minimize(problem: DesignProblem, settings: OptimizerSettings, z_start: torch.Tensor | None = None,
             **kwargs) -> OptimizationResult:  # fmt: skip
    """Run ``settings.algorithm`` on ``problem``; Adam and every nlopt method return the same result type."""
    if settings.algorithm == "adam":
        from aero_opt.optimize.adam import minimize_adam

        return minimize_adam(problem, settings, z_start=z_start, **kwargs)
    from aero_opt.optimize.nlopt_backend import minimize_nlopt

    kwargs.pop("state", None)
    return minimize_nlopt(problem, settings, z_start=z_start, **kwargs)


__all__ = ["ALGORITHMS", "OBJECTIVES", "ConstraintTerm", "DesignProblem", "OptimizationResult", "OptimizationStatus",
           "OptimizerSettings", "minimize"]  # fmt: skip
