"""Mesh export: OpenFOAM case, VTK, SU2, Gmsh, surface .dat and PNG."""

from __future__ import annotations

from pathlib import Path

from aero_opt.mesh.io.formats import write_msh, write_su2, write_surface_dat, write_vtu
from aero_opt.mesh.io.openfoam import write_openfoam_case
from aero_opt.mesh.io.plot import plot_mesh
from aero_opt.mesh.model import Mesh


def export_all(mesh: Mesh, out: str | Path) -> dict[str, Path]:
    """Write every format into ``out``: ``mesh.npz``, ``mesh.vtu``, ``mesh.su2``,
    ``mesh.msh``, ``surface.dat``, ``mesh.png`` and the OpenFOAM case (``constant/``, ``system/``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = {
        "mesh": mesh.save(out / "mesh.npz"),
        "vtu": write_vtu(mesh, out / "mesh.vtu"),
        "su2": write_su2(mesh, out / "mesh.su2"),
        "msh": write_msh(mesh, out / "mesh.msh"),
        "surface": write_surface_dat(mesh, out / "surface.dat"),
        "openfoam": write_openfoam_case(mesh, out),
        "png": plot_mesh(mesh, out / "mesh.png"),
    }
    return written


__all__ = ["export_all", "plot_mesh", "write_msh", "write_openfoam_case", "write_su2", "write_surface_dat", "write_vtu"]
