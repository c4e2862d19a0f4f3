"""Latent-space views (paper Appendix A): interpolation between codes and the top principal directions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from aero_opt.io_utils import atomic_write
from aero_opt.representation.autodecoder import AutoDecoder


def principal_directions(model: AutoDecoder, k: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Top-``k`` eigenvectors ``(k, d)`` and eigenvalues of Theta_{1,z}^T Theta_{1,z} (Eq. 27-28)."""
    w = model.net.z_lin.weight.detach().double().cpu().numpy()  # (hidden, d)
    vals, vecs = np.linalg.eigh(w.T @ w)
    order = np.argsort(vals)[::-1][:k]
    return vecs[:, order].T, vals[order]


def _surfaces(model: AutoDecoder, codes: torch.Tensor) -> np.ndarray:
    with torch.no_grad():
        return model.surface(codes.to(model.device, torch.float32)).double().cpu().numpy()


def plot_exploration(model: AutoDecoder, out: str | Path, i: int = 0, j: int = 1, steps: int = 5,
                     scale: float = 2.0) -> list[Path]:  # fmt: skip
    """Write ``interpolation.png`` (codes ``i`` to ``j``) and ``principal_directions.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if model.codes is None:
        raise ValueError("the model has no training codes to explore")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    z1, z2 = model.codes[i], model.codes[j]
    w = torch.linspace(0, 1, steps)
    surf = _surfaces(model, torch.stack([(1 - t) * z1 + t * z2 for t in w]))
    fig, axes = plt.subplots(1, steps, figsize=(3 * steps, 2.2), dpi=110)
    for ax, s, t in zip(axes, surf, w):
        ax.fill(s[:, 0], s[:, 1], color="#9ecae1", ec="#08519c")
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title(f"w1 = {1 - float(t):.2f}")
    fig.tight_layout()
    p1 = atomic_write(out / "interpolation.png", lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)

    dirs, vals = principal_directions(model, 3)
    base = model.codes.mean(0)
    spread = float(model.codes.std(0).norm())
    fig, axes = plt.subplots(3, 3, figsize=(9, 4.5), dpi=110)
    for r, (d, lam) in enumerate(zip(dirs, vals)):
        dz = torch.as_tensor(d, dtype=torch.float32) * scale * spread
        for c, sign in enumerate((-1.0, 0.0, 1.0)):
            s = _surfaces(model, (base + sign * dz)[None])[0]
            ax = axes[r, c]
            ax.fill(s[:, 0], s[:, 1], color="#fdd0a2" if sign else "#d9d9d9", ec="#a63603")
            ax.set_aspect("equal")
            ax.axis("off")
            ax.set_title(f"PC{r + 1} {'-+'[int(sign > 0)] if sign else 'mean'}")
    fig.suptitle("top principal directions of Theta_1,z (eigenvalues " + ", ".join(f"{v:.3g}" for v in vals) + ")")
    fig.tight_layout()
    p2 = atomic_write(out / "principal_directions.png", lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    return [p1, p2]
