"""PNG pictures of a mesh: the whole domain and a zoom on the airfoil."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write
from aero_opt.mesh.model import Mesh


def _draw(ax, mesh: Mesh, movable_cells: np.ndarray, highlight: np.ndarray | None, lw: float) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    polys = [mesh.vertices[c] for c in mesh.cells()]
    colors = np.where(movable_cells, "#cfe3f7", "#ffffff")
    if highlight is not None:
        colors = np.where(highlight, "#ff5a5a", colors)
    ax.add_collection(PolyCollection(polys, facecolors=colors, edgecolors="none"))
    ax.add_collection(LineCollection(mesh.vertices[mesh.edges], colors="#404040", linewidths=lw))
    surf = mesh.surface_points()
    ax.plot(np.append(surf[:, 0], surf[0, 0]), np.append(surf[:, 1], surf[0, 1]), color="#d62728", lw=1.2)
    ax.set_aspect("equal")


def plot_mesh(mesh: Mesh, path: str | Path, highlight: np.ndarray | None = None, title: str | None = None,
              zoom: tuple[float, float, float, float] = (-0.15, 1.25, -0.35, 0.35)) -> Path:  # fmt: skip
    """Write a PNG with the whole mesh (left) and a zoom on the airfoil (right).

    Cells of the deformation area (all vertices movable or on the surface) are
    shaded blue; ``highlight`` (``(C,)`` bool) marks cells in red.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    moving = mesh.movable.copy()
    moving[mesh.surface] = True
    cell_of = np.repeat(np.arange(mesh.n_cells), mesh.cell_sizes)
    movable_cells = np.bincount(cell_of, weights=moving[mesh.cell_vertices], minlength=mesh.n_cells) == mesh.cell_sizes

    fig, axes = plt.subplots(1, 2, figsize=(16, 7), dpi=110)
    _draw(axes[0], mesh, movable_cells, highlight, 0.15)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    pad = 0.02 * (hi - lo)
    axes[0].set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    axes[0].set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    axes[0].set_title("whole domain (blue: deformation area)")
    _draw(axes[1], mesh, movable_cells, highlight, 0.3)
    axes[1].set_xlim(zoom[0], zoom[1])
    axes[1].set_ylim(zoom[2], zoom[3])
    axes[1].set_title("airfoil")
    s = mesh.summary()
    fig.suptitle(title or f"{mesh.name}: {s['vertices']} vertices, {s['cells']} cells, "
                 f"{s['surface_vertices']} surface, {s['movable_vertices']} movable")  # fmt: skip
    fig.tight_layout()
    out = atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return out
