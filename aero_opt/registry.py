"""One registry type for everything users name in YAML files and on the command line.

Templates, surrogates and constraints are each a :class:`Registry`: a decorator registers an
entry under its YAML name, a second registration of the same name fails, and an unknown name
gets an error that lists the valid choices. Built-in entries are imported lazily (``builtins``)
and third-party packages add entries through an entry-point group.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from importlib.metadata import entry_points
from typing import Generic, TypeVar

from aero_opt.errors import ConfigError

T = TypeVar("T")


def subclass_check(base: type, decorator: str) -> Callable[[str, object], None]:
    """A :class:`Registry` ``check`` that admits subclasses of ``base`` only; the error names the decorator,
    e.g. ``@register_constraint('x') must decorate a Constraint subclass``."""
    article = "an" if base.__name__[0] in "AEIOU" else "a"

    def check(name: str, cls) -> None:
        if not (isinstance(cls, type) and issubclass(cls, base)):
            raise ConfigError(f"@{decorator}('{name}') must decorate {article} {base.__name__} subclass")

    return check


class Registry(Generic[T]):
    """Named entries of one kind.

    Args:
        kind: What the entries are, for messages (``"constraint"``).
        builtins: Modules imported before the first lookup; importing them registers the built-ins.
        entry_point_group: Entry-point group whose entries are loaded after the built-ins.
        check: Optional validation of a new entry; raises :class:`ConfigError` when it is unfit.
    """

    def __init__(self, kind: str, builtins: Iterable[str] | Callable[[], Iterable[str]] = (),
                 entry_point_group: str | None = None, check: Callable[[str, T], None] | None = None) -> None:  # fmt: skip
        self.kind = kind
        self.entry_point_group = entry_point_group
        self._builtins = builtins
        self._check = check
        self._entries: dict[str, T] = {}
        self._meta: dict[str, dict] = {}
        self._loaded = False
        self._loading = False

    # ------------------------------------------------------------ registration
    def register(self, name: str, **meta) -> Callable[[T], T]:
        """Decorator registering an entry under ``name`` (extra keywords are kept as metadata)."""

        def wrap(entry: T) -> T:
            self.add(name, entry, **meta)
            return entry

        return wrap

    def register_class(self, name: str) -> Callable[[T], T]:
        """Class decorator: register the class under ``name`` and set its ``name`` attribute to it."""

        def wrap(cls: T) -> T:
            self.add(name, cls)
            cls.name = name
            return cls

        return wrap

    def add(self, name: str, entry: T, **meta) -> None:
        if not isinstance(name, str) or not name:
            raise ConfigError(f"a {self.kind} needs a non-empty string name (got {name!r})")
        if name in self._entries:
            owner = getattr(self._entries[name], "__module__", "?")
            raise ConfigError(f"{self.kind} '{name}' is already registered (by {owner})")
        if self._check is not None:
            self._check(name, entry)
        self._entries[name] = entry
        self._meta[name] = meta

    # ------------------------------------------------------------------ lookup
    def _load(self) -> None:
        if self._loaded or self._loading:
            return
        self._loading = True
        try:
            mods = self._builtins() if callable(self._builtins) else self._builtins
            for mod in mods:
                importlib.import_module(mod)
            if self.entry_point_group:
                for ep in entry_points(group=self.entry_point_group):
                    if ep.name not in self._entries:
                        ep.load()
        finally:
            self._loading = False
        self._loaded = True

    def names(self) -> list[str]:
        """Registered names in registration order."""
        self._load()
        return list(self._entries)

    def get(self, name: str) -> T:
        """The entry for ``name``; an unknown name lists the valid choices."""
        self._load()
        if name not in self._entries:
            if not self._entries and self.entry_point_group:
                raise ConfigError(f"unknown {self.kind} '{name}': no {self.kind} is registered in the entry-point group "
                                  f"'{self.entry_point_group}'; install the project ('pip install -e .') to declare its own")
            raise ConfigError(f"unknown {self.kind} '{name}'; choose one of: {', '.join(sorted(self._entries))}")
        return self._entries[name]

    def meta(self, name: str) -> dict:
        self.get(name)
        return dict(self._meta[name])

    def __contains__(self, name: object) -> bool:
        self._load()
        return name in self._entries
