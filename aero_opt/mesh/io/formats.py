"""VTK (.vtu), SU2 (.su2), Gmsh (.msh 2.2) and surface (.dat) writers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.airfoils.writers import write_dat
from aero_opt.errors import MeshError
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import extrude

_VTK_TYPES = {3: 5, 4: 9}  # VTK_TRIANGLE, VTK_QUAD; others are VTK_POLYGON (7)
_SU2_TYPES = {3: 5, 4: 9}
_MSH_TYPES = {3: 2, 4: 3}


def to_pyvista(mesh: Mesh):
    """The mesh as a pyvista ``UnstructuredGrid`` at z = 0 (triangles, quads, polygons)."""
    import pyvista as pv

    sizes = mesh.cell_sizes
    cells = np.insert(mesh.cell_vertices, mesh.cell_offsets[:-1], sizes)
    types = np.array([_VTK_TYPES.get(int(s), 7) for s in sizes], dtype=np.uint8)
    return pv.UnstructuredGrid(cells, types, np.column_stack([mesh.vertices, np.zeros(mesh.n_vertices)]))


def write_vtu(mesh: Mesh, path: str | Path) -> Path:
    """Write an unstructured-grid ``.vtu`` with point data ``movable``, ``surface``, ``farfield``."""
    grid = to_pyvista(mesh)
    flags = {"movable": mesh.movable, "surface": np.isin(np.arange(mesh.n_vertices), mesh.surface),
             "farfield": np.isin(np.arange(mesh.n_vertices), mesh.farfield)}  # fmt: skip
    for key, val in flags.items():
        grid.point_data[key] = val.astype(np.uint8)
    return atomic_write(Path(path), lambda tmp: grid.save(str(tmp.with_suffix(".vtu")) if tmp.suffix != ".vtu" else str(tmp)))


def _boundary_edges(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Wall ``(S, 2)`` and farfield ``(B, 2)`` boundary edges, oriented as in their cells."""
    poly = extrude(mesh)
    return poly.side_faces("airfoil")[0][:, :2], poly.side_faces("farfield")[0][:, :2]


def write_su2(mesh: Mesh, path: str | Path) -> Path:
    """Write a 2D SU2 mesh with markers ``airfoil`` and ``farfield``."""
    bad = ~np.isin(mesh.cell_sizes, list(_SU2_TYPES))
    if bad.any():
        raise MeshError(f"{mesh.name}: SU2 supports triangles and quads only ({int(bad.sum())} other cells)")
    wall, far = _boundary_edges(mesh)
    lines = ["NDIME= 2", f"NELEM= {mesh.n_cells}"]
    for k, c in enumerate(mesh.cells()):
        lines.append(f"{_SU2_TYPES[len(c)]} {' '.join(map(str, c.tolist()))} {k}")
    lines.append(f"NPOIN= {mesh.n_vertices}")
    lines += [f"{x!r} {y!r} {i}" for i, (x, y) in enumerate(mesh.vertices.tolist())]
    lines.append("NMARK= 2")
    for tag, edges in (("airfoil", wall), ("farfield", far)):
        lines += [f"MARKER_TAG= {tag}", f"MARKER_ELEMS= {len(edges)}"]
        lines += [f"3 {a} {b}" for a, b in edges.tolist()]
    return atomic_write_text(Path(path), "\n".join(lines) + "\n")


def write_msh(mesh: Mesh, path: str | Path) -> Path:
    """Write Gmsh MSH 2.2 (ASCII) with physical groups airfoil (1), farfield (2) and fluid (3)."""
    bad = ~np.isin(mesh.cell_sizes, list(_MSH_TYPES))
    if bad.any():
        raise MeshError(f"{mesh.name}: .msh export supports triangles and quads only ({int(bad.sum())} other cells)")
    wall, far = _boundary_edges(mesh)
    out = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$PhysicalNames", "3",
           '1 1 "airfoil"', '1 2 "farfield"', '2 3 "fluid"', "$EndPhysicalNames", "$Nodes", str(mesh.n_vertices)]  # fmt: skip
    out += [f"{i + 1} {x!r} {y!r} 0" for i, (x, y) in enumerate(mesh.vertices.tolist())]
    out += ["$EndNodes", "$Elements", str(len(wall) + len(far) + mesh.n_cells)]
    k = 1
    for phys, edges in ((1, wall), (2, far)):
        for a, b in edges.tolist():
            out.append(f"{k} 1 2 {phys} {phys} {a + 1} {b + 1}")
            k += 1
    for c in mesh.cells():
        out.append(f"{k} {_MSH_TYPES[len(c)]} 2 3 3 {' '.join(str(v + 1) for v in c.tolist())}")
        k += 1
    out.append("$EndElements")
    return atomic_write_text(Path(path), "\n".join(out) + "\n")


def write_surface_dat(mesh: Mesh, path: str | Path) -> Path:
    """Write the airfoil surface vertices in loop (Selig) order, closing at the trailing edge."""
    pts = mesh.surface_points()
    return write_dat(path, f"{mesh.name} surface", np.vstack([pts, pts[:1]]))
