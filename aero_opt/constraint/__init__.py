"""The ``Constraint`` interface and its registry: differentiable requirements on the optimised shape.

Implementations live outside the core (the project's own in ``constraints/builtin``) and register through
the ``aero_opt.constraints`` entry-point group.
"""

from aero_opt.constraint.base import Constraint, ConstraintContext
from aero_opt.constraint.registry import build_constraint, constraint_class, constraint_names, register_constraint

__all__ = ["Constraint", "ConstraintContext", "build_constraint", "constraint_class", "constraint_names",
           "register_constraint"]  # fmt: skip
