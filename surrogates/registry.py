"""Surrogates registered by the names study YAML files use (``gcnn``, ``neuralfoil``, ``openfoam``)."""

from __future__ import annotations

from collections.abc import Callable

from aero_opt.errors import ConfigError
from aero_opt.registry import Registry
from surrogates.base import Surrogate

ENTRY_POINT_GROUP = "aero_opt.surrogates"
SURROGATES: Registry[Callable[..., Surrogate]] = Registry(
    "surrogate", ("surrogates.gcnn.surrogate", "surrogates.neuralfoil.surrogate", "surrogates.openfoam.surrogate"),
    ENTRY_POINT_GROUP)  # fmt: skip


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
