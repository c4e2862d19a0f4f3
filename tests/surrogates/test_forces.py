"""Pressure-force integral: known answers and gradients."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from surrogates.forces import edge_drag_contributions, pressure_force_coefficients, signed_area
from tests.surrogates.helpers import ellipse_loop


def test_constant_pressure_gives_no_force():
    s = torch.tensor(ellipse_loop(80))[None]
    cd, cl = pressure_force_coefficients(s, torch.full((1, 80), 0.7))
    assert abs(float(cd)) < 1e-14 and abs(float(cl)) < 1e-14


@pytest.mark.parametrize("flip", [False, True])
def test_linear_pressure_gives_buoyancy(flip):
    """Divergence theorem: -closed integral of y n ds = -(0, A), whatever the loop orientation."""
    s = torch.tensor(ellipse_loop(400, thickness=0.2))
    if flip:
        s = torch.flip(s, dims=[0])
    cd, cl = pressure_force_coefficients(s[None], s[None, :, 1])
    area = abs(float(signed_area(s[None])))
    assert float(cd) == pytest.approx(0.0, abs=1e-12)
    assert float(cl) == pytest.approx(-area, rel=1e-12)


def test_linear_pressure_in_x_and_alpha_rotation():
    s = torch.tensor(ellipse_loop(200))
    area = abs(float(signed_area(s[None])))
    cd0, cl0 = pressure_force_coefficients(s[None], s[None, :, 0])  # force -(A, 0)
    assert float(cd0) == pytest.approx(-area, rel=1e-12)
    cd, cl = pressure_force_coefficients(s[None], s[None, :, 0], alpha_deg=30.0)
    assert float(cd) == pytest.approx(-area * np.cos(np.radians(30)), rel=1e-12)
    assert float(cl) == pytest.approx(area * np.sin(np.radians(30)), rel=1e-12)


def test_gradient_matches_finite_differences():
    s = torch.tensor(ellipse_loop(24), requires_grad=True)
    cp = torch.tensor(np.cos(np.linspace(0, 6, 24)), requires_grad=True)
    assert torch.autograd.gradcheck(lambda a, b: pressure_force_coefficients(a[None], b[None], 2.0), (s, cp),
                                    eps=1e-6, atol=1e-7, rtol=1e-5)  # fmt: skip


@pytest.mark.parametrize("alpha", [0.0, 4.0])
def test_edge_drag_contributions_sum_to_the_drag(alpha):
    s = torch.tensor(ellipse_loop(120, thickness=0.12, camber=0.03))[None]
    cp = torch.sin(3 * s[..., 0]) + 0.5 * s[..., 1]
    cd, _ = pressure_force_coefficients(s, cp, alpha_deg=alpha)
    parts = edge_drag_contributions(s, cp, alpha_deg=alpha)
    assert parts.shape == (1, 120)
    torch.testing.assert_close(parts.sum(-1), cd, rtol=1e-12, atol=1e-15)
    # known answer: Cp = x/c gives the drag -A (the buoyancy of a pressure rising in x), edge by edge summed
    torch.testing.assert_close(edge_drag_contributions(s, s[..., 0]).sum(-1), -signed_area(s).abs(), rtol=1e-12, atol=1e-15)
