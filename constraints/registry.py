"""Constraints registered by the names study YAML files use (``@register_constraint("area")``).

Third-party packages add constraints through the ``aero_opt.constraints`` entry-point group:
each entry point names a module (or object) whose import registers its constraints.
"""

from __future__ import annotations

import pkgutil

from aero_opt.errors import ConfigError
from aero_opt.registry import Registry
from constraints.base import Constraint

ENTRY_POINT_GROUP = "aero_opt.constraints"


def _builtin_modules() -> list[str]:
    import constraints.builtin as builtin

    return [f"constraints.builtin.{m.name}" for m in pkgutil.iter_modules(builtin.__path__)]


def _check(name: str, cls) -> None:
    if not (isinstance(cls, type) and issubclass(cls, Constraint)):
        raise ConfigError(f"@register_constraint('{name}') must decorate a Constraint subclass")


CONSTRAINTS: Registry[type[Constraint]] = Registry("constraint", _builtin_modules, ENTRY_POINT_GROUP, _check)


def register_constraint(name: str):
    """Class decorator registering a :class:`Constraint` under its YAML ``name``; a second registration fails."""
    return CONSTRAINTS.register_class(name)


def constraint_names() -> list[str]:
    return sorted(CONSTRAINTS.names())


def constraint_class(name: str) -> type[Constraint]:
    return CONSTRAINTS.get(name)


def build_constraint(name: str, **params) -> Constraint:
    return constraint_class(name)(**params)
