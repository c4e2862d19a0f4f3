"""Surface modes (aero_opt.representation.surface_modes): Hicks-Henne bumps after the latent code."""

import numpy as np
import pytest
import torch

from aero_opt.airfoils import load_airfoil
from aero_opt.airfoils.perturb import bumped
from aero_opt.errors import ConfigError
from aero_opt.representation.outline import DesignSurface, distance_to_loop, surface_on_outline, template_leading_edge
from aero_opt.representation.surface_modes import BumpModes, BumpStack, bump_basis, parse_bumps


class Linear:  # a stand-in representation: surface(z) = template surface + z-scaled ramp
    def __init__(self, t):
        self.template = t

    def surface(self, z):
        t = self.template
        z = z.reshape(-1, 2)
        base = torch.tensor(t.vertices[t.surface], dtype=z.dtype)
        return base + 1e-2 * z[:, None, :] * torch.linspace(0, 1, len(t.surface), dtype=z.dtype)[None, :, None]


def test_basis_moves_one_side_vertically_and_keeps_the_edges(templates):
    t = templates["coarse"]
    outline = surface_on_outline(load_airfoil("naca:0012"), t)
    le = template_leading_edge(t)
    modes = BumpModes(count=4, centres=(0.2, 0.8), scale=0.01)
    basis = bump_basis(outline, le, modes)
    assert basis.shape == (8, len(outline), 2)
    assert np.all(basis[:, :, 0] == 0) and np.all(basis[:, [0, le]] == 0)
    upper = np.arange(len(outline)) <= le
    assert np.all(basis[:4][:, ~upper] == 0) and np.all(basis[4:][:, upper] == 0)
    # each bump peaks at its centre with the mode's scale (the nearest vertex on its side)
    for j, xc in enumerate(np.linspace(0.2, 0.8, 4)):
        i = np.where(upper)[0][np.argmin(np.abs(outline[upper, 0] - xc))]
        assert basis[j, i, 1] == pytest.approx(0.01, abs=2e-4)
        assert basis[j, :, 1].max() <= 0.01 + 1e-12


def test_design_with_modes_is_the_latent_design_at_zero_and_the_bumped_outline_beyond(templates):
    """At b = 0 the design is the latent one through the outline; with coefficients it is the outline
    bumped by Hicks-Henne bumps (aero_opt.airfoils.perturb.bumped), to the spline's accuracy."""
    t = templates["coarse"]
    model = Linear(t)
    foil = load_airfoil("naca:0012")
    outline = surface_on_outline(foil, t)
    z0 = torch.tensor([0.3, -0.2])
    modes = BumpModes(count=3, centres=(0.3, 0.9), scale=0.01)
    design = DesignSurface.on_outline(model, z0, outline, modes=modes)
    plain = DesignSurface.on_outline(model, z0, outline)
    assert design.n_modes == 6 and plain.n_modes == 0
    x0 = design.start(z0)
    assert x0.shape == (8,) and torch.all(x0[2:] == 0) and torch.equal(plain.start(z0), z0)
    np.testing.assert_allclose(design(x0).reshape(-1, 2).double().numpy(), outline, atol=1e-6)
    torch.testing.assert_close(design(z0), design(x0))  # a latent code alone: zero coefficients
    b = torch.tensor([1.0, 0.0, 2.0, 0.0, -1.5, 0.0])
    s = design(torch.cat([z0, b])).reshape(-1, 2).double().numpy()
    ref = bumped(foil, upper=[(0.3, 0.01), (0.9, 0.02)], lower=[(0.6, -0.015)])
    from aero_opt.airfoils.spline import OutlineSpline

    sp = OutlineSpline(ref)
    loop = sp.at_arc_length(np.linspace(0.0, sp.length, 40_001))
    assert np.max(distance_to_loop(s, loop)) < 2e-4, np.max(distance_to_loop(s, loop))
    with pytest.raises(ValueError, match="expected a latent code of 2 or a design vector of 8"):
        design.start(torch.zeros(5))


def test_mode_gradient_matches_central_differences(templates):
    t = templates["coarse"]
    model = Linear(t)
    outline = surface_on_outline(load_airfoil("naca:2412"), t)
    z0 = torch.tensor([0.3, -0.2], dtype=torch.float64)
    design = DesignSurface.on_outline(model, z0, outline, modes=BumpModes(count=5))
    w = torch.randn(len(outline), 2, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    f = lambda x: (design(x).reshape(-1, 2) * w).sum()  # noqa: E731
    x = design.start(z0).clone()
    x[4] = 0.7
    x.requires_grad_(True)
    f(x).backward()
    for k in (0, 1, 3, 8, 11):
        e = torch.zeros_like(x)
        e[k] = 1e-2
        fd = (f(x.detach() + e) - f(x.detach() - e)) / 2e-2
        assert float(x.grad[k]) == pytest.approx(float(fd), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize(("raw", "message"), [
    ({"count": 0}, "bumps.count: expected an integer from 1 to 50"),
    ({"centres": [0.9, 0.1]}, "bumps.centres: expected [lo, hi] with 0 < lo < hi < 1"),
    ({"scale": 0.5}, "bumps.scale: expected a number in (0, 0.1]"),
    ({"width": -1}, "bumps.width: expected a number in (0, 20]"),
    ({"counts": 3}, "bumps: unknown key(s) ['counts']"),
    ([3], "bumps: expected a mapping"),
])  # fmt: skip
def test_bump_modes_are_validated(raw, message):
    with pytest.raises(ConfigError) as e:
        BumpModes.from_mapping(raw, "s.yaml: representation.bumps")
    assert message in str(e.value) and str(e.value).startswith("s.yaml: representation.bumps")


def test_study_with_bumps_needs_the_outline_baseline():
    from aero_opt.study.schema import parse_study

    raw = {"name": "b", "initial": "naca:0012", "out": "runs/x", "representation": {"bumps": {"count": 4}}}
    cfg = parse_study(raw, "s.yaml")
    assert cfg.bumps == BumpModes(count=4)
    raw["representation"]["baseline"] = "latent"
    with pytest.raises(ConfigError, match=r"s.yaml: representation.baseline: expected outline with representation.bumps"):
        parse_study(raw, "s.yaml")


def test_a_stack_of_bump_sets_adds_their_modes_and_starts_from_a_design_of_its_first_sets(templates):
    """A list under ``bumps`` stacks the sets' bases in order; a design vector saved with the first set
    only starts the stacked design at the same surface (the added coefficients 0)."""
    t = templates["coarse"]
    model = Linear(t)
    outline = surface_on_outline(load_airfoil("naca:0012"), t)
    le = template_leading_edge(t)
    narrow, broad = BumpModes(count=3, centres=(0.3, 0.9), scale=0.01), BumpModes(count=2, centres=(0.5, 0.8), width=1.0)
    stack = parse_bumps([narrow.record(), broad.record()], "s.yaml: representation.bumps")
    assert stack == BumpStack((narrow, broad)) and stack.n_modes == 10 and stack.prefixes == (0, 6, 10)
    np.testing.assert_array_equal(bump_basis(outline, le, stack),
                                  np.concatenate([bump_basis(outline, le, narrow), bump_basis(outline, le, broad)]))
    z0 = torch.tensor([0.3, -0.2])
    one = DesignSurface.on_outline(model, z0, outline, modes=narrow)
    both = DesignSurface.on_outline(model, z0, outline, modes=stack)
    assert both.lengths == (2, 8, 12)
    saved = torch.cat([z0, torch.tensor([1.0, 0.0, 2.0, 0.0, -1.5, 0.0])])
    x = both.start(saved)
    assert x.shape == (12,) and torch.all(x[8:] == 0)
    torch.testing.assert_close(both(x), one(saved))
    x[9] = 1.0  # the second set's second upper bump: width 1 is broader than the first set's width 3
    moved = (both(x) - one(saved)).reshape(-1, 2)[:, 1].numpy()
    assert moved.max() == pytest.approx(0.02, abs=3e-4) and (moved > 0.01).sum() > (one.basis[1, :, 1] > 0.005).sum()
    with pytest.raises(ValueError, match="expected a latent code of 2 or a design vector of 8 or 12 numbers"):
        both.start(torch.zeros(5))


@pytest.mark.parametrize(("raw", "message"), [
    ([], "bumps: expected a mapping or a non-empty list of mappings"),
    ([{"count": 4}, {"count": 0}], "bumps[1].count: expected an integer from 1 to 50"),
    ([{"count": 50}, {"count": 50}, {"count": 1}], "bumps: expected at most 100 bumps per side in all"),
])  # fmt: skip
def test_bump_stacks_are_validated(raw, message):
    with pytest.raises(ConfigError) as e:
        parse_bumps(raw, "s.yaml: representation.bumps")
    assert message in str(e.value) and str(e.value).startswith("s.yaml: representation.bumps")
