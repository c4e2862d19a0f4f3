"""The ``Constraint`` interface: a differentiable geometric (or aerodynamic) requirement on the optimised shape."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from aero_opt.config_utils import is_number
from aero_opt.errors import ConfigError


@dataclass
class ConstraintContext:
    """What a constraint sees at one optimisation step.

    Attributes:
        surface: ``(S, 2)`` optimised surface vertices (differentiable in the latent code).
        initial: ``(S, 2)`` the initial (encoded) surface, vertex for vertex.
        prediction: The surrogate's :class:`~aero_opt.surrogate.base.Prediction` for ``surface`` (batch of one), if any.
    """

    surface: torch.Tensor
    initial: torch.Tensor
    prediction: Any = None


class Constraint(ABC):
    """A requirement c(x) <= 0 with a penalty form.

    Subclasses set ``name`` through ``@register_constraint``, declare their parameters with
    defaults in ``params`` (checked by :meth:`__init__`), and implement :meth:`values`.
    :meth:`penalty` defaults to the mean of the squared violations; constraints with a paper
    definition (Eq. 23-26) override it with that definition.
    """

    name: str = ""
    params: dict[str, Any] = {}
    needs_prediction: bool = False
    #: Raised when the constraint's definition changes: it enters the settings stamp of every study that uses
    #: the constraint (from 2 on), so neither an interrupted run nor a kept optimum of the former one resumes.
    revision: int = 1

    def __init__(self, **params: Any) -> None:
        unknown = sorted(set(params) - set(self.params))
        if unknown:
            raise ConfigError(f"constraint '{self.name}': unknown parameter(s) {unknown}; "
                              f"expected some of {sorted(self.params) or 'none'}")  # fmt: skip
        self.p = {**self.params, **params}
        self.validate()

    def validate(self) -> None:
        """Check ``self.p``; raise :class:`ConfigError` naming the parameter and value."""

    def _number(self, key: str, low: float | None = None, high: float | None = None) -> float:
        v = self.p[key]
        if not is_number(v):
            raise ConfigError(f"constraint '{self.name}': expected a number for {key} (got {v!r})")
        if (low is not None and v < low) or (high is not None and v > high):
            raise ConfigError(f"constraint '{self.name}': expected {key} in [{low}, {high}] (got {v!r})")
        return float(v)

    def _integer(self, key: str, low: int) -> int:
        v = self.p[key]
        if not isinstance(v, int) or isinstance(v, bool) or v < low:
            raise ConfigError(f"constraint '{self.name}': expected an integer >= {low} for {key} (got {v!r})")
        return v

    @abstractmethod
    def values(self, ctx: ConstraintContext) -> torch.Tensor:
        """Inequality values ``(m,)``; the constraint holds where every value is <= 0."""

    def penalty(self, ctx: ConstraintContext) -> torch.Tensor:
        """Scalar penalty, zero when the constraint holds."""
        return torch.relu(self.values(ctx)).pow(2).mean()

    def repair(self, surface: np.ndarray, outline: np.ndarray) -> np.ndarray:
        """The optimised surface ``(S, 2)`` moved, after optimisation, to where the constraint holds exactly;
        ``outline`` ``(P, 2)`` is the initial airfoil's dense outline. Penalty and interior methods end a
        little on the wrong side (``optimizer.feasibility_tol``); a constraint that can be met by a
        small geometric move says so here. Default: unchanged."""
        return surface

    def describe(self) -> str:
        args = ", ".join(f"{k}={v}" for k, v in self.p.items())
        return f"{self.name}({args})"
