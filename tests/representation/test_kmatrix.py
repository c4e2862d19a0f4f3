"""K of Eq. 13: zero on the template and under similarity transforms, positive for distortion."""

import numpy as np
import pytest
import torch

from aero_opt.representation.kmatrix import build_k_matrix, com_vertices


@pytest.fixture(scope="module", params=["tri-coarse", "hybrid", "coarse"])
def mesh_and_k(request, templates):
    mesh = templates[request.param]
    return mesh, build_k_matrix(mesh)


def test_template_is_stationary(mesh_and_k):
    mesh, k = mesh_and_k
    assert k.n_systems > 2 * len(com_vertices(mesh))
    assert k.energy(mesh.vertices) == pytest.approx(0.0, abs=1e-20)


def test_similarity_transforms_cost_nothing(mesh_and_k):
    mesh, k = mesh_and_k
    v = mesh.vertices
    th = 0.3
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    for moved in (v + (3.0, -2.0), v @ rot.T, 1.7 * v):
        assert k.energy(moved) == pytest.approx(0.0, abs=1e-18)


def test_local_distortion_and_fold_cost(mesh_and_k):
    mesh, k = mesh_and_k
    com = com_vertices(mesh)
    i = com[len(com) // 2]
    nb = mesh.edges[(mesh.edges == i).any(axis=1)]
    j = nb[0, 1] if nb[0, 0] == i else nb[0, 0]
    edge = np.linalg.norm(mesh.vertices[j] - mesh.vertices[i])
    small = mesh.vertices.copy()
    small[i] += 0.05 * edge * np.array([1.0, 0.5])
    folded = mesh.vertices.copy()
    folded[i] += 1.5 * (mesh.vertices[j] - mesh.vertices[i])
    e_small, e_fold = k.energy(small), k.energy(folded)
    assert e_small > 1e-8
    assert e_fold > 100 * e_small


def test_autograd_matches_finite_differences(mesh_and_k):
    mesh, k = mesh_and_k
    K = k.to_torch()
    rng = np.random.default_rng(0)
    v0 = torch.tensor(mesh.vertices + rng.normal(scale=1e-3, size=mesh.vertices.shape), requires_grad=True)
    e = ((K @ v0.reshape(-1, 1)) ** 2).sum()
    (g,) = torch.autograd.grad(e, v0)
    i = int(com_vertices(mesh)[3])
    h = 1e-6
    for d in range(2):
        vp, vm = v0.detach().clone(), v0.detach().clone()
        vp[i, d] += h
        vm[i, d] -= h
        fd = (k.energy(vp.numpy()) - k.energy(vm.numpy())) / (2 * h)
        assert g[i, d].item() == pytest.approx(fd, rel=1e-5, abs=1e-10)
