"""Every registered surrogate passes one contract (shapes, dtype, gradient, bad input); the registry's rules."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aero_opt.errors import AeroOptError, ConfigError, SurrogateError
from aero_opt.surrogate.base import Prediction
from surrogates import FlowConditions, Surrogate, build_surrogate, register_surrogate, surrogate_names
from tests.surrogates.helpers import ellipse_loop, tiny_gcnn


@pytest.fixture(scope="module")
def gcnn_checkpoint(tmp_path_factory):
    return tiny_gcnn(tmp_path_factory.mktemp("gcnn"))


def _make(name: str, gcnn_checkpoint):
    if name == "gcnn":
        return build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), device="cpu"), FlowConditions(0.85, 0.0), 64
    if name == "neuralfoil":
        return build_surrogate("neuralfoil"), FlowConditions(0.0, 2.0, reynolds=3e5), 64
    if name == "openfoam":
        return build_surrogate("openfoam", template="coarse", controls={"max_iter": 300, "min_iter": 300, "window": 100}), \
            FlowConditions(0.85, 0.0), 160  # fmt: skip
    pytest.skip(f"no contract setup for third-party surrogate '{name}'")


def _surface(n: int) -> torch.Tensor:
    if n == 160:
        from aero_opt.mesh.templates import build_template

        t = build_template("coarse")
        return torch.tensor(t.vertices[t.surface])
    return torch.tensor(ellipse_loop(n, thickness=0.12, camber=0.02))


@pytest.mark.parametrize("name", surrogate_names())
def test_surrogate_contract(name, gcnn_checkpoint, request):
    if name == "openfoam":
        request.getfixturevalue("openfoam")
    sur, cond, n = _make(name, gcnn_checkpoint)
    assert isinstance(sur, Surrogate) and sur.name == name
    s = _surface(n)
    pred = sur.predict(s, cond)
    assert isinstance(pred, Prediction)
    assert pred.cd.shape == (1,) and pred.cl.shape == (1,) and pred.cp.shape == (1, n)
    assert pred.cd.dtype in (torch.float32, torch.float64) and torch.isfinite(pred.cd).all()
    if sur.differentiable:
        batch = torch.stack([s, s * torch.tensor([1.0, 1.1], dtype=s.dtype)]).requires_grad_(True)
        out = sur.predict(batch, cond)
        assert out.cd.shape == (2,) and out.cp.shape == (2, n)
        (g,) = torch.autograd.grad(out.cd.sum(), batch)
        assert g.shape == batch.shape and torch.isfinite(g).all() and float(g.abs().sum()) > 0
    for bad in (torch.zeros(n, 3), torch.zeros(3, 2), s.numpy()):
        with pytest.raises(SurrogateError):
            sur.predict(bad, cond)
    nan = s.clone()
    nan[3, 1] = float("nan")
    with pytest.raises(SurrogateError):
        sur.predict(nan, cond)


def test_registry_rejects_duplicates_and_lists_choices():
    with pytest.raises(ConfigError, match="already registered"):
        register_surrogate("gcnn")(type("Dup", (Surrogate,), {"predict": lambda self, s, c: None}))
    with pytest.raises(ConfigError, match="choose one of: gcnn, neuralfoil, openfoam"):
        build_surrogate("gcn")


def test_gcnn_rejects_other_conditions_and_bad_checkpoints(gcnn_checkpoint, tmp_path):
    sur = build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), device="cpu")
    with pytest.raises(SurrogateError, match="trained at mach = 0.85"):
        sur.predict(_surface(64), FlowConditions(mach=0.7))
    with pytest.raises(ConfigError, match="no such surrogate checkpoint"):
        build_surrogate("gcnn", checkpoint=str(tmp_path / "missing.pt"))
    (tmp_path / "junk.pt").write_text("not a checkpoint")
    with pytest.raises(ConfigError, match="not a readable"):
        build_surrogate("gcnn", checkpoint=str(tmp_path / "junk.pt"))


def test_gcnn_cd_gradient_matches_finite_differences(gcnn_checkpoint):
    """d Cd / d vertices of the GCNN surrogate (network in double precision) against central differences."""
    sur = build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), device="cpu")
    sur.net.double()
    s = _surface(64).double()
    cond = FlowConditions(0.85, 0.0)
    x = s.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(sur.predict(x, cond).cd.sum(), x)
    rng = np.random.default_rng(1)
    for i, j in zip(rng.integers(0, 64, 6), rng.integers(0, 2, 6)):
        e = torch.zeros_like(s)
        e[i, j] = 1e-6
        fd = (sur.predict(s + e, cond).cd - sur.predict(s - e, cond).cd) / 2e-6
        assert float(g[i, j]) == pytest.approx(float(fd), rel=1e-4, abs=1e-7)


def test_flow_conditions_are_validated():
    for bad in ({"mach": -1}, {"alpha": 90}, {"reynolds": -5.0}):
        with pytest.raises(AeroOptError):
            FlowConditions(**bad)


def test_mirrored_samples_have_the_same_drag_and_opposite_lift():
    from surrogates.forces import pressure_force_coefficients
    from surrogates.gcnn.training import mirrored

    s = torch.tensor(ellipse_loop(64, thickness=0.12, camber=0.03))[None]
    cp = torch.tensor(np.sin(np.linspace(0, 5, 64)) + s[0, :, 1].numpy())[None]
    cd, cl = pressure_force_coefficients(s, cp)
    m = mirrored({"surface": s, "cp": cp, "cd": cd, "cl": cl})
    cd2, cl2 = pressure_force_coefficients(m["surface"], m["cp"])
    assert float(cd2) == pytest.approx(float(cd), rel=1e-12) and float(cl2) == pytest.approx(-float(cl), rel=1e-12)
    assert float(m["surface"][0, 0, 0]) == float(s[0, 0, 0])  # the loop still starts at the trailing edge


def test_gcnn_is_exactly_mirror_equivariant_at_alpha_zero(gcnn_checkpoint):
    """symmetrize (default): the mirrored airfoil gets the same Cd, the opposite Cl and the mirrored Cp."""
    from surrogates.gcnn.symmetry import mirror_index, mirror_surface

    s = torch.tensor(ellipse_loop(64, thickness=0.12, camber=0.03), dtype=torch.float64)[None]
    m = mirror_surface(s)
    assert torch.equal(mirror_surface(m), s)  # an involution
    cond = FlowConditions(0.85, 0.0)
    sym = build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), device="cpu")
    sym.net.double()
    a, b = sym.predict(s, cond), sym.predict(m, cond)
    torch.testing.assert_close(b.cd, a.cd, rtol=1e-12, atol=1e-14)
    torch.testing.assert_close(b.cl, -a.cl, rtol=1e-12, atol=1e-14)
    torch.testing.assert_close(b.cp, a.cp[:, mirror_index(64)], rtol=1e-12, atol=1e-14)
    plain = build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), device="cpu", symmetrize=False)
    plain.net.double()
    p, q = plain.predict(s, cond), plain.predict(m, cond)
    assert abs(float(p.cd - q.cd)) > 1e-9  # the network alone is not symmetric
    torch.testing.assert_close(a.cd, 0.5 * (p.cd + q.cd), rtol=1e-12, atol=1e-14)  # the mean of the two
    with pytest.raises(ConfigError, match="symmetrize"):
        build_surrogate("gcnn", checkpoint=str(gcnn_checkpoint), symmetrize="yes")
