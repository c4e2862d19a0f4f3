"""The design problem of paper Eq. 20-22: the latent code z -> surface -> surrogate -> objective + constraints."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np
import torch

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.errors import ConfigError

if TYPE_CHECKING:
    from aero_opt.optimize.result import OptimizationResult

OBJECTIVES: dict[str, Callable] = {
    "cd": lambda p: p.cd,  # minimise drag
    "cd_squared": lambda p: p.cd**2,  # paper Eq. 20, ||Cd||^2
    "cd_over_cl": lambda p: p.cd / p.cl,  # minimise drag per lift
    "neg_cl_over_cd": lambda p: -p.cl / p.cd,  # maximise the lift-to-drag ratio
}


@dataclass
class ConstraintTerm:
    """A constraint with its weight (penalty mode) and mode: ``penalty`` or ``native`` (nlopt inequality)."""

    constraint: Constraint
    weight: float = 1e3
    mode: str = "penalty"

    def __post_init__(self) -> None:
        if self.mode not in ("penalty", "native"):
            raise ConfigError(f"constraint '{self.constraint.name}': expected mode penalty or native (got {self.mode!r})")
        if not self.weight >= 0:
            raise ConfigError(f"constraint '{self.constraint.name}': expected a non-negative weight (got {self.weight!r})")


@dataclass
class Evaluation:
    objective: torch.Tensor  # scalar, without penalties
    total: torch.Tensor  # objective + weighted penalties of penalty-mode terms (+ latent prior)
    values: dict[str, torch.Tensor]  # inequality values per constraint
    penalties: dict[str, torch.Tensor]
    prediction: object
    surface: torch.Tensor


class DesignProblem:
    """Minimise ``objective(surrogate(surface(z)))`` + sum of w_k L_cons,k (Eq. 22) over the latent code.

    Args:
        surface_fn: ``z (d,) -> (S, 2)`` surface, differentiable (e.g. ``AutoDecoder.surface``, or a study's
            :class:`~aero_opt.representation.outline.DesignSurface`, whose design vector may carry surface
            modes after the latent code: ``z0`` and every start are then padded by its ``start``).
        surrogate: A differentiable :class:`~aero_opt.surrogate.base.Surrogate`.
        conditions: Flow conditions for the surrogate.
        z0: ``(d,)`` initial latent code (the encoded initial airfoil, Eq. 20).
        objective: A key of :data:`OBJECTIVES`.
        terms: Constraints with weights and modes.
        latent_weight: Weight of ||z - z0||^2 (keeps the design near the data the surrogate knows; 0 = off).
    """

    def __init__(self, surface_fn: Callable[[torch.Tensor], torch.Tensor], surrogate, conditions, z0: torch.Tensor,
                 objective: str = "cd", terms: list[ConstraintTerm] | None = None, latent_weight: float = 0.0) -> None:  # fmt: skip
        if objective not in OBJECTIVES:
            raise ConfigError(f"unknown objective '{objective}'; choose one of: {', '.join(OBJECTIVES)}")
        if not getattr(surrogate, "differentiable", False):
            raise ConfigError(f"the '{surrogate.name}' surrogate is not differentiable; optimise with gcnn or neuralfoil")
        self.surface_fn, self.surrogate, self.conditions = surface_fn, surrogate, conditions
        self.z0 = self.start_vector(z0).detach().clone()
        self.objective_name = objective
        self.terms = list(terms or [])
        names = [t.constraint.name for t in self.terms]
        if len(set(names)) != len(names):
            raise ConfigError(f"a constraint is listed twice: {names}")
        self.latent_weight = latent_weight
        with torch.no_grad():
            self.initial_surface = self.surface(self.z0).detach()

    def start_vector(self, z: torch.Tensor) -> torch.Tensor:
        """``z`` as this problem's design vector: a design surface with surface modes
        (:meth:`~aero_opt.representation.outline.DesignSurface.start`) pads a latent code ``(d,)`` with zero
        mode coefficients; any other ``z`` is returned as it is."""
        start = getattr(self.surface_fn, "start", None)
        return start(z) if start is not None else z

    def surface(self, z: torch.Tensor) -> torch.Tensor:
        s = self.surface_fn(z)
        return s.reshape(-1, 2) if s.dim() == 3 else s

    def evaluate(self, z: torch.Tensor) -> Evaluation:
        surface = self.surface(z)
        pred = self.surrogate.predict(surface, self.conditions)
        obj = OBJECTIVES[self.objective_name](pred).reshape(())
        ctx = ConstraintContext(surface=surface.to(torch.float64), initial=self.initial_surface.to(torch.float64),
                                prediction=pred)  # fmt: skip
        values, penalties = {}, {}
        total = obj.to(torch.float64)
        for t in self.terms:
            name = t.constraint.name
            values[name] = t.constraint.values(ctx)
            penalties[name] = t.constraint.penalty(ctx)
            if t.mode == "penalty":
                total = total + t.weight * penalties[name]
        if self.latent_weight:
            total = total + self.latent_weight * ((z - self.z0.to(z.device)) ** 2).sum()
        return Evaluation(objective=obj, total=total, values=values, penalties=penalties, prediction=pred, surface=surface)

    def record(self, it: int, ev: Evaluation) -> dict:
        rec = {"iteration": it, "objective": float(ev.objective.detach()), "total": float(ev.total.detach()),
               "cd": float(ev.prediction.cd.detach().reshape(-1)[0]), "cl": float(ev.prediction.cl.detach().reshape(-1)[0])}  # fmt: skip
        for name, v in ev.values.items():
            rec[f"{name}_max"] = float(v.detach().max())
            rec[f"{name}_penalty"] = float(ev.penalties[name].detach())
        return rec

    def constraint_report(self, ev: Evaluation, tol: float = 1e-6) -> dict[str, dict]:
        out = {}
        for t in self.terms:
            name = t.constraint.name
            mx = float(ev.values[name].detach().max())
            out[name] = {"description": t.constraint.describe(), "max_value": mx, "penalty": float(ev.penalties[name].detach()),
                         "weight": t.weight, "mode": t.mode, "holds": mx <= tol}  # fmt: skip
        return out

    def result(self, z: torch.Tensor, ev: Evaluation, tol: float, **fields) -> OptimizationResult:
        """The :class:`OptimizationResult` of design ``z`` ``(d,)`` whose evaluation is ``ev``: its objective,
        Cd, Cl and constraint report (holding within ``tol``); ``fields`` give the rest (status, algorithm,
        iterations, message, seconds, history, snapshots)."""
        from aero_opt.optimize.result import OptimizationResult

        return OptimizationResult(z=as_numpy(z), objective=float(ev.objective), cd=float(ev.prediction.cd.reshape(-1)[0]),
                                  cl=float(ev.prediction.cl.reshape(-1)[0]), constraints=self.constraint_report(ev, tol),
                                  **fields)  # fmt: skip


def rank_key(ev: Evaluation, feasibility_tol: float) -> tuple[bool, float]:
    """Sort key of an evaluation for "best so far": feasible ones first by objective, then the least violating."""
    violation = max((float(v.detach().max()) for v in ev.values.values()), default=0.0)
    feasible = violation <= feasibility_tol
    return (not feasible, float(ev.objective.detach()) if feasible else violation)


def as_numpy(t: torch.Tensor) -> np.ndarray:
    return t.detach().cpu().double().numpy()
