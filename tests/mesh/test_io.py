import numpy as np
import pytest

from aero_opt.airfoils import read_dat
from aero_opt.mesh.io import export_all, write_su2
from aero_opt.mesh.model import load_mesh, mesh_from_cells


@pytest.fixture(scope="module")
def exported(tmp_path_factory, templates):
    out = tmp_path_factory.mktemp("hybrid")
    export_all(templates["hybrid"], out)
    return templates["hybrid"], out


def test_all_files_written(exported):
    mesh, out = exported
    for name in ("mesh.npz", "mesh.vtu", "mesh.su2", "mesh.msh", "surface.dat", "mesh.png",
                 "constant/polyMesh/points", "constant/polyMesh/faces", "constant/polyMesh/owner",
                 "constant/polyMesh/neighbour", "constant/polyMesh/boundary", "system/controlDict"):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary leftovers
    assert np.array_equal(load_mesh(out / "mesh.npz").vertices, mesh.vertices)


def test_openfoam_boundary_patches(exported):
    mesh, out = exported
    text = (out / "constant/polyMesh/boundary").read_text()
    assert "airfoil" in text and "wall" in text and "farfield" in text and "empty" in text
    assert f"nFaces          {len(mesh.surface)};" in text


def test_vtu_reads_back(exported):
    import pyvista as pv

    mesh, out = exported
    grid = pv.read(out / "mesh.vtu")
    assert grid.n_points == mesh.n_vertices and grid.n_cells == mesh.n_cells
    assert np.allclose(grid.points[:, :2], mesh.vertices)
    assert int(grid.point_data["movable"].sum()) == int(mesh.movable.sum())


def test_su2_reads_back_with_su2fmt(exported):
    import su2fmt

    mesh, out = exported
    parsed = su2fmt.parse_mesh(str(out / "mesh.su2"))
    assert parsed.dim == 2
    assert parsed.vertices.shape[0] == mesh.n_vertices
    assert np.allclose(np.asarray(parsed.vertices)[:, :2], mesh.vertices)
    assert parsed.polygon_count == mesh.n_cells
    assert set(parsed.markers) == {"airfoil", "farfield"}
    assert len(parsed.markers["airfoil"]) == 2 * len(mesh.surface)  # two vertex indices per line element


def test_msh_reads_back_with_gmsh(exported):
    import gmsh

    mesh, out = exported
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(out / "mesh.msh"))
        tags, coords, _ = gmsh.model.mesh.getNodes()
        names = {gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
    finally:
        gmsh.finalize()
    assert len(tags) == mesh.n_vertices
    assert np.allclose(coords.reshape(-1, 3)[np.argsort(tags), :2], mesh.vertices)
    assert names == {"airfoil", "farfield", "fluid"}


def test_surface_dat_reads_back(exported):
    mesh, out = exported
    foil = read_dat(out / "surface.dat")
    assert np.allclose(foil.coords[:-1], mesh.surface_points(), atol=1e-9)
    assert foil.is_closed


def test_su2_rejects_polygons(tmp_path):
    from aero_opt.errors import MeshError

    v = np.array([[0, 0], [1, 0], [2, 0.5], [1, 1], [0, 1]], float)
    m = mesh_from_cells(v, [[0, 1, 2, 3, 4]], surface=np.arange(5), farfield=np.zeros(0, int), movable=np.ones(5, bool))
    with pytest.raises(MeshError, match="triangles and quads"):
        write_su2(m, tmp_path / "x.su2")
    assert not (tmp_path / "x.su2").exists()
