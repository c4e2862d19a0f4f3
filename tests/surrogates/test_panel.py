"""The Hess-Smith panel method against exact potential-flow answers, and the GCNN's ``panel`` input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from aero_opt.airfoils.naca import naca
from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError
from surrogates.gcnn.symmetry import mirror_index, mirror_surface
from surrogates.panel import hess_smith
from tests.surrogates.helpers import ellipse_loop, synthetic_store


def _naca_loop(digits: str) -> torch.Tensor:
    """Closed NACA loop from the trailing edge, the repeated last point dropped: ``(1, 160, 2)``."""
    return torch.tensor(naca(digits, n_points=161).coords[:-1], dtype=torch.float64)[None]


@pytest.mark.parametrize("reverse", [False, True])
def test_circle_matches_the_exact_cylinder_pressure(reverse):
    """Known answer: Cp = 1 - 4 sin^2(theta) on a circle, no lift; the same for either orientation."""
    n = 160
    theta = torch.linspace(0.0, 2 * math.pi, n + 1, dtype=torch.float64)[:-1]
    loop = torch.stack([0.5 + 0.5 * torch.cos(theta), 0.5 * torch.sin(theta)], dim=-1)
    if reverse:
        idx = mirror_index(n)
        loop, theta = loop[idx], theta[idx]
    sol = hess_smith(loop[None])
    torch.testing.assert_close(sol.cp_vertex[0], 1.0 - 4.0 * torch.sin(theta) ** 2, atol=2e-3, rtol=0)
    assert abs(float(sol.cl)) < 1e-10


def test_ellipse_peak_speed_is_one_plus_thickness():
    """Known answer: the surface speed on an ellipse of thickness ratio t peaks at (1 + t) V."""
    t = 0.12
    loop = torch.tensor(ellipse_loop(160, thickness=t), dtype=torch.float64)[None]
    assert float(hess_smith(loop).cp_vertex.min()) == pytest.approx(1.0 - (1.0 + t) ** 2, abs=1e-3)


def test_naca_0012_and_2412_match_classical_results():
    """NACA 0012 at 0 deg: Cp_min -0.41 (Abbott and von Doenhoff's (v/V)^2 max 1.41); at 5 deg the lift
    slope 2 pi (1 + 0.77 t/c); NACA 2412 at 0 deg: thin-airfoil zero-lift angle -2.08 deg, times the same
    thickness factor (Cl 0.249), within 5 %."""
    s12 = _naca_loop("0012")
    sol = hess_smith(s12)
    assert float(sol.cp_vertex.min()) == pytest.approx(-0.41, abs=0.01)
    assert abs(float(sol.cl)) < 1e-10
    assert float(hess_smith(s12, 5.0).cl) == pytest.approx(2 * math.pi * math.sin(math.radians(5)) * 1.0924, rel=0.02)
    cl = float(hess_smith(_naca_loop("2412")).cl)
    assert cl == pytest.approx(2 * math.pi * math.radians(2.08) * 1.0924, rel=0.05)


def test_mirror_gives_the_mirrored_pressure_and_opposite_lift():
    s = _naca_loop("4415")
    a, b = hess_smith(s), hess_smith(mirror_surface(s))
    torch.testing.assert_close(b.cp_vertex[:, mirror_index(s.shape[1])], a.cp_vertex, atol=1e-9, rtol=0)
    assert float(b.cl) == pytest.approx(-float(a.cl), abs=1e-10) and float(a.cl) > 0.4


def test_pressure_and_lift_have_finite_difference_gradients():
    s = torch.tensor(ellipse_loop(14, thickness=0.15, camber=0.04), dtype=torch.float64)[None].requires_grad_()

    def solve(x):
        sol = hess_smith(x)
        return sol.cp_vertex, sol.cl

    assert torch.autograd.gradcheck(solve, (s,))


def test_panel_gcnn_trains_saves_loads_and_predicts_what_it_trained_on(tmp_path):
    from surrogates import FlowConditions, build_surrogate
    from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate, with_panel_cp

    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    cfg = SurrogateTrainConfig(data=str(db), hidden=8, blocks=2, layers_per_block=2, epochs=3, batch_size=4,
                               checkpoint_every=3, device="cpu", threads=1, panel=True)  # fmt: skip
    model = train_surrogate(cfg, tmp_path / "run", progress=False)
    ck = load_checkpoint(model)
    assert ck["arch"]["panel"] is True and ck["net"]["blocks.0.layers.0.conv.self_lin.weight"].shape[1] == 7
    sur = build_surrogate("gcnn", checkpoint=str(model), device="cpu", symmetrize=False)
    s = torch.tensor(np.stack([ellipse_loop(64, 0.12, 0.03), ellipse_loop(64, 0.1, 0.0)]), dtype=torch.float32)
    pred = sur.predict(s, FlowConditions(0.85, 0.0))
    # the input computed once for training and the one solved inside the network agree
    cached = sur.net(s, panel_cp=with_panel_cp({"surface": s})["panel_cp"])
    torch.testing.assert_close(pred.cp, cached, atol=1e-6, rtol=0)
    with pytest.raises(ConfigError, match="panel"):
        SurrogateTrainConfig.from_dict({"data": str(db), "network": "mlp", "panel": True}, "cfg.yaml")


def test_feature_is_floored_where_a_sharp_corner_makes_potential_flow_singular():
    from surrogates.panel import PANEL_CP_FLOOR, panel_cp_feature

    # a square: potential flow has infinite speed at its convex corners
    side = torch.linspace(0.0, 1.0, 11, dtype=torch.float64)[:-1]
    one, zero = torch.ones_like(side), torch.zeros_like(side)
    sq = torch.cat([torch.stack([one, side], -1), torch.stack([1 - side, one], -1),
                    torch.stack([zero, 1 - side], -1), torch.stack([side, zero], -1)]) - torch.tensor([0.0, 0.5])
    raw = hess_smith(sq[None]).cp_vertex
    feat = panel_cp_feature(sq[None].float())
    assert float(raw.min()) < PANEL_CP_FLOOR and float(feat.min()) == PANEL_CP_FLOOR and feat.dtype == torch.float32
    torch.testing.assert_close(feat, raw.clamp_min(PANEL_CP_FLOOR).float())
