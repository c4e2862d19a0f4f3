"""Trust-region pieces of the SBO loop: the region (a bound on surface displacement from the incumbent),
its update from the ratio of actual to predicted improvement, and the optimistic bound whose optima join
the surrogate's optimum in CFD.

The region is measured on the surface, not the latent code: a radius of 0.004 c means no surface vertex
moves more than 0.004 chords from the incumbent's, whatever the representation. Every function takes
the design surface ``z (d,) -> (S, 2)`` of the study (decoded shape plus the initial airfoil's residual).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import torch

from aero_opt.config_utils import dataclass_from_mapping
from aero_opt.errors import ConfigError
from aero_opt.surrogate.base import Prediction, Surrogate

SurfaceFn = Callable[[torch.Tensor], torch.Tensor]
EXPLORE = ("bound", "extrapolate")
#: A step whose largest displacement reaches this fraction of the radius reached the region's edge.
EDGE = 0.9


@dataclass(frozen=True)
class TrustRegionSpec:
    """The ``trust_region:`` mapping of an SBO YAML (lengths in chords).

    Attributes:
        radius: The first round's radius: the largest surface-vertex displacement from the incumbent.
        min_radius: The loop stops when the radius shrinks below it (the incumbent is a local optimum at
            the resolution CFD and the surrogate can tell apart).
        max_radius: The radius never grows past it.
        grow / shrink: Factors applied to the radius after a very good / a poor round.
        eta_low / eta_high: Ratio rho = actual / predicted improvement below which the radius shrinks, and
            above which it grows (when the optimum reached the region's edge).
        candidates: Shapes simulated per round: the surrogate's optimum in the region plus ``candidates - 1``
            optima of its optimistic bound (:class:`ConfidenceBound`, ``kappa`` times 1, 2, ...): shapes the
            ensemble members disagree on near the predicted optimum.
        kappa: Weight of the members' spread in the optimistic bound.
        explore: What the second candidate is. ``bound``: the optimistic bound's optimum (as the others).
            ``extrapolate``: when the surrogate's optimum stops short of the region's edge (its step
            between ``0.02`` and ``0.9 radius``), the point where its step, continued, reaches the edge: a surrogate that
            underestimates how far the improvement goes (rho > 1 on short steps) is tested at the full
            radius; when the optimum reached the edge, the bound's optimum as with ``bound``.
        weight: Penalty weight of the region for optimisers without native constraints.
        oscillating: Limit cycles count (``oscillating`` runs, at their mean Cd over whole cycles; the band
            is in the run's reason): they train the surrogate (the trainer gets ``oscillating=True``) and
            may become the incumbent. Turned on in a resumed loop, the earlier rounds' limit cycles count
            too: the best of them becomes the incumbent when it beats it, and the radius restarts at
            ``radius`` around it (the radius had been measured around the former incumbent).
        restarts: How many times the region may start again at ``radius`` around the incumbent when its
            radius falls below ``min_radius``, instead of ending the loop. The surrogate has by then been
            fine-tuned on the samples near the incumbent, so the new region's optimum differs from the
            first one's. A region that ended without moving the incumbent ends the loop (a restart would
            search the same neighbourhood with the same information).
    """

    radius: float = 0.004
    min_radius: float = 0.0005
    max_radius: float = 0.03
    grow: float = 2.0
    shrink: float = 0.5
    eta_low: float = 0.25
    eta_high: float = 0.75
    candidates: int = 2
    kappa: float = 2.0
    explore: str = "bound"
    weight: float = 1e6
    oscillating: bool = False
    restarts: int = 0

    @classmethod
    def from_mapping(cls, raw, where: str) -> "TrustRegionSpec":
        if raw is None:
            raw = {}
        if not isinstance(raw, dict):
            raise ConfigError(f"{where}: expected a mapping such as {{radius: 0.004}} (got {raw!r})")
        floats = tuple(f.name for f in dataclasses.fields(cls) if isinstance(f.default, float))
        spec = dataclass_from_mapping(cls, raw, where, allow_zero=("restarts",), positive=floats)
        if not spec.min_radius <= spec.radius <= spec.max_radius:
            raise ConfigError(f"{where}: expected min_radius <= radius <= max_radius (got {spec.min_radius}, "
                              f"{spec.radius}, {spec.max_radius})")  # fmt: skip
        if spec.explore not in EXPLORE:
            raise ConfigError(f"{where}: unknown explore {spec.explore!r}; choose one of: {', '.join(EXPLORE)}")
        if not (spec.grow > 1 and spec.shrink < 1 and spec.eta_low < spec.eta_high):
            raise ConfigError(f"{where}: expected grow > 1, shrink < 1 and eta_low < eta_high "
                              f"(got {spec.grow}, {spec.shrink}, {spec.eta_low}, {spec.eta_high})")  # fmt: skip
        return spec


def displacement(surface_fn: SurfaceFn, z: torch.Tensor, centre: torch.Tensor) -> float:
    """The largest vertex distance (chords) between the surface of ``z`` and ``centre`` ``(S, 2)``."""
    with torch.no_grad():
        s = surface_fn(z.float()).reshape(-1, 2).double()
    return float(torch.linalg.norm(s - centre.reshape(-1, 2).double(), dim=-1).max())


def pull_inside(surface_fn: SurfaceFn, z_centre: torch.Tensor, z: torch.Tensor, centre: torch.Tensor, radius: float,
                steps: int = 30) -> torch.Tensor:  # fmt: skip
    """``z`` itself when its surface lies in the region, else the point of the segment from ``z_centre`` to
    ``z`` where the displacement reaches ``radius`` (bisection): the optimiser's penalty may overshoot."""
    if displacement(surface_fn, z, centre) <= radius:
        return z
    lo, hi = 0.0, 1.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if displacement(surface_fn, z_centre + mid * (z - z_centre), centre) <= radius:
            lo = mid
        else:
            hi = mid
    return z_centre + lo * (z - z_centre)


def extrapolate_to_edge(surface_fn: SurfaceFn, z_centre: torch.Tensor, z: torch.Tensor, centre: torch.Tensor,
                       radius: float, reach: float = 8.0) -> torch.Tensor:  # fmt: skip
    """The point where the step from ``z_centre`` to ``z``, continued, moves the surface ``radius`` chords from
    ``centre`` ``(S, 2)``: searched on the segment to ``z_centre + reach (z - z_centre)`` (its end when even
    that stays inside)."""
    far = z_centre + reach * (z - z_centre)
    return pull_inside(surface_fn, z_centre, far, centre, radius)


class ConfidenceBound(Surrogate):
    """An ensemble surrogate's optimistic bound: Cd = mean - ``kappa`` x the members' standard deviation.

    Minimised inside the trust region it finds the shapes that are predicted good *and* that the members
    disagree on, where a CFD run teaches the surrogate most. Cp and Cl are the members' mean.
    Shapes: surface ``(S, 2)`` or ``(B, S, 2)`` -> cp ``(B, S)``, cd ``(B,)``, cl ``(B,)``.
    """

    name = "confidence_bound"

    def __init__(self, base: Surrogate, kappa: float) -> None:
        self.base, self.kappa = base, float(kappa)
        self.differentiable = base.differentiable

    def check_conditions(self, conditions) -> None:
        self.base.check_conditions(conditions)

    def predict(self, surface: torch.Tensor, conditions) -> Prediction:
        preds = self.base.predict_members(surface, conditions)
        cd = torch.stack([p.cd for p in preds])
        spread = cd.std(dim=0) if len(preds) > 1 else torch.zeros_like(cd[0])
        return Prediction(cp=torch.stack([p.cp for p in preds]).mean(0), cd=cd.mean(0) - self.kappa * spread,
                          cl=torch.stack([p.cl for p in preds]).mean(0))  # fmt: skip


def member_spread(surrogate: Surrogate, conditions, surface: torch.Tensor) -> float:
    """The standard deviation of the members' Cd on ``surface`` ``(S, 2)`` (0 for a single model)."""
    with torch.no_grad():
        cds = torch.stack([p.cd.reshape(-1)[0] for p in surrogate.predict_members(surface, conditions)]).double()
    return float(cds.std()) if len(cds) > 1 else 0.0


def improvement_ratio(cd_incumbent: float, cd_actual: float, pred_incumbent: float, pred_new: float) -> float:
    """rho = (actual improvement) / (predicted improvement); 0 when the surrogate predicted none."""
    predicted = pred_incumbent - pred_new
    if not predicted > 0:
        return 0.0
    return (cd_incumbent - cd_actual) / predicted


def next_radius(spec: TrustRegionSpec, radius: float, rho: float, at_edge: bool, unpredicted_gain: bool = False) -> float:
    """The classical update: shrink when rho < eta_low, grow when rho > eta_high and the step reached the
    region's edge, else keep; clipped to ``max_radius``. ``unpredicted_gain``: the incumbent moved to a
    candidate that CFD found better though the surrogate predicted no gain for it (an exploring candidate;
    rho is 0 then): the radius is kept, since the region held a better shape and it was the surrogate that
    was wrong there (its next fine-tune sees the new sample), not the region that was too large."""
    if unpredicted_gain:
        return radius
    if rho < spec.eta_low:
        return radius * spec.shrink
    if rho > spec.eta_high and at_edge:
        return min(radius * spec.grow, spec.max_radius)
    return radius


def region_after(spec: TrustRegionSpec, radius: float, restarts_used: int, moved_in_region: bool) -> float | None:
    """The radius the next round uses: ``radius`` itself while it is at least ``min_radius``; below it, a
    fresh region of ``spec.radius`` when restarts are left and the ending region moved the incumbent, else
    ``None`` (the loop ends: the incumbent is a local optimum at the resolution CFD and the surrogate can
    tell apart)."""
    if radius >= spec.min_radius:
        return radius
    if restarts_used < spec.restarts and moved_in_region:
        return spec.radius
    return None
