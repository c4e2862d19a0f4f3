"""Trust-region pieces: the spec's validation, the region constraint (values, gradient), pulling a step back
inside, the radius update, the ensemble's optimistic bound."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aero_opt.constraint.base import ConstraintContext
from aero_opt.errors import ConfigError
from aero_opt.constraint.region import SurfaceTrustRegion
from aero_opt.sbo.trust_region import (ConfidenceBound, TrustRegionSpec, displacement, extrapolate_to_edge,
                                       improvement_ratio, member_spread, next_radius, pull_inside,
                                       region_after)  # fmt: skip
from aero_opt.surrogate.base import Prediction

S = 12
BASE = torch.stack([torch.cos(torch.linspace(0, 6.0, S)), 0.1 * torch.sin(torch.linspace(0, 6.0, S))], 1)
DIRS = torch.randn(3, S, 2, generator=torch.Generator().manual_seed(0)) * 0.01


def surface_fn(z: torch.Tensor) -> torch.Tensor:
    """A smooth nonlinear z (3,) -> (S, 2) map standing in for a design surface."""
    z = z.float()
    return BASE + torch.einsum("k,ksd->sd", torch.tanh(z), DIRS) + 0.002 * (z**2).sum()


def test_spec_defaults_and_errors():
    spec = TrustRegionSpec.from_mapping({"radius": 0.01}, "x.yaml: trust_region")
    assert spec.radius == 0.01 and spec.candidates == 2
    with pytest.raises(ConfigError, match=r"x: unknown key\(s\) \['radios'\]"):
        TrustRegionSpec.from_mapping({"radios": 0.01}, "x")
    with pytest.raises(ConfigError, match=r"x: expected a positive number for radius \(got -1\)"):
        TrustRegionSpec.from_mapping({"radius": -1}, "x")
    with pytest.raises(ConfigError, match="min_radius <= radius <= max_radius"):
        TrustRegionSpec.from_mapping({"radius": 0.5}, "x")
    with pytest.raises(ConfigError, match=r"x: expected a positive integer for candidates \(got 0\)"):
        TrustRegionSpec.from_mapping({"candidates": 0}, "x")
    with pytest.raises(ConfigError, match="grow > 1"):
        TrustRegionSpec.from_mapping({"grow": 0.5}, "x")
    assert spec.explore == "bound" and TrustRegionSpec.from_mapping({"explore": "extrapolate"}, "x").explore == "extrapolate"
    with pytest.raises(ConfigError, match="x: unknown explore 'far'; choose one of: bound, extrapolate"):
        TrustRegionSpec.from_mapping({"explore": "far"}, "x")


def test_region_values_and_gradient_against_finite_differences():
    centre = surface_fn(torch.zeros(3)).double()
    region = SurfaceTrustRegion(centre, 0.005)
    z = torch.tensor([0.3, -0.2, 0.1], dtype=torch.float64, requires_grad=True)

    def total(z):
        s = BASE.double() + torch.einsum("k,ksd->sd", torch.tanh(z), DIRS.double()) + 0.002 * (z**2).sum()
        return region.values(ConstraintContext(surface=s, initial=centre)).sum()

    v = region.values(ConstraintContext(surface=centre + 0.003, initial=centre))
    assert torch.allclose(v, torch.full((S,), 0.003 * 2**0.5 - 0.005, dtype=torch.float64))
    (g,) = torch.autograd.grad(total(z), z)
    h = 1e-6
    fd = torch.stack([(total(z.detach() + h * e) - total(z.detach() - h * e)) / (2 * h) for e in torch.eye(3, dtype=torch.float64)])
    assert torch.allclose(g, fd, rtol=1e-5, atol=1e-9)


def test_pull_inside_lands_on_the_edge():
    zc = torch.zeros(3)
    centre = surface_fn(zc)
    far = torch.tensor([2.0, 1.0, -1.0])
    assert displacement(surface_fn, far, centre) > 0.01
    z = pull_inside(surface_fn, zc, far, centre, 0.01)
    assert displacement(surface_fn, z, centre) == pytest.approx(0.01, rel=1e-3)
    near = torch.tensor([0.01, 0.0, 0.0])
    assert torch.equal(pull_inside(surface_fn, zc, near, centre, 0.01), near)  # already inside: unchanged


def test_extrapolated_step_continues_the_step_to_the_edge():
    zc = torch.zeros(3)
    centre = surface_fn(zc)
    short = torch.tensor([0.05, 0.02, -0.03])  # a step that stops well inside a region of radius 0.004
    assert displacement(surface_fn, short, centre) < 0.5 * 0.004
    z = extrapolate_to_edge(surface_fn, zc, short, centre, 0.004)
    assert displacement(surface_fn, z, centre) == pytest.approx(0.004, rel=1e-3)
    t = z / short  # the same direction, further along it
    assert torch.allclose(t, t[0].expand(3), rtol=1e-5) and float(t[0]) > 1


def test_radius_update_and_ratio():
    spec = TrustRegionSpec()
    assert improvement_ratio(0.05, 0.04, 0.05, 0.04) == pytest.approx(1.0)
    assert improvement_ratio(0.05, 0.06, 0.05, 0.04) == pytest.approx(-1.0)
    assert improvement_ratio(0.05, 0.04, 0.04, 0.05) == 0.0  # no predicted gain
    assert next_radius(spec, 0.004, 0.1, at_edge=True) == pytest.approx(0.002)
    assert next_radius(spec, 0.004, 0.9, at_edge=True) == pytest.approx(0.008)
    assert next_radius(spec, 0.004, 0.9, at_edge=False) == pytest.approx(0.004)
    assert next_radius(spec, 0.004, 0.5, at_edge=True) == pytest.approx(0.004)
    assert next_radius(spec, 0.025, 0.9, at_edge=True) == pytest.approx(spec.max_radius)
    # a CFD gain the surrogate predicted no gain for (rho 0): the region held it, so the radius stays
    assert next_radius(spec, 0.004, 0.0, at_edge=True, unpredicted_gain=True) == pytest.approx(0.004)


class _TwoMembers:
    """Members whose Cd differ by the lift of the surface's first vertex (differentiable)."""

    def check_conditions(self, conditions):
        pass

    differentiable = True

    def predict_members(self, surface, conditions):
        s = surface.reshape(1, -1, 2)
        lift = s[:, 0, 1] - BASE[0, 1]
        one = Prediction(cp=torch.zeros(1, S), cd=0.02 + 0 * lift, cl=torch.zeros(1))
        two = Prediction(cp=torch.ones(1, S), cd=0.02 + lift, cl=torch.ones(1))
        return [one, two]


def test_confidence_bound_is_mean_minus_kappa_spread_and_differentiable():
    z = torch.tensor([0.4, -0.3, 0.2], requires_grad=True)
    s = surface_fn(z)
    lift = s[0, 1] - BASE[0, 1]
    p = ConfidenceBound(_TwoMembers(), kappa=2.0).predict(s, None)
    expect = 0.02 + lift / 2 - 2.0 * lift.abs() / 2**0.5  # the std of two values is |a - b| / sqrt(2)
    assert torch.allclose(p.cd, expect.reshape(1)) and torch.allclose(p.cl, torch.tensor([0.5]))
    (g,) = torch.autograd.grad(p.cd.sum(), z)
    assert bool(torch.isfinite(g).all()) and float(g.abs().sum()) > 0
    assert member_spread(_TwoMembers(), None, s.detach()) == pytest.approx(abs(float(lift.detach())) / 2**0.5, rel=1e-5)


def test_adopting_limit_cycles_moves_the_incumbent_and_restarts_the_radius(tmp_path):
    """Turned on in a resumed loop, ``oscillating`` gives the finished rounds' limit cycles their mean Cd and
    makes the best of them the incumbent when it beats it; a worse limit cycle leaves the incumbent alone."""
    from aero_opt.cfd.store import Sample, SampleStore
    from aero_opt.sbo.trust_loop import _adopt_cycles

    db = tmp_path / "d.sqlite"
    with SampleStore(db) as store:
        for key, spec, src, cd in (("a", "x@tr10-a", "sbo-round-1", 0.030), ("b", "x@tr21-b", "sbo-round-2", 0.021),
                                   ("c", "x@tr20-c", "sbo-round-2", 0.026)):  # fmt: skip
            store.put(Sample(key=key, spec=spec, source=src, status="oscillating" if key != "c" else "converged",
                             conditions={}, template="t", cd=cd, cl=0.01))  # fmt: skip
    (tmp_path / "round-2").mkdir()
    np.savez(tmp_path / "round-2" / "candidates.npz", z=np.array([[0.0, 0.0], [1.0, 2.0]]))
    cand = lambda name, cd: {"name": name, "cfd_cd": cd, "status": "oscillating" if cd is None else "converged"}  # noqa: E731
    rows = [{"round": 1, "candidates": [cand("x@tr10-a", None)]},
            {"round": 2, "candidates": [cand("x@tr20-c", 0.026), cand("x@tr21-b", None)]}]
    tr = {"incumbent": {"name": "x@tr20-c", "z": [0.0, 0.0], "cd": 0.026, "round": 2}, "radius": 0.001}
    _adopt_cycles(rows, tr, db, tmp_path, radius=0.006)
    assert [c["cfd_cd"] for r in rows for c in r["candidates"]] == [0.030, 0.026, 0.021]
    assert tr["incumbent"]["name"] == "x@tr21-b" and tr["incumbent"]["z"] == [1.0, 2.0]
    assert tr["incumbent"]["cd"] == 0.021 and tr["incumbent"]["round"] == 2 and tr["incumbent"]["adopted"] == 3
    assert tr["radius"] == 0.006
    tr2 = {"incumbent": {"name": "y", "z": [0.0], "cd": 0.015, "round": 2}, "radius": 0.001}
    _adopt_cycles(rows, tr2, db, tmp_path, radius=0.006)
    assert tr2["incumbent"]["name"] == "y" and tr2["radius"] == 0.001


def test_oscillating_is_a_boolean():
    assert TrustRegionSpec.from_mapping({"oscillating": True}, "f.yaml: trust_region").oscillating
    with pytest.raises(ConfigError, match="oscillating"):
        TrustRegionSpec.from_mapping({"oscillating": "yes"}, "f.yaml: trust_region")


def test_rounds_table_says_when_a_limit_cycle_became_the_incumbent():
    from aero_opt.sbo.trust_loop import rounds_markdown

    cand = lambda kind, cd, st="converged": {"name": kind, "kind": kind, "predicted_cd": 0.03, "member_spread": 0.0,  # noqa: E731
                                             "cfd_cd": cd, "status": st, "displacement": 0.006}  # fmt: skip
    row = lambda k, before, after, cands, radius=0.006: {"round": k, "radius": radius, "rho": 0.5, "rho_on": "optimum",  # noqa: E731
                                                         "incumbent_cd_before": before, "incumbent_cd": after,
                                                         "moved": after < before, "cd_mae_counts": 1.0, "candidates": cands}  # fmt: skip
    rows = [row(1, 0.040, 0.035, [cand("optimum", 0.035), cand("bound 2", 0.030, "oscillating")]),
            row(2, 0.030, 0.030, [cand("optimum", 0.032)])]
    tr = {"initial_cd": 0.045, "incumbent": {"cd": 0.030, "round": 1}, "radius": 0.006}
    text = rounds_markdown("t", "naca:0012", tr, rows)
    assert ("Before round 2 limit cycles began to count (`trust_region.oscillating`): round 1's `bound 2` shape, "
            "a limit cycle of CFD Cd 0.03000, became the incumbent (round 1 had ended at 0.03500)") in text
    assert "Before round 1" not in text


def test_restarts_start_a_fresh_region_only_after_a_region_that_moved_the_incumbent():
    spec = TrustRegionSpec.from_mapping({"radius": 0.004, "min_radius": 0.0005, "restarts": 2}, "f.yaml: trust_region")
    assert TrustRegionSpec.from_mapping({}, "x").restarts == 0  # default: the loop ends at min_radius
    assert region_after(spec, 0.001, 0, moved_in_region=False) == 0.001  # above min_radius: unchanged
    assert region_after(spec, 0.00025, 0, moved_in_region=True) == 0.004  # a fresh region at the first radius
    assert region_after(spec, 0.00025, 1, moved_in_region=True) == 0.004
    assert region_after(spec, 0.00025, 2, moved_in_region=True) is None  # restarts used up
    assert region_after(spec, 0.00025, 0, moved_in_region=False) is None  # the region found nothing better
    assert region_after(TrustRegionSpec(), 0.00025, 0, moved_in_region=True) is None
    with pytest.raises(ConfigError, match=r"f.yaml: trust_region: expected a non-negative integer for restarts \(got -1\)"):
        TrustRegionSpec.from_mapping({"restarts": -1}, "f.yaml: trust_region")
    with pytest.raises(ConfigError, match="restarts"):
        TrustRegionSpec.from_mapping({"restarts": 1.5}, "f.yaml: trust_region")


def test_moved_in_region_follows_the_incumbent_the_region_started_from():
    from aero_opt.sbo.trust_loop import _moved_in_region

    assert not _moved_in_region({"incumbent": {"name": "init", "round": 0}})
    assert _moved_in_region({"incumbent": {"name": "tr3", "round": 3}})
    assert not _moved_in_region({"incumbent": {"name": "tr3", "round": 3}, "region_from": "tr3"})
    assert _moved_in_region({"incumbent": {"name": "tr5", "round": 5}, "region_from": "tr3"})


def test_rounds_table_says_when_a_region_restarted():
    from aero_opt.sbo.trust_loop import rounds_markdown

    cand = {"name": "o", "kind": "optimum", "predicted_cd": 0.03, "member_spread": 0.0, "cfd_cd": 0.031,
            "status": "converged", "displacement": 0.001}  # fmt: skip
    rows = [{"round": k, "radius": r, "rho": 0.1, "rho_on": "optimum", "incumbent_cd_before": 0.03, "incumbent_cd": 0.03,
             "moved": False, "cd_mae_counts": 1.0, "candidates": [cand], "restarted": k == 2} for k, r in ((1, 0.0004), (2, 0.004))]  # fmt: skip
    text = rounds_markdown("t", "naca:0012", {"initial_cd": 0.045, "incumbent": {"cd": 0.03, "round": 0}, "radius": 0.002}, rows)
    assert "Round 2 started a fresh region of 0.004 c around the incumbent (restart 1, `trust_region.restarts`)" in text
    assert "Round 1 started" not in text
