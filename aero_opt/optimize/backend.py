"""The ``Optimizer`` interface and its registry: one ``minimize`` for every back-end.

A back-end registers by the name ``optimizer.algorithm`` gives in a study YAML (``adam``, ``LD_MMA``, ...).
The built-in ones (:mod:`aero_opt.optimize.adam`, :mod:`aero_opt.optimize.nlopt_backend`) are loaded first;
a third party's register through the ``aero_opt.optimizers`` entry-point group. Each back-end owns its
resume state: what :meth:`Progress.resume_state` returns, it takes back as ``resume``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from aero_opt.registry import Registry, subclass_check

if TYPE_CHECKING:
    from aero_opt.optimize.problem import DesignProblem
    from aero_opt.optimize.result import OptimizationResult
    from aero_opt.optimize.settings import OptimizerSettings

ENTRY_POINT_GROUP = "aero_opt.optimizers"


@dataclass
class Progress:
    """What a back-end reports after each iteration.

    Attributes:
        iteration: Iterations done so far (Adam steps; objective evaluations for nlopt).
        history: One record per evaluation (``iteration``, ``cd``, ``cl``, ``objective``, ``total``, ...).
        resume_state: Builds the back-end's resume state, a dict of tensors and plain data for
            :func:`aero_opt.checkpoint.load_checkpoint` (called only when the caller saves one).
    """

    iteration: int
    history: list[dict]
    resume_state: Callable[[], dict]


Callback = Callable[[Progress], bool]
"""Called after each iteration; returning True stops the optimiser (status ``stopped``)."""


class Optimizer(ABC):
    """A minimiser of a :class:`~aero_opt.optimize.problem.DesignProblem` over the latent code.

    Attributes:
        name: The registry name (``optimizer.algorithm``).
        native_constraints: Whether it takes ``mode: native`` constraints as true inequality constraints;
            one that does not must refuse them (:func:`~aero_opt.optimize.settings.check_native_support`).
    """

    name: str = ""
    native_constraints: bool = False

    @abstractmethod
    def minimize(self, problem: DesignProblem, settings: OptimizerSettings, start: torch.Tensor | None = None,
                 callback: Callback | None = None, resume: dict | None = None) -> OptimizationResult:  # fmt: skip
        """Minimise ``problem`` from ``start`` ``(d,)`` (default ``problem.z0``), or from ``resume`` (a state
        this back-end's :class:`Progress` gave; a state of another back-end is ignored). The result is the
        best point met: the feasible one of least objective, else the least violation."""


OPTIMIZERS: Registry[type[Optimizer]] = Registry(
    "optimizer", ("aero_opt.optimize.adam", "aero_opt.optimize.nlopt_backend"), ENTRY_POINT_GROUP,
    subclass_check(Optimizer, "register_optimizer"))  # fmt: skip


def register_optimizer(name: str):
    """Class decorator registering an :class:`Optimizer` under ``name``; a second registration fails."""
    return OPTIMIZERS.register_class(name)


def optimizer_names() -> list[str]:
    """Registered names, sorted."""
    return sorted(OPTIMIZERS.names())


def get_optimizer(name: str) -> Optimizer:
    """The back-end registered as ``name``; an unknown name lists the valid choices."""
    return OPTIMIZERS.get(name)()
