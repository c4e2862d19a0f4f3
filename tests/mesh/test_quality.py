"""Built-in metrics against known answers and against the real checkMesh."""

import numpy as np
import pytest

from aero_opt.mesh.checkmesh import run_checkmesh
from aero_opt.mesh.model import mesh_from_cells
from aero_opt.mesh.quality import mesh_quality

from .helpers import annulus, folded

FIELDS = ("E1", "E2", "E3", "E4", "Q1", "Q2", "Q3", "Q4", "max_aspect_ratio")


def _square_grid(n=6, shear=0.0):
    x, y = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    v = np.column_stack([x.ravel() + shear * y.ravel(), y.ravel()])
    cells = [[j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i] for j in range(n - 1) for i in range(n - 1)]
    # The whole outer boundary serves as the wall loop (counter-clockwise).
    surf = np.concatenate([np.arange(n - 1), n - 1 + n * np.arange(n - 1), n * n - 1 - np.arange(n - 1),
                           n * (n - 1) - n * np.arange(n - 1)])  # fmt: skip
    return mesh_from_cells(v, cells, surface=surf, farfield=np.zeros(0, int), movable=np.ones(n * n, bool))


def test_uniform_grid_is_perfect():
    from aero_opt.mesh.polymesh import extrude
    from aero_opt.mesh.quality import cell_centres_and_volumes, face_centres_and_areas, face_orthogonality

    m = _square_grid()
    poly = extrude(m, span=1.0)
    fc, fa = face_centres_and_areas(poly)
    cc, vol = cell_centres_and_volumes(poly, fc, fa)
    assert np.allclose(vol, 1.0)
    assert np.allclose(face_orthogonality(poly, fa, cc), 1.0)


def test_sheared_grid_known_non_orthogonality():
    # Shearing x by 0.5 y tilts the vertical faces by atan(0.5) = 26.565 deg.
    from aero_opt.mesh.polymesh import extrude
    from aero_opt.mesh.quality import cell_centres_and_volumes, face_centres_and_areas, face_orthogonality

    poly = extrude(_square_grid(shear=0.5))
    fc, fa = face_centres_and_areas(poly)
    cc, _ = cell_centres_and_volumes(poly, fc, fa)
    angles = np.rad2deg(np.arccos(np.clip(face_orthogonality(poly, fa, cc), -1, 1)))
    assert angles.max() == pytest.approx(np.rad2deg(np.arctan(0.5)), abs=1e-9)


def test_folded_mesh_has_errors():
    q = mesh_quality(folded(annulus(), count=4))
    assert q.E1 > 0 and q.E2 > 0 and not q.ok


def _assert_matches(ours, report):
    for f in FIELDS:
        a, b = getattr(ours, f), getattr(report, f)
        if isinstance(a, int):
            assert a == b, f
        else:  # checkMesh prints 12 significant digits here; near-zero skewness is round-off
            assert a == pytest.approx(b, rel=1e-5, abs=1e-6), f


@pytest.mark.parametrize("case", ["smooth", "distorted", "folded"])
def test_matches_checkmesh_on_distorted_meshes(openfoam, case):
    mesh = {"smooth": annulus(), "distorted": annulus(noise=0.05, seed=1), "folded": folded(annulus(), 5)}[case]
    report = run_checkmesh(mesh)
    _assert_matches(mesh_quality(mesh), report)
    assert report.mesh_ok == (case == "smooth")


@pytest.mark.parametrize("name", ["default", "coarse", "tri-coarse", "tri-fine", "hybrid"])
def test_templates_pass_checkmesh_and_metrics_match(openfoam, templates, name):
    mesh = templates[name]
    report = run_checkmesh(mesh)
    assert report.mesh_ok, report.text[-2000:]
    _assert_matches(mesh_quality(mesh), report)


@pytest.mark.slow
def test_tm_a_passes_checkmesh(openfoam, templates):
    mesh = templates["tm-a"]
    report = run_checkmesh(mesh)
    assert report.mesh_ok, report.text[-2000:]
    _assert_matches(mesh_quality(mesh), report)


@pytest.mark.parametrize("name", ["default", "hybrid"])
def test_perturbed_templates_match_checkmesh(openfoam, templates, name):
    # Random displacements of the deformation area, large enough to fold cells near the wall.
    mesh = templates[name]
    rng = np.random.default_rng(7)
    v = mesh.vertices.copy()
    mv = mesh.movable
    v[mv] += rng.normal(scale=2e-3, size=(int(mv.sum()), 2))
    bent = mesh.with_vertices(v)
    _assert_matches(mesh_quality(bent), run_checkmesh(bent))
