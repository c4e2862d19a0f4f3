"""Surrogates registered by the names study YAML files use (``gcnn``, ``neuralfoil``, ``openfoam``).

Every surrogate, built in or not, is found through the ``aero_opt.surrogates`` entry-point group: each
entry point names a module whose import registers its surrogates (the project's own ``pyproject.toml``
declares its built-ins there, as a third party's package would).
"""

from __future__ import annotations

from collections.abc import Callable

from aero_opt.errors import ConfigError
from aero_opt.registry import Registry
from aero_opt.surrogate.base import Surrogate

ENTRY_POINT_GROUP = "aero_opt.surrogates"
SURROGATES: Registry[Callable[..., Surrogate]] = Registry("surrogate", entry_point_group=ENTRY_POINT_GROUP)


def register_surrogate(name: str):
    """Class decorator: register a :class:`Surrogate` factory under ``name``; a second registration fails."""
    return SURROGATES.register_class(name)


def surrogate_names() -> list[str]:
    return sorted(SURROGATES.names())


def surrogate_class(name: str) -> Callable[..., Surrogate]:
    """The registered factory for ``name``; an unknown name lists the valid choices."""
    return SURROGATES.get(name)


def build_surrogate(name: str, **options) -> Surrogate:
    """Build the surrogate ``name`` with its options (e.g. ``checkpoint`` for ``gcnn``)."""
    cls = surrogate_class(name)
    try:
        return cls(**options)
    except TypeError as exc:
        raise ConfigError(f"surrogate '{name}': bad options {sorted(options)} ({exc})") from None
