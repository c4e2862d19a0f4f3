"""The ``Surrogate`` interface and its registry: surface mesh plus flow conditions -> pressure, Cd, Cl.

Implementations live outside the core (the project's own in ``surrogates/``) and register through the
``aero_opt.surrogates`` entry-point group.
"""

from aero_opt.surrogate.base import FlowConditions, Prediction, Surrogate, as_batch
from aero_opt.surrogate.registry import build_surrogate, register_surrogate, surrogate_class, surrogate_names

__all__ = ["FlowConditions", "Prediction", "Surrogate", "as_batch", "build_surrogate", "register_surrogate",
           "surrogate_class", "surrogate_names"]  # fmt: skip
