"""The torch NeuralFoil surrogate equals the neuralfoil package for the same airfoil (issue 5: 1e-6 relative)."""

from __future__ import annotations

import aerosandbox as asb
import neuralfoil as nf
import numpy as np
import pytest
import torch

from surrogates import FlowConditions, build_surrogate


def _loop(coords: np.ndarray) -> np.ndarray:
    return coords[:-1] if np.allclose(coords[0], coords[-1]) else coords


@pytest.mark.parametrize("name", ["naca0012", "naca2412", "clarky", "e387", "rg15"])
@pytest.mark.parametrize("alpha,re", [(0.0, 1e5), (4.0, 5e5), (-2.0, 2e6)])
def test_equals_neuralfoil(name, alpha, re):
    coords = asb.Airfoil(name).coordinates
    ref = nf.get_aero_from_coordinates(coords, alpha=alpha, Re=re, model_size="xlarge")
    pred = build_surrogate("neuralfoil").predict(torch.tensor(_loop(coords)), FlowConditions(0.0, alpha, reynolds=re))
    assert float(pred.cl[0]) == pytest.approx(float(ref["CL"][0]), rel=1e-6, abs=1e-9)
    assert float(pred.cd[0]) == pytest.approx(float(ref["CD"][0]), rel=1e-6)


def test_equals_neuralfoil_on_a_rotated_scaled_airfoil():
    """The normalisation (LE to the origin, TE to (1, 0)) and its alpha/Re corrections match too."""
    c = asb.Airfoil("naca4412").coordinates
    a = np.radians(3.0)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    c2 = 1.3 * c @ rot.T + np.array([0.2, -0.1])
    ref = nf.get_aero_from_coordinates(c2, alpha=2.0, Re=4e5)
    pred = build_surrogate("neuralfoil").predict(torch.tensor(_loop(c2)), FlowConditions(0.0, 2.0, reynolds=4e5))
    assert float(pred.cl[0]) == pytest.approx(float(ref["CL"][0]), rel=1e-6)
    assert float(pred.cd[0]) == pytest.approx(float(ref["CD"][0]), rel=1e-6)


def test_needs_reynolds_and_known_model_size():
    from aero_opt.errors import SurrogateError

    s = torch.tensor(_loop(asb.Airfoil("naca0012").coordinates))
    with pytest.raises(SurrogateError, match="Reynolds"):
        build_surrogate("neuralfoil").predict(s, FlowConditions(0.0, 0.0))
    with pytest.raises(SurrogateError, match="choose one of"):
        build_surrogate("neuralfoil", model_size="huge")


def test_gradient_reaches_the_vertices_and_matches_finite_differences():
    s = torch.tensor(_loop(asb.Airfoil("naca2412").repanel(60).coordinates))
    sur, cond = build_surrogate("neuralfoil"), FlowConditions(0.0, 3.0, reynolds=1e6)
    x = s.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(sur.predict(x, cond).cd.sum(), x)
    for i, j in [(5, 1), (20, 1), (40, 0), (50, 1)]:
        e = torch.zeros_like(s)
        e[i, j] = 1e-7
        fd = (sur.predict(s + e, cond).cd - sur.predict(s - e, cond).cd) / 2e-7
        assert float(g[i, j]) == pytest.approx(float(fd), rel=1e-4, abs=1e-8)
