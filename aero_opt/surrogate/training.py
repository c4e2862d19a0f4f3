"""The ``SurrogateTrainer`` interface: how a surrogate kind learns from a CFD sample store.

The SBO loop and ``aero-opt train-surrogate`` retrain a surrogate through it; trainers register by name
(``gcnn``) in the ``aero_opt.trainers`` entry-point group, as surrogates do in theirs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path

from aero_opt.registry import Registry, subclass_check

ENTRY_POINT_GROUP = "aero_opt.trainers"


class SurrogateTrainer(ABC):
    """Trains checkpoints that the registered surrogate :attr:`surrogate` loads (option ``checkpoint``).

    Attributes:
        name: The registry name (set by :func:`register_trainer`).
        surrogate: The registry name of the surrogate its checkpoints are for.
    """

    name: str = ""
    surrogate: str = ""

    @abstractmethod
    def check_config(self, path: str | Path) -> None:
        """Read and validate a training config file; raise :class:`ConfigError` naming the file and field."""

    @abstractmethod
    def train(self, config: str | Path, out: str | Path, data: str | Path | None = None, epochs: int = 0,
              progress: bool = True, jobs: int = 1, **options) -> Path | None:  # fmt: skip
        """Train (or resume) into ``out`` from the config file ``config``, on ``data`` (a sample store; default:
        the config's) for ``epochs`` (0: the config's); returns the checkpoint, or ``None`` while a part that
        ``options`` left out is still to train. ``options`` are the trainer's own (e.g. ``member``)."""


TRAINERS: Registry[type[SurrogateTrainer]] = Registry("surrogate trainer", entry_point_group=ENTRY_POINT_GROUP,
                                                      check=subclass_check(SurrogateTrainer, "register_trainer"))  # fmt: skip


def register_trainer(name: str):
    """Class decorator registering a :class:`SurrogateTrainer` under ``name``; a second registration fails."""
    return TRAINERS.register_class(name)


def trainer_names() -> list[str]:
    return sorted(TRAINERS.names())


def build_trainer(name: str) -> SurrogateTrainer:
    """The trainer registered as ``name``; an unknown name lists the valid choices."""
    return TRAINERS.get(name)()
