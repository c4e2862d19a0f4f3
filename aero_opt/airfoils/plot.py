"""PNG picture of an airfoil outline."""

from __future__ import annotations

from pathlib import Path

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.io_utils import atomic_write


def plot_airfoil(airfoil: Airfoil, path: str | Path) -> Path:
    """Write a PNG of the outline with its sample points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 3.2), dpi=110)
    xy = airfoil.coords
    ax.plot(xy[:, 0], xy[:, 1], "-", color="#1f77b4", lw=1.0)
    ax.plot(xy[:, 0], xy[:, 1], ".", color="#d62728", ms=3)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(f"{airfoil.name}: {airfoil.n_points} points, max thickness {airfoil.max_thickness():.4f} c")
    fig.tight_layout()
    out = atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return out
