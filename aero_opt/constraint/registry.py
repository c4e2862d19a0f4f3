"""Constraints registered by the names study YAML files use (``@register_constraint("area")``).

Every constraint, built in or not, is found through the ``aero_opt.constraints`` entry-point group: each
entry point names a module (or object) whose import registers its constraints (the project's own
``pyproject.toml`` declares its built-ins there, as a third party's package would).
"""

from __future__ import annotations

from aero_opt.constraint.base import Constraint
from aero_opt.registry import Registry, subclass_check

ENTRY_POINT_GROUP = "aero_opt.constraints"


CONSTRAINTS: Registry[type[Constraint]] = Registry("constraint", entry_point_group=ENTRY_POINT_GROUP,
                                                   check=subclass_check(Constraint, "register_constraint"))


def register_constraint(name: str):
    """Class decorator registering a :class:`Constraint` under its YAML ``name``; a second registration fails."""
    return CONSTRAINTS.register_class(name)


def constraint_names() -> list[str]:
    return sorted(CONSTRAINTS.names())


def constraint_class(name: str) -> type[Constraint]:
    return CONSTRAINTS.get(name)


def build_constraint(name: str, **params) -> Constraint:
    return constraint_class(name)(**params)
