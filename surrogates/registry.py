"""Surrogates registered by the names study YAML files use (``gcnn``, ``neuralfoil``, ``openfoam``)."""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import entry_points

from aero_opt.errors import ConfigError
from surrogates.base import Surrogate

ENTRY_POINT_GROUP = "aero_opt.surrogates"
_REGISTRY: dict[str, Callable[..., Surrogate]] = {}
_plugins_loaded = False


def register_surrogate(name: str):
    """Class decorator: register a :class:`Surrogate` factory under ``name``; a second registration fails."""

    def wrap(cls):
        if name in _REGISTRY:
            raise ConfigError(f"surrogate '{name}' is already registered (by {_REGISTRY[name].__module__})")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return wrap


def _load_builtins_and_plugins() -> None:
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    import surrogates.gcnn.surrogate
    import surrogates.neuralfoil.surrogate
    import surrogates.openfoam.surrogate  # noqa: F401 - registers "openfoam"

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name not in _REGISTRY:
            ep.load()


def surrogate_names() -> list[str]:
    _load_builtins_and_plugins()
    return sorted(_REGISTRY)


def surrogate_class(name: str) -> Callable[..., Surrogate]:
    """The registered factory for ``name``; an unknown name lists the valid choices."""
    _load_builtins_and_plugins()
    if name not in _REGISTRY:
        raise ConfigError(f"unknown surrogate '{name}'; choose one of: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name]


def build_surrogate(name: str, **options) -> Surrogate:
    """Build the surrogate ``name`` with its options (e.g. ``checkpoint`` for ``gcnn``)."""
    cls = surrogate_class(name)
    try:
        return cls(**options)
    except TypeError as exc:
        raise ConfigError(f"surrogate '{name}': bad options {sorted(options)} ({exc})") from None
