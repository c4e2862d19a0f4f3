"""Study plots: shape evolution (Fig. 19), Cd history, surface Cp before/after, and the batch Cd chart (Fig. 18)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    plt = _plt()
    fig.tight_layout()
    out = atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return out


def _closed(s: np.ndarray) -> np.ndarray:
    return np.vstack([s, s[:1]])


def plot_shape_evolution(snapshots: dict[int, np.ndarray], initial: np.ndarray, final: np.ndarray, path: Path,
                         title: str = "") -> Path:  # fmt: skip
    """Shapes every few iterations from pink to red over the initial airfoil in black (paper Fig. 19)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(10, 3.8), dpi=110)
    its = sorted(snapshots)
    cmap = plt.get_cmap("Reds")
    for k, it in enumerate(its):
        ax.plot(*_closed(snapshots[it]).T, color=cmap(0.2 + 0.7 * k / max(len(its) - 1, 1)), lw=0.7)
    ax.plot(*_closed(initial).T, color="black", lw=1.4, label="initial")
    ax.plot(*_closed(final).T, color="#b00000", lw=1.6, label="optimised")
    ax.set_aspect("equal")
    ax.set_xlabel("x / c")
    ax.set_ylabel("y / c")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_title(title or f"shape every {its[1] - its[0] if len(its) > 1 else 1} iterations")
    return _save(fig, path)


def plot_history(history: list[dict], path: Path, title: str = "", others: dict[str, list[dict]] | None = None,
                 label: str = "Cd (surrogate)") -> Path:  # fmt: skip
    """The surrogate's Cd (and the weighted penalties) over the iterations of ``history``, the winning run.
    ``others``: the other starts' histories by name, drawn thin. A history of one row (a start taken as it is,
    not optimised) is a marker with a dashed line across the plot."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    span = max([len(h) for h in [history, *(others or {}).values()]]) - 1
    for k, (name, h) in enumerate((others or {}).items()):
        colour = plt.get_cmap("tab10")(2 + k % 8)
        if len(h) == 1:
            ax.axhline(h[0]["cd"], color=colour, lw=0.8, ls="--", label=f"{name} (as it is)")
        else:
            ax.plot([r["iteration"] for r in h], [r["cd"] for r in h], color=colour, lw=0.8, label=name)
    it = [h["iteration"] for h in history]
    if len(history) == 1:
        ax.axhline(history[0]["cd"], color="#1f77b4", lw=1.4, ls="--", label=f"{label}, as it is")
        ax.plot([0], [history[0]["cd"]], "*", ms=12, color="#1f77b4")
        ax.set_xlim(0, max(span, 1))
    else:
        ax.plot(it, [h["cd"] for h in history], color="#1f77b4", label=label)
    ax.set_xlabel("iteration")
    ax.set_ylabel("Cd")
    ax.grid(alpha=0.3)
    pen = [h["total"] - h["objective"] for h in history]
    if len(history) > 1 and any(abs(p) > 0 for p in pen):
        ax2 = ax.twinx()
        ax2.semilogy(it, np.maximum(np.abs(pen), 1e-16), color="#d62728", lw=0.8, label="penalties")
        ax2.set_ylabel("weighted penalties", color="#d62728")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def plot_batch(rows: list[dict], path: Path, title: str = "") -> Path:
    """Initial and optimised Cd per airfoil, surrogate and (when present) CFD (paper Fig. 18)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(8, 0.32 * len(rows)), 4.8), dpi=110)
    x = np.arange(len(rows))
    ax.plot(x, [r["cd_initial"] for r in rows], "o", color="#7f7f7f", label="initial (surrogate)")
    ax.plot(x, [r["cd_optimized"] for r in rows], "o", color="#d62728", label="optimised (surrogate)")
    if any(r.get("cd_cfd_initial") is not None for r in rows):
        ax.plot(x, [r.get("cd_cfd_initial") or np.nan for r in rows], "s", mfc="none", color="#404040", label="initial (OpenFOAM)")
        ax.plot(x, [r.get("cd_cfd_optimized") or np.nan for r in rows], "s", mfc="none", color="#b00000",
                label="optimised (OpenFOAM)")  # fmt: skip
    ax.set_xticks(x)
    ax.set_xticklabels([r["spec"].split(":")[-1] for r in rows], rotation=90, fontsize=7)
    ax.set_ylabel("Cd")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def plot_starts(rows: list[dict], winner: str, path: Path, title: str = "") -> Path:
    """Each start's optimised objective (multi-start studies); infeasible ones hatched, the winner marked."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(rows)), 3.8), dpi=110)
    x = np.arange(len(rows))
    for i, r in enumerate(rows):
        colour = "#d62728" if r["start"] == winner else ("#1f77b4" if r["feasible"] else "#c7c7c7")
        ax.bar(i, r["objective"], color=colour, hatch="" if r["feasible"] else "//", edgecolor="#404040", linewidth=0.5)
    ax.set_xticks(x)
    ax.set_xticklabels([r["start"] for r in rows], rotation=90, fontsize=8)
    lo = min(r["objective"] for r in rows)
    ax.set_ylim(0.9 * lo if lo > 0 else None, None)
    ax.set_ylabel("objective after optimisation (surrogate)")
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title or "optimised objective per start (red: best feasible; hatched: infeasible)", fontsize=10)
    return _save(fig, path)
