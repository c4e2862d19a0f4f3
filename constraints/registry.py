"""Constraints registered by the names study YAML files use (``@register_constraint("area")``).

Third-party packages add constraints through the ``aero_opt.constraints`` entry-point group:
each entry point names a module (or object) whose import registers its constraints.
"""

from __future__ import annotations

import importlib
import pkgutil
from importlib.metadata import entry_points

from aero_opt.errors import ConfigError
from constraints.base import Constraint

ENTRY_POINT_GROUP = "aero_opt.constraints"
_REGISTRY: dict[str, type[Constraint]] = {}
_loaded = False


def register_constraint(name: str):
    """Class decorator registering a :class:`Constraint` under its YAML ``name``; a second registration fails."""

    def wrap(cls: type[Constraint]) -> type[Constraint]:
        if name in _REGISTRY:
            raise ConfigError(f"constraint '{name}' is already registered (by {_REGISTRY[name].__module__})")
        if not (isinstance(cls, type) and issubclass(cls, Constraint)):
            raise ConfigError(f"@register_constraint('{name}') must decorate a Constraint subclass")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return wrap


def _load() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    import constraints.builtin as builtin

    for mod in pkgutil.iter_modules(builtin.__path__):
        importlib.import_module(f"constraints.builtin.{mod.name}")
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        ep.load()


def constraint_names() -> list[str]:
    _load()
    return sorted(_REGISTRY)


def constraint_class(name: str) -> type[Constraint]:
    _load()
    if name not in _REGISTRY:
        raise ConfigError(f"unknown constraint '{name}'; choose one of: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name]


def build_constraint(name: str, **params) -> Constraint:
    return constraint_class(name)(**params)
