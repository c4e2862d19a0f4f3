"""NeuralFoil's published network evaluated in torch (weights read from the installed package).

Same inputs, the alpha-symmetry fusion, the out-of-distribution confidence and output scalings as
``neuralfoil.get_aero_from_kulfan_parameters``; gradients flow to the Kulfan parameters.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import torch

from aero_opt.errors import ConfigError

MODEL_SIZES = ("xxsmall", "xsmall", "small", "medium", "large", "xlarge", "xxlarge", "xxxlarge")
N_BL = 32  # boundary-layer stations per side (neuralfoil Data.N)


def _weights_dir() -> Path:
    import neuralfoil

    return Path(neuralfoil.__file__).resolve().parent / "nn_weights_and_biases"


@lru_cache(maxsize=None)
def _parameters(model_size: str) -> tuple[list[tuple[np.ndarray, np.ndarray]], dict[str, np.ndarray]]:
    if model_size not in MODEL_SIZES:
        raise ConfigError(f"unknown NeuralFoil model_size '{model_size}'; choose one of: {', '.join(MODEL_SIZES)}")
    raw = dict(np.load(_weights_dir() / f"nn-{model_size}.npz"))
    idx = sorted({int(k.split(".")[1]) for k in raw})
    layers = [(raw[f"net.{i}.weight"], raw[f"net.{i}.bias"]) for i in idx]
    dist = dict(np.load(_weights_dir() / "scaled_input_distribution.npz"))
    return layers, dist


def bl_x_points() -> np.ndarray:
    """Chord stations ``(32,)`` of the boundary-layer outputs."""
    return (np.arange(N_BL) + 0.5) / N_BL


def _mlp(x: torch.Tensor, layers) -> torch.Tensor:
    for i, (w, b) in enumerate(layers):
        x = x @ torch.as_tensor(w, dtype=x.dtype, device=x.device).T + torch.as_tensor(b, dtype=x.dtype, device=x.device)
        if i < len(layers) - 1:
            x = x * torch.sigmoid(x)  # swish
    return x


def _mahalanobis2(x: torch.Tensor, dist: dict) -> torch.Tensor:
    mean = torch.as_tensor(dist["mean_inputs_scaled"], dtype=x.dtype, device=x.device)
    inv = torch.as_tensor(dist["inv_cov_inputs_scaled"], dtype=x.dtype, device=x.device)
    d = x - mean
    return ((d @ inv) * d).sum(-1)


def evaluate(kulfan: dict[str, torch.Tensor], alpha: torch.Tensor, reynolds: torch.Tensor, n_crit: float = 9.0,
             xtr_upper: float = 1.0, xtr_lower: float = 1.0, model_size: str = "xlarge") -> dict[str, torch.Tensor]:  # fmt: skip
    """NeuralFoil outputs for a batch.

    Shapes:
        kulfan: ``upper_weights``/``lower_weights`` ``(B, 8)``, ``leading_edge_weight``/``TE_thickness`` ``(B,)``;
        alpha (deg), reynolds: ``(B,)``. Returns ``CL``, ``CD``, ``CM``, ``analysis_confidence`` ``(B,)`` and
        ``upper_ue``/``lower_ue`` ``(B, 32)`` (edge velocity over freestream at :func:`bl_x_points`).
    """
    layers, dist = _parameters(model_size)
    a = torch.deg2rad(alpha)
    ones = torch.ones_like(alpha)
    x = torch.cat([kulfan["upper_weights"], kulfan["lower_weights"],
                   torch.stack([kulfan["leading_edge_weight"], kulfan["TE_thickness"] * 50, torch.sin(2 * a),
                                torch.cos(a), 1 - torch.cos(a) ** 2, (torch.log(reynolds) - 12.5) / 3.5,
                                ones * (n_crit - 9) / 4.5, ones * xtr_upper, ones * xtr_lower], dim=-1)], dim=-1)  # fmt: skip
    n_in = x.shape[-1]
    y = _mlp(x, layers)
    y = torch.cat([y[:, :1] - _mahalanobis2(x, dist).unsqueeze(-1) / (2 * n_in), y[:, 1:]], dim=-1)
    xf = torch.cat([-x[:, 8:16], -x[:, :8], -x[:, 16:17], x[:, 17:18], -x[:, 18:19], x[:, 19:23], x[:, 24:25],
                    x[:, 23:24]], dim=-1)  # fmt: skip
    yf = _mlp(xf, layers)
    yf = torch.cat([yf[:, :1] - _mahalanobis2(xf, dist).unsqueeze(-1) / (2 * n_in), yf[:, 1:]], dim=-1)
    n = N_BL
    yu = torch.cat([yf[:, 0:1], -yf[:, 1:2], yf[:, 2:3], -yf[:, 3:4], yf[:, 5:6], yf[:, 4:5],
                    yf[:, 6 + 3 * n : 6 + 5 * n], -yf[:, 6 + 5 * n : 6 + 6 * n],
                    yf[:, 6 : 6 + 2 * n], -yf[:, 6 + 2 * n : 6 + 3 * n]], dim=-1)  # fmt: skip
    fused = (y + yu) / 2
    return {"analysis_confidence": torch.sigmoid(fused[:, 0]), "CL": fused[:, 1] / 2,
            "CD": torch.exp((fused[:, 2] - 2) * 2), "CM": fused[:, 3] / 20,
            "upper_ue": fused[:, 6 + 2 * n : 6 + 3 * n], "lower_ue": fused[:, 6 + 5 * n : 6 + 6 * n]}  # fmt: skip
