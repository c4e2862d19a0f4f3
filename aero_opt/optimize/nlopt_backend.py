"""nlopt's gradient methods on the latent code, with autograd gradients.

``LD_MMA``, ``LD_CCSAQ`` and ``LD_SLSQP`` take native-mode constraints as inequality constraints
c(z) <= 0: one row per value for a constraint of up to ``MAX_NATIVE_ROWS`` values, else one row, the KS
aggregate of all; ``LD_LBFGS`` has none and refuses native-mode constraints (use penalties there).
"""

from __future__ import annotations

import time

import nlopt
import numpy as np
import torch

from aero_opt.optimize.backend import Callback, Optimizer, Progress, register_optimizer
from aero_opt.optimize.problem import DesignProblem, as_numpy, rank_key
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.optimize.settings import OptimizerSettings, check_native_support

METHODS = ("LD_MMA", "LD_CCSAQ", "LD_SLSQP", "LD_LBFGS")
"""nlopt's gradient methods, each registered under its nlopt name."""
NATIVE = ("LD_MMA", "LD_CCSAQ", "LD_SLSQP")
"""Those that take inequality constraints."""

_STATUS = {nlopt.SUCCESS: OptimizationStatus.CONVERGED, nlopt.STOPVAL_REACHED: OptimizationStatus.CONVERGED,
           nlopt.FTOL_REACHED: OptimizationStatus.CONVERGED, nlopt.XTOL_REACHED: OptimizationStatus.CONVERGED,
           nlopt.MAXEVAL_REACHED: OptimizationStatus.MAX_ITER, nlopt.MAXTIME_REACHED: OptimizationStatus.MAX_ITER}  # fmt: skip


MAX_NATIVE_ROWS = 16  # one nlopt row per value up to this many (one backward pass each), else one KS row


def aggregate(values: torch.Tensor, rho: float) -> torch.Tensor:
    """One smooth upper bound of max(values): the Kreisselmeier-Steinhauser function (1/rho) log sum exp(rho c).

    It exceeds the max by at most log(m) / rho (5e-5 chord for 160 vertices at rho 1e5), so one
    gradient per constraint replaces one per vertex.
    """
    if values.numel() == 1:
        return values.reshape(())
    return torch.logsumexp(rho * values.to(torch.float64), dim=0) / rho


class NloptMethod(Optimizer):
    """One nlopt method (:attr:`method`). Resume state: the last point, ``z``; a resumed run starts there
    afresh (nlopt keeps no state between calls), with its iteration count and history from zero."""

    method: str = ""

    def minimize(self, problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor | None = None,
                 callback: Callback | None = None, resume: dict | None = None) -> OptimizationResult:  # fmt: skip
        legacy = bool(resume) and "optimizer" not in resume and resume.get("nlopt")
        if resume and (resume.get("optimizer") == self.name or legacy):
            start = torch.as_tensor(resume["z"])
        return minimize_nlopt(problem, settings, start, callback, method=self.method)


for _method in METHODS:
    register_optimizer(_method)(type(f"Nlopt{_method}", (NloptMethod,),
                                     {"method": _method, "native_constraints": _method in NATIVE,
                                      "__doc__": f"nlopt's {_method}."}))  # fmt: skip


def minimize_nlopt(problem: DesignProblem, settings: OptimizerSettings, z_start: torch.Tensor | None = None,
                   callback: Callback | None = None, method: str | None = None) -> OptimizationResult:  # fmt: skip
    """Run ``method`` (default ``settings.algorithm``); ``max_iter`` counts objective evaluations."""
    method = method or settings.algorithm
    t0 = time.perf_counter()
    z0 = as_numpy(z_start if z_start is not None else problem.z0)
    d = len(z0)
    alg = getattr(nlopt, method)
    opt = nlopt.opt(alg, d)
    check_native_support(settings, problem.terms)
    native = [t for t in problem.terms if t.mode == "native"]
    history: list[dict] = []
    snapshots: dict = {}
    cache: dict = {}
    best: list = [None]

    def evaluate(x: np.ndarray):
        key = x.tobytes()
        if key not in cache:
            cache.clear()
            z = torch.tensor(x, dtype=torch.float32, requires_grad=True)
            ev = problem.evaluate(z)
            total = ev.total
            (g,) = torch.autograd.grad(total, z, retain_graph=bool(native))
            cons_vals, cons_grads = [], []
            for t in native:
                vals = ev.values[t.constraint.name].reshape(-1)
                v = (aggregate(vals, settings.ks_rho) if vals.numel() > MAX_NATIVE_ROWS else vals.to(torch.float64)).reshape(-1)
                jac = torch.stack([torch.autograd.grad(v[k], z, retain_graph=True)[0] for k in range(len(v))])
                cons_vals.append(v.detach().double().numpy())
                cons_grads.append(jac.double().numpy())
            cache[key] = (ev, float(total.detach()), g.double().numpy(),
                          np.concatenate(cons_vals) if native else np.zeros(0),
                          np.concatenate(cons_grads).reshape(-1, d) if native else np.zeros((0, d)))
        return cache[key]

    # MMA and CCSA are sensitive to scaling: the objective is divided by its initial magnitude and
    # each constraint by max(|c(z0)|, 10 x feasibility_tol), so that both are of order one.
    f_scale = max(abs(evaluate(z0)[1]), 1e-12)
    c_scale = np.maximum(np.abs(evaluate(z0)[3]), 10 * settings.feasibility_tol) if native else np.ones(0)

    def objective(x, grad):
        ev, total, g, _, _ = evaluate(x)
        if grad.size:
            grad[:] = g / f_scale
        it = len(history)
        history.append(problem.record(it, ev))
        if it % settings.snapshot_every == 0:
            snapshots[it] = as_numpy(ev.surface)
        k = rank_key(ev, settings.feasibility_tol)
        if best[0] is None or k < best[0][0]:
            best[0] = (k, x.copy(), it)
        if callback is not None and callback(Progress(it, history, lambda x=x.copy(): {"optimizer": method,
                                                                                   "z": torch.tensor(x)})):
            raise nlopt.ForcedStop
        return total / f_scale

    opt.set_min_objective(objective)
    if native:
        def constraints(result, x, grad):
            _, _, _, vals, grads = evaluate(x)
            result[:] = vals / c_scale
            if grad.size:
                grad[:] = grads / c_scale[:, None]

        opt.add_inequality_mconstraint(constraints, 0.5 * settings.feasibility_tol / c_scale)
    opt.set_lower_bounds(z0 - settings.trust_radius)
    opt.set_upper_bounds(z0 + settings.trust_radius)
    opt.set_maxeval(settings.max_iter)
    if settings.ftol_rel:
        opt.set_ftol_rel(settings.ftol_rel)
    status, message = OptimizationStatus.FAILED, ""
    try:
        opt.optimize(z0.copy())
        code = opt.last_optimize_result()
        status = _STATUS.get(code, OptimizationStatus.FAILED)
        message = f"nlopt result code {code}"
    except nlopt.ForcedStop:
        status, message = OptimizationStatus.STOPPED, "stopped by the callback"
    except (nlopt.RoundoffLimited, RuntimeError, ValueError) as exc:
        status, message = OptimizationStatus.FAILED, f"nlopt stopped: {type(exc).__name__} {exc}"
    if best[0] is None:
        best[0] = ((True, float("inf")), z0, 0)
    z_best = torch.tensor(best[0][1], dtype=torch.float32)
    with torch.no_grad():
        ev = problem.evaluate(z_best)
    return problem.result(z_best, ev, settings.feasibility_tol, status=status, algorithm=method,
                          iterations=len(history), message=f"{message}; best at evaluation {best[0][2]}",
                          seconds=time.perf_counter() - t0, history=history, snapshots=snapshots)  # fmt: skip
