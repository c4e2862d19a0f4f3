import numpy as np
import pytest

from aero_opt.errors import MeshError
from aero_opt.mesh.model import Mesh, load_mesh

from .helpers import annulus


def test_edges_areas_and_orientation():
    m = annulus(20, 4)
    assert m.n_cells == 60 and m.n_vertices == 80
    assert len(m.edges) == 20 * 4 + 20 * 3  # rings + spokes
    assert np.all(m.signed_areas() > 0)
    r = np.geomspace(0.5, 5, 4)
    ring = 0.5 * 20 * np.sin(2 * np.pi / 20) * (r[1:] ** 2 - r[:-1] ** 2)
    assert m.signed_areas().sum() == pytest.approx(ring.sum(), rel=1e-12)


def test_save_load_exact_round_trip(tmp_path, templates):
    for mesh in (annulus(), templates["hybrid"]):
        p = mesh.save(tmp_path / f"{mesh.name}.npz")
        back = load_mesh(p)
        for key in ("vertices", "cell_vertices", "cell_offsets", "surface", "farfield", "movable"):
            assert np.array_equal(getattr(back, key), getattr(mesh, key)), key
            assert getattr(back, key).dtype == getattr(mesh, key).dtype
        assert back.name == mesh.name and back.meta == mesh.meta


def test_load_rejects_other_files(tmp_path):
    (tmp_path / "x.npz").write_bytes(b"not a zip")
    with pytest.raises(MeshError, match="x.npz"):
        load_mesh(tmp_path / "x.npz")
    with pytest.raises(MeshError, match="no such file"):
        load_mesh(tmp_path / "missing.npz")


def test_invalid_meshes_rejected():
    m = annulus(10, 3)
    with pytest.raises(MeshError, match="refers to vertex"):
        Mesh(m.vertices, m.cell_vertices + 100, m.cell_offsets, m.surface, m.farfield, m.movable)
    bad = m.vertices.copy()
    bad[3, 0] = np.nan
    with pytest.raises(MeshError, match="NaN"):
        m.with_vertices(bad)
    with pytest.raises(MeshError, match="shape"):
        m.with_vertices(bad[:-1])
