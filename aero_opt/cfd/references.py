"""Independent low-speed reference: NeuralFoil (a network trained on XFoil polars).

Debian's xfoil 6.99 binary stops with SIGFPE after its first viscous point
on this machine, so NeuralFoil stands in for it.
"""

from __future__ import annotations

import numpy as np


def neuralfoil_polar(coords: np.ndarray, reynolds: float, alphas: list[float],
                     model_size: str = "xxxlarge") -> dict[float, dict[str, float]]:  # fmt: skip
    """NeuralFoil prediction (``alpha -> {"cl", "cd", "cm", "confidence"}``)."""
    import neuralfoil as nf

    out = {}
    for a in alphas:
        r = nf.get_aero_from_coordinates(coordinates=coords, alpha=a, Re=reynolds, model_size=model_size)
        out[float(a)] = {k: float(np.ravel(r[src])[0]) for k, src in
                         (("cl", "CL"), ("cd", "CD"), ("cm", "CM"), ("confidence", "analysis_confidence"))}  # fmt: skip
    return out
