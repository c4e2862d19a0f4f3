"""Files written for a CFD run: result.json, force history, Cp plot and flow-field .vtu."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from aero_opt.cfd.foam_files import read_internal_field, time_dirs
from aero_opt.cfd.result import CFDResult
from aero_opt.io_utils import atomic_write, atomic_write_text
from aero_opt.mesh.model import Mesh


def write_history_csv(result: CFDResult, path: Path) -> Path:
    keys = [k for k in ("Time", "Cd", "Cl", "CmPitch", "Cm") if k in result.history]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["iteration" if k == "Time" else k for k in keys])
    for row in zip(*(result.history[k] for k in keys)):
        w.writerow([f"{v:.10g}" for v in row])
    return atomic_write_text(path, buf.getvalue())


def plot_cp(mesh: Mesh, result: CFDResult, path: Path, title: str = "") -> Path:
    """Surface Cp against x/c, upper and lower surface, -Cp up (as in the paper's Fig. 17)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = mesh.surface_points()
    le = int(np.argmin(pts[:, 0]))
    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    upper = np.arange(0, le + 1)
    lower = np.arange(le, len(pts))
    ax.plot(pts[upper, 0], -result.cp[upper], "-", color="#d62728", label="upper")
    ax.plot(pts[lower, 0], -result.cp[lower], "-", color="#1f77b4", label="lower")
    ax.set_xlabel("x / c")
    ax.set_ylabel("-Cp")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title or f"{result.case}: Cd = {result.cd:.5f}, Cl = {result.cl:.4f} ({result.status.value})")
    fig.tight_layout()
    out = atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return out


def write_flow_vtu(mesh: Mesh, case: Path, path: Path, gamma: float = 1.4, r_gas: float | None = None) -> Path:
    """The latest solution's cell fields on the 2D mesh as ``.vtu`` (ParaView opens it)."""
    from aero_opt.mesh.io.formats import to_pyvista

    times = [t for t in time_dirs(case) if t[0] > 0]
    if not times:
        raise FileNotFoundError(f"{case}: no solution time folder")
    folder = times[-1][1]
    grid = to_pyvista(mesh)
    for f in sorted(folder.iterdir()):
        if f.is_file() and not f.name.startswith("."):
            try:
                grid.cell_data[f.name] = read_internal_field(f, mesh.n_cells)
            except Exception:  # noqa: BLE001 - skip fields that are not plain ASCII volume fields
                continue
    if r_gas and "U" in grid.cell_data and "T" in grid.cell_data:
        grid.cell_data["Ma"] = np.linalg.norm(grid.cell_data["U"], axis=1) / np.sqrt(gamma * r_gas * grid.cell_data["T"])
    return atomic_write(path, lambda tmp: grid.save(str(tmp)))
