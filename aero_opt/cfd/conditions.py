"""Flow conditions and solver controls of the two shipped cases (``euler`` and ``rans``)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from aero_opt.config_utils import is_number
from aero_opt.errors import ConfigError

GAMMA = 1.4
R_AIR = 8314.462618 / 28.9644  # J/(kg K), matches molWeight in the Euler template
CP_AIR = 1004.71


@dataclass(frozen=True)
class SolverControls:
    """When to stop and how to run.

    Attributes:
        max_iter: Iteration cap (the case's ``endTime``).
        min_iter: No convergence test before this many iterations.
        window: Iterations over which Cd must have settled.
        cd_tol: Settled when (max - min) of Cd over ``window`` is below ``cd_tol * |mean Cd|``...
        cd_abs_tol: ...or below this absolute value, whichever is larger. A relative tolerance alone is
            hardest to meet where Cd is smallest: 1 % of a Cd of 0.002 asks the oscillation to stay
            within 0.2 drag counts, so low-drag optima would run to the cap. 0 keeps the relative test only.
        drift_tol: With a positive value, settled also needs the mean of the window's second half within
            ``drift_tol`` times the mean of its first half's (:mod:`aero_opt.cfd.convergence`). 0: band only.
        cycle_after: From this iteration on, a run whose band stays too wide while its mean holds still
            (within the drift tolerance) is stopped as ``oscillating`` (a limit cycle). 0: never.
        trend_tol: With a positive value, a run also settles when the window's trend projects its final Cd
            within ``trend_tol`` times its mean (:func:`aero_opt.cfd.convergence.trend`); its Cd is that
            projection. 0: never.
        wall_time: Seconds after which the run is stopped and reported failed.
        n_proc: MPI processes (1 runs serially).
        write_interval: Iterations between field writes (the last one is always written).
    """

    max_iter: int
    min_iter: int
    window: int
    cd_tol: float
    cd_abs_tol: float = 0.0
    drift_tol: float = 0.0
    cycle_after: int = 0
    trend_tol: float = 0.0
    wall_time: float = 3600.0
    n_proc: int = 1
    write_interval: int = 5000

    def __post_init__(self) -> None:
        for key in ("max_iter", "min_iter", "window", "n_proc", "write_interval"):
            v = getattr(self, key)
            if not isinstance(v, int) or v < 1:
                raise ConfigError(f"expected a positive integer for controls.{key} (got {v!r})")
        if not (self.cd_tol > 0):
            raise ConfigError(f"expected a positive number for controls.cd_tol (got {self.cd_tol!r})")
        for key in ("cd_abs_tol", "drift_tol", "trend_tol"):
            if not (getattr(self, key) >= 0):
                raise ConfigError(f"expected a number >= 0 for controls.{key} (got {getattr(self, key)!r})")
        if not isinstance(self.cycle_after, int) or isinstance(self.cycle_after, bool) or self.cycle_after < 0:
            raise ConfigError(f"expected an integer >= 0 for controls.cycle_after (got {self.cycle_after!r})")
        if not (self.wall_time > 0):
            raise ConfigError(f"expected a positive number of seconds for controls.wall_time (got {self.wall_time!r})")


def _direction_entries(alpha_deg: float) -> dict[str, float]:
    a = math.radians(alpha_deg)
    return {"drag_x": math.cos(a), "drag_y": math.sin(a), "lift_x": -math.sin(a), "lift_y": math.cos(a)}


@dataclass(frozen=True)
class EulerConditions:
    """Inviscid transonic flow for ``rhoCentralFoam`` (default: ADODG case 1, Mach 0.85, alpha 0)."""

    mach: float = 0.85
    alpha: float = 0.0
    p_inf: float = 1.0e5
    t_inf: float = 300.0
    case: str = field(default="euler", init=False)

    def __post_init__(self) -> None:
        if not (0.0 < self.mach < 5.0):
            raise ConfigError(f"expected a Mach number in (0, 5) for mach (got {self.mach!r})")
        if not (-30.0 <= self.alpha <= 30.0):
            raise ConfigError(f"expected an angle of attack in [-30, 30] degrees (got {self.alpha!r})")

    @property
    def u_inf(self) -> float:
        return self.mach * math.sqrt(GAMMA * R_AIR * self.t_inf)

    @property
    def rho_inf(self) -> float:
        return self.p_inf / (R_AIR * self.t_inf)

    @property
    def dynamic_pressure(self) -> float:
        return 0.5 * self.rho_inf * self.u_inf**2

    def substitutions(self) -> dict[str, float]:
        a = math.radians(self.alpha)
        return {"ux": self.u_inf * math.cos(a), "uy": self.u_inf * math.sin(a), "p_inf": self.p_inf,
                "t_inf": self.t_inf, "rho_inf": self.rho_inf, "u_inf": self.u_inf, "max_co": 0.2,
                "rdeltat_smoothing": 1.0, **_direction_entries(self.alpha)}  # fmt: skip

    @staticmethod
    def default_controls() -> SolverControls:
        # Measured (shared notes): Cd oscillates with a period of 8-9k iterations and is within
        # 1 % of its final value after about 25k iterations. The 1-count floor lets low-drag shapes
        # (Cd near 0.002-0.02) settle instead of running to the cap: in the first 199 dataset runs, all 8
        # capped runs had Cd below 0.02.
        return SolverControls(max_iter=60_000, min_iter=12_000, window=9_000, cd_tol=0.01, cd_abs_tol=1e-4)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class RansConditions:
    """Incompressible k-omega SST flow for ``simpleFoam`` (default Re 1e5)."""

    reynolds: float = 1.0e5
    alpha: float = 0.0
    u_inf: float = 1.0
    turbulence_intensity: float = 0.0032  # gives k = 1.5e-5 at U = 1 m/s (notes)
    case: str = field(default="rans", init=False)

    def __post_init__(self) -> None:
        if not (1e3 <= self.reynolds <= 1e8):
            raise ConfigError(f"expected a Reynolds number in [1e3, 1e8] (got {self.reynolds!r})")
        if not (-30.0 <= self.alpha <= 30.0):
            raise ConfigError(f"expected an angle of attack in [-30, 30] degrees (got {self.alpha!r})")

    @property
    def dynamic_pressure(self) -> float:
        return 0.5 * self.u_inf**2  # kinematic pressure, rho = 1

    def substitutions(self) -> dict[str, float]:
        a = math.radians(self.alpha)
        k = 1.5 * (self.turbulence_intensity * self.u_inf) ** 2
        return {"ux": self.u_inf * math.cos(a), "uy": self.u_inf * math.sin(a), "u_inf": self.u_inf,
                "nu": self.u_inf * 1.0 / self.reynolds, "k_inf": k, "omega_inf": 1.5 * self.u_inf,
                "residual_p": 1e-6, "residual_u": 1e-7, **_direction_entries(self.alpha)}  # fmt: skip

    @staticmethod
    def default_controls() -> SolverControls:
        return SolverControls(max_iter=3_000, min_iter=400, window=200, cd_tol=1e-3, write_interval=1000)

    def to_dict(self) -> dict:
        return asdict(self)


Conditions = EulerConditions | RansConditions
CASES = ("euler", "rans")


def make_conditions(case: str, **kwargs) -> Conditions:
    """Conditions for ``case`` from keyword values (unknown keys are rejected)."""
    cls = {"euler": EulerConditions, "rans": RansConditions}.get(case)
    if cls is None:
        raise ConfigError(f"unknown CFD case '{case}'; choose one of: {', '.join(CASES)}")
    fields = {f for f in cls.__dataclass_fields__ if f != "case"}
    unknown = set(kwargs) - fields
    if unknown:
        raise ConfigError(f"unknown setting(s) {sorted(unknown)} for case '{case}'; expected some of {sorted(fields)}")
    for key, value in kwargs.items():
        if not is_number(value):
            raise ConfigError(f"expected a number for {case} condition {key} (got {value!r})")
    return cls(**{k: float(v) for k, v in kwargs.items()})
