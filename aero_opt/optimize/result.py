"""One result type for every optimiser."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from aero_opt.checkpoint import allow_globals


class OptimizationStatus(str, enum.Enum):
    CONVERGED = "converged"  # a tolerance was met
    MAX_ITER = "max_iter"  # the iteration/evaluation budget ran out
    STOPPED = "stopped"  # stopped early (interrupted, or the optimiser was told to stop)
    FAILED = "failed"  # the optimiser reported a failure (e.g. a roundoff limit or a NaN)
    EVALUATED = "evaluated"  # no optimisation: the start itself, evaluated (see aero_opt.optimize.evaluate)


@dataclass
class OptimizationResult:
    """What an optimiser returns.

    Attributes:
        z: ``(d,)`` best feasible-or-least-violating latent code found.
        objective: Objective (without penalties) at ``z``.
        constraints: Per constraint name: max inequality value (<= 0 holds), penalty, weight, mode, holds.
        history: One dict per iteration (objective, cd, cl, penalty, total, per-constraint max value).
        snapshots: ``{iteration: (S, 2) surface}`` every few iterations (for shape-evolution plots).
    """

    status: OptimizationStatus
    algorithm: str
    iterations: int
    z: np.ndarray
    objective: float
    cd: float
    cl: float
    constraints: dict[str, dict] = field(default_factory=dict)
    message: str = ""
    seconds: float = 0.0
    history: list[dict] = field(default_factory=list)
    snapshots: dict[int, np.ndarray] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return all(c["holds"] for c in self.constraints.values())

    def constraint_table(self) -> str:
        """One line per constraint: name, max value, penalty, whether it holds."""
        if not self.constraints:
            return "no constraints"
        rows = [f"{'constraint':<26}{'max c(x)':>12}{'penalty':>12}  holds"]
        for name, c in self.constraints.items():
            rows.append(f"{name:<26}{c['max_value']:>12.3e}{c['penalty']:>12.3e}  {'yes' if c['holds'] else 'NO'}")
        return "\n".join(rows)

    def to_record(self) -> dict:
        """Everything, as JSON-able values (:meth:`from_record` gives it back)."""
        return {**self.summary(), "z": np.asarray(self.z, dtype=float).tolist(), "history": self.history,
                "snapshots": {str(k): np.asarray(v, dtype=float).tolist() for k, v in self.snapshots.items()}}  # fmt: skip

    @classmethod
    def from_record(cls, rec: dict) -> OptimizationResult:
        return cls(status=OptimizationStatus(rec["status"]), algorithm=rec["algorithm"], iterations=rec["iterations"],
                   z=np.asarray(rec["z"], dtype=np.float32), objective=rec["objective"], cd=rec["cd"], cl=rec["cl"],
                   constraints=rec["constraints"], message=rec["message"], seconds=rec["seconds"],
                   history=rec["history"], snapshots={int(k): np.asarray(v) for k, v in rec["snapshots"].items()})  # fmt: skip

    def summary(self) -> dict:
        return {"status": self.status.value, "algorithm": self.algorithm, "iterations": self.iterations,
                "objective": self.objective, "cd": self.cd, "cl": self.cl, "constraints": self.constraints,
                "feasible": self.feasible, "message": self.message, "seconds": self.seconds}  # fmt: skip


allow_globals(OptimizationResult, OptimizationStatus)
