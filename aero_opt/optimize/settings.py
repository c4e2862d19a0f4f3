"""Optimiser settings shared by every algorithm (one signature for Adam and nlopt)."""

from __future__ import annotations

from dataclasses import dataclass

from aero_opt.errors import ConfigError, OptimizationError


@dataclass(frozen=True)
class OptimizerSettings:
    """Attributes:
        algorithm: A registered optimizer (:mod:`aero_opt.optimize.backend`): ``adam`` (torch) or an nlopt gradient
            method (``LD_MMA``, ``LD_CCSAQ``, ``LD_SLSQP``, ``LD_LBFGS``), or a plug-in's.
        max_iter: Iterations (Adam steps; nlopt objective evaluations). Paper: up to 300.
        lr: Adam learning rate on z.
        ftol_rel: Stop when the objective changes less than this fraction (nlopt; Adam over 20 steps).
        trust_radius: nlopt box bounds z0 +- trust_radius on every latent component.
        snapshot_every: Keep the surface every so many iterations (Fig. 19 plots).
        feasibility_tol: A constraint holds when its max value is <= this (chord units).
        ks_rho: Sharpness of the KS aggregation of vector constraints for nlopt (see ``aggregate``).
    """

    algorithm: str = "adam"
    max_iter: int = 300
    lr: float = 5e-3
    ftol_rel: float = 0.0
    trust_radius: float = 1.0
    snapshot_every: int = 5
    feasibility_tol: float = 1e-4
    ks_rho: float = 1e5

    def __post_init__(self) -> None:
        from aero_opt.optimize.backend import OPTIMIZERS

        OPTIMIZERS.get(self.algorithm)  # an unknown name lists the valid choices
        if not isinstance(self.max_iter, int) or self.max_iter < 1:
            raise ConfigError(f"expected a positive integer for optimizer.max_iter (got {self.max_iter!r})")
        for key in ("lr", "trust_radius"):
            v = getattr(self, key)
            if not isinstance(v, (int, float)) or not v > 0:
                raise ConfigError(f"expected a positive number for optimizer.{key} (got {v!r})")
        if not isinstance(self.ftol_rel, (int, float)) or self.ftol_rel < 0:
            raise ConfigError(f"expected a non-negative number for optimizer.ftol_rel (got {self.ftol_rel!r})")


def native_optimizers() -> list[str]:
    """The registered optimizers that take native inequality constraints."""
    from aero_opt.optimize.backend import OPTIMIZERS

    return [n for n in OPTIMIZERS.names() if OPTIMIZERS.get(n).native_constraints]


def supports_native(algorithm: str) -> bool:
    from aero_opt.optimize.backend import OPTIMIZERS

    return OPTIMIZERS.get(algorithm).native_constraints


def native_mode_error(algorithm: str, where: str = "constraint") -> str:
    """The message for a native-mode constraint given to an optimiser without native constraints."""
    return (f"{where}: mode native needs an optimizer with native inequality constraints "
            f"({', '.join(native_optimizers())}); optimizer.algorithm is '{algorithm}': use mode: penalty")


def check_native_support(settings: OptimizerSettings, terms) -> None:
    """Refuse native-mode terms for an optimiser that cannot take them (never a silent penalty)."""
    if supports_native(settings.algorithm):
        return
    for t in terms:
        if t.mode == "native":
            raise OptimizationError(native_mode_error(settings.algorithm, f"constraint '{t.constraint.name}'"))
