"""The outcome of one CFD run."""

from __future__ import annotations

import enum
import json
from dataclasses import asdict, dataclass, field

import numpy as np


class CFDStatus(str, enum.Enum):
    CONVERGED = "converged"  # Cd settled (or the solver's residual control stopped it)
    MAX_ITER = "max_iter"  # reached the iteration cap without settling
    FAILED = "failed"  # diverged, NaN, solver error, bad mesh or wall-time limit


@dataclass
class CFDResult:
    """Coefficients, surface pressure and histories of one run.

    Attributes:
        cp: ``(S,)`` pressure coefficient at the airfoil surface vertices, in mesh surface order.
        p_surface: ``(S,)`` static pressure there (Pa for euler, kinematic for rans).
        history: ``Time``/``Cd``/``Cl``/``Cm`` arrays of the forceCoeffs output.
        residuals: initial residual per iteration of each solved field.
    """

    status: CFDStatus
    case: str
    conditions: dict
    cd: float = float("nan")
    cl: float = float("nan")
    cm: float = float("nan")
    iterations: int = 0
    wall_time: float = 0.0
    reason: str = ""
    log_tail: str = ""
    openfoam: str = "unknown"
    n_proc: int = 1
    case_dir: str | None = None
    cp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    p_surface: np.ndarray = field(default_factory=lambda: np.zeros(0))
    history: dict = field(default_factory=dict)
    residuals: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status != CFDStatus.FAILED

    def summary(self) -> dict:
        """JSON-serialisable summary without the long arrays."""
        d = asdict(self)
        d["status"] = self.status.value
        for key in ("cp", "p_surface", "history", "residuals"):
            d.pop(key)
        return d

    def to_json(self) -> str:
        d = self.summary()
        d["cp"] = np.asarray(self.cp).tolist()
        d["p_surface"] = np.asarray(self.p_surface).tolist()
        return json.dumps(d, indent=2, allow_nan=True)

    @classmethod
    def from_json(cls, text: str) -> "CFDResult":
        d = json.loads(text)
        d["status"] = CFDStatus(d["status"])
        d["cp"] = np.asarray(d.get("cp", []), dtype=float)
        d["p_surface"] = np.asarray(d.get("p_surface", []), dtype=float)
        return cls(**d)
