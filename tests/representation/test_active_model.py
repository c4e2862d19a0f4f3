import numpy as np
import pytest
import torch

from aero_opt.representation.active_model import ActiveModelLayer, ExactEnergySolve
from aero_opt.representation.kmatrix import build_k_matrix, com_vertices


@pytest.fixture(scope="module")
def setup(templates):
    mesh = templates["hybrid"]
    return mesh, build_k_matrix(mesh)


def _bent(mesh, seed=0, scale=2e-3):
    rng = np.random.default_rng(seed)
    v = mesh.vertices.copy()
    com = com_vertices(mesh)
    v[com] += rng.normal(scale=scale, size=(len(com), 2))
    return v


def _assert_gradient_matches_fd(layer, v, w, vertices, h=1e-6):
    """Autograd gradient of sum(layer(v) * w) equals central differences at the given vertices."""
    (g,) = torch.autograd.grad((layer(v) * w).sum(), v)
    for i in vertices:
        for d in range(2):
            vp, vm = v.detach().clone(), v.detach().clone()
            vp[0, i, d] += h
            vm[0, i, d] -= h
            fd = ((layer(vp) * w).sum() - (layer(vm) * w).sum()).item() / (2 * h)
            assert g[0, i, d].item() == pytest.approx(fd, rel=1e-5, abs=1e-8)


def test_template_is_a_fixed_point(setup):
    mesh, k = setup
    v = torch.tensor(mesh.vertices[None])
    for layer in (ActiveModelLayer(mesh, k, iterations=10, dtype=torch.float64), ExactEnergySolve(mesh, k, torch.float64)):
        assert torch.allclose(layer(v), v, atol=1e-9)


def test_am_layer_lowers_energy_and_exact_solve_minimises(setup):
    mesh, k = setup
    v = torch.tensor(_bent(mesh)[None])
    e0 = k.energy(v[0].numpy())
    am = ActiveModelLayer(mesh, k, iterations=240, dtype=torch.float64)
    e_am = k.energy(am(v)[0].numpy())
    exact = ExactEnergySolve(mesh, k, torch.float64)(v)[0].numpy()
    e_ex = k.energy(exact)
    assert e_am < 0.5 * e0
    assert e_ex <= e_am + 1e-15
    # The exact solution restores the template when only interior vertices were disturbed.
    assert np.allclose(exact, mesh.vertices, atol=1e-8)


def test_exact_solve_gradient_matches_finite_differences(setup):
    mesh, k = setup
    solve = ExactEnergySolve(mesh, k, torch.float64)
    v = torch.tensor(mesh.vertices[None], requires_grad=True)
    w = torch.tensor(np.random.default_rng(1).normal(size=mesh.vertices.shape)[None])
    _assert_gradient_matches_fd(solve, v, w, [int(mesh.surface[5])])


def test_jacobi_step_converges_faster_than_scalar(setup):
    mesh, k = setup
    v = torch.tensor(_bent(mesh, seed=2)[None])
    e = {s: k.energy(ActiveModelLayer(mesh, k, iterations=100, step=s, dtype=torch.float64)(v)[0].numpy())
         for s in ("scalar", "jacobi")}  # fmt: skip
    assert e["jacobi"] < 0.5 * e["scalar"]


def test_am_layer_gradient_matches_finite_differences(setup):
    mesh, k = setup
    am = ActiveModelLayer(mesh, k, iterations=20, dtype=torch.float64)
    v = torch.tensor(_bent(mesh, seed=3)[None], requires_grad=True)
    w = torch.tensor(np.random.default_rng(4).normal(size=mesh.vertices.shape)[None])
    _assert_gradient_matches_fd(am, v, w, [int(mesh.surface[7]), int(com_vertices(mesh)[11])])  # held, moved
