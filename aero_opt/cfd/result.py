"""The outcome of one CFD run."""

from __future__ import annotations

import enum
import json
from dataclasses import dataclass, field, fields

import numpy as np

_ARRAYS = ("cp", "p_surface", "history", "residuals")


class CFDStatus(str, enum.Enum):
    CONVERGED = "converged"  # Cd settled (or the solver's residual control stopped it)
    OSCILLATING = "oscillating"  # a limit cycle: Cd's mean holds still, its band does not narrow
    MAX_ITER = "max_iter"  # reached the iteration cap without settling (capped)
    FAILED = "failed"  # diverged, NaN, solver error, bad mesh or wall-time limit


@dataclass
class CFDResult:
    """Coefficients, surface pressure and histories of one run.

    Attributes:
        cp: ``(S,)`` pressure coefficient at the airfoil surface vertices, in mesh surface order.
        p_surface: ``(S,)`` static pressure there (Pa for euler, kinematic for rans).
        cp_basis: What ``cp`` and ``p_surface`` are: the last iteration's, or (a settled Euler run) the mean of
            the wall pressure sampled over the window the verdict's Cd averages.
        history: ``Time``/``Cd``/``Cl``/``Cm`` arrays of the forceCoeffs output.
        residuals: initial residual per iteration of each solved field.
    """

    status: CFDStatus
    case: str
    conditions: dict
    cd: float = float("nan")
    cl: float = float("nan")
    cm: float = float("nan")
    cd_band: float = float("nan")
    iterations: int = 0
    wall_time: float = 0.0
    reason: str = ""
    log_tail: str = ""
    openfoam: str = "unknown"
    n_proc: int = 1
    case_dir: str | None = None
    cp_basis: str = "last iteration"
    cp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    p_surface: np.ndarray = field(default_factory=lambda: np.zeros(0))
    history: dict = field(default_factory=dict)
    residuals: dict = field(default_factory=dict)
    cell_fields: dict = field(default_factory=dict, repr=False)  # final cell fields when asked for; not serialised

    @property
    def ok(self) -> bool:
        return self.status != CFDStatus.FAILED

    def summary(self) -> dict:
        """JSON-serialisable summary without the long arrays."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "cell_fields"}
        d = json.loads(json.dumps({k: v for k, v in d.items() if k not in _ARRAYS}, default=str))
        d["status"] = self.status.value
        return d

    def to_json(self) -> str:
        d = self.summary()
        d["cp"] = np.asarray(self.cp).tolist()
        d["p_surface"] = np.asarray(self.p_surface).tolist()
        return json.dumps(d, indent=2, allow_nan=True)

    @classmethod
    def from_json(cls, text: str) -> CFDResult:
        d = json.loads(text)
        d["status"] = CFDStatus(d["status"])
        d["cp"] = np.asarray(d.get("cp", []), dtype=float)
        d["p_surface"] = np.asarray(d.get("p_surface", []), dtype=float)
        return cls(**d)
