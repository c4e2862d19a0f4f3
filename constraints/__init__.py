"""Differentiable constraints, one small file each in ``constraints/builtin``, registered by their YAML names.

Add one: copy ``docs/adding-a-constraint.md``'s example into a file of your own package, decorate the
class with ``@register_constraint("my_name")`` and expose the module through the
``aero_opt.constraints`` entry-point group (or drop the file into ``constraints/builtin``).
"""

from aero_opt.constraint import (
           Constraint,
           ConstraintContext,
           build_constraint,
           constraint_class,
           constraint_names,
           register_constraint,
)

__all__ = ["Constraint", "ConstraintContext", "build_constraint", "constraint_class", "constraint_names",
           "register_constraint"]  # fmt: skip
