"""Surface Cp plots shared by ``predict``, the surrogate accuracy report and studies."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write
from aero_opt.mesh.loops import split_sides


def plot_cp_curves(curves: list[tuple[str, np.ndarray, np.ndarray]], path: str | Path, title: str = "",
                   ax=None) -> Path | None:  # fmt: skip
    """-Cp against x/c for each ``(label, surface (S, 2), cp (S,))``, both sides of each loop in one style.

    A curve without one Cp per vertex (a surrogate that predicts forces only) is left out; with no curve
    left nothing is drawn and ``None`` is returned.
    """
    curves = [(label, s, cp) for label, s, cp in curves if np.asarray(cp).size == len(s) > 0]
    if not curves:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    styles = ["-", "--", ":", "-."]
    colors = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]  # 8 distinct curves
    for i, (label, surface, cp) in enumerate(curves):
        surface, cp = np.asarray(surface), np.asarray(cp)
        upper, lower = split_sides(surface)
        style = styles[i % len(styles)]
        ax.plot(surface[upper, 0], -cp[upper], style, color=colors[i % len(colors)], label=f"{label} (upper)")
        ax.plot(surface[lower, 0], -cp[lower], style, color=colors[i % len(colors)], alpha=0.55, label=f"{label} (lower)")
    ax.set_xlabel("x / c")
    ax.set_ylabel("-Cp")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(textwrap.fill(title, 90), fontsize=9)  # a long spec and several models' errors stay on the figure
    if not own:
        return None
    fig.tight_layout()
    out = atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return out
