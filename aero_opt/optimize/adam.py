"""torch Adam on the latent code (paper Sec. IV.D: Adam, up to 300 iterations)."""

from __future__ import annotations

import time

import torch

from aero_opt.optimize.backend import Callback, Optimizer, Progress, register_optimizer
from aero_opt.optimize.problem import DesignProblem, as_numpy, rank_key
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus
from aero_opt.optimize.settings import OptimizerSettings, check_native_support


def _is_adam_state(state: dict | None) -> bool:
    """A resume state this back-end wrote (older files have no ``optimizer`` key, nlopt's had ``nlopt``)."""
    return bool(state) and state.get("optimizer", "nlopt" if state.get("nlopt") else "adam") == "adam"


@register_optimizer("adam")
class Adam(Optimizer):
    """torch Adam on ``total`` (objective + penalties) at ``settings.lr``; native-mode constraints are refused.

    Resume state: ``z``, ``optim`` (Adam's moments), ``iteration``, ``history``, ``snapshots`` and ``best``,
    so a resumed run takes the same steps as an unbroken one.
    """

    def minimize(self, problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor | None = None,
                 callback: Callback | None = None, resume: dict | None = None) -> OptimizationResult:  # fmt: skip
        return minimize_adam(problem, settings, start, resume if _is_adam_state(resume) else None, callback)


def minimize_adam(problem: DesignProblem, settings: OptimizerSettings, z_start: torch.Tensor | None = None,
                  state: dict | None = None, callback: Callback | None = None) -> OptimizationResult:  # fmt: skip
    """Adam steps on ``total``; ``state`` (a :class:`Progress` resume state) resumes."""
    check_native_support(settings, problem.terms)
    t0 = time.perf_counter()
    z = (z_start if z_start is not None else problem.z0).detach().clone().float().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=settings.lr)
    history: list[dict] = []
    snapshots: dict = {}
    start = 0
    if state:
        with torch.no_grad():
            z.copy_(torch.as_tensor(state["z"]))
        opt.load_state_dict(state["optim"])
        start, history, snapshots = state["iteration"], list(state["history"]), dict(state.get("snapshots", {}))
        best = state.get("best")
    status, message = OptimizationStatus.MAX_ITER, f"{settings.max_iter} iterations"
    if not state:
        best = None
    for it in range(start, settings.max_iter + 1):
        ev = problem.evaluate(z)
        loss = ev.total
        rec = problem.record(it, ev)
        history.append(rec)
        if it % settings.snapshot_every == 0 or it == settings.max_iter:
            snapshots[it] = as_numpy(ev.surface)
        key = rank_key(ev, settings.feasibility_tol)
        if best is None or key < best[0]:
            best = (key, z.detach().clone(), it)
        if it == settings.max_iter:
            break
        if settings.ftol_rel and len(history) > 20:
            old = history[-21]["total"]
            if abs(old - rec["total"]) <= settings.ftol_rel * abs(old):
                status, message = OptimizationStatus.CONVERGED, f"total changed < {settings.ftol_rel:g} over 20 steps"
                break
        opt.zero_grad()
        loss.backward()
        if not torch.isfinite(z.grad).all():
            status, message = OptimizationStatus.FAILED, f"non-finite gradient at iteration {it}"
            break
        opt.step()
        def resume_state(it=it + 1, best=best) -> dict:
            return {"optimizer": "adam", "z": z.detach().cpu().clone(), "optim": opt.state_dict(), "iteration": it,
                    "history": history, "snapshots": snapshots, "best": best}  # fmt: skip

        if callback is not None and callback(Progress(it + 1, history, resume_state)):
            status, message = OptimizationStatus.STOPPED, f"stopped at iteration {it + 1}"
            break
    z_best = best[1]
    with torch.no_grad():
        ev = problem.evaluate(z_best)
    return problem.result(z_best, ev, settings.feasibility_tol, status=status, algorithm="adam",
                          iterations=len(history) - 1, message=f"{message}; best at iteration {best[2]}",
                          seconds=time.perf_counter() - t0, history=history, snapshots=snapshots)  # fmt: skip
