"""Kulfan CST parameterisation (class x^0.5 (1 - x), Bernstein shape functions) and least-squares fits."""

from __future__ import annotations

from math import comb

import numpy as np


def _basis(x: np.ndarray, n_weights: int) -> np.ndarray:
    n = n_weights - 1
    x = np.clip(x, 0.0, 1.0)
    cls = np.sqrt(x) * (1.0 - x)
    return np.stack([cls * comb(n, i) * x**i * (1 - x) ** (n - i) for i in range(n_weights)], axis=1)


def cst_fit(upper: np.ndarray, lower: np.ndarray, n_weights: int = 8) -> tuple[np.ndarray, np.ndarray, float]:
    """Fit upper and lower CST weights and a shared trailing-edge half-thickness.

    Args:
        upper, lower: ``(k, 2)`` points of each surface (normalised chord).

    Returns:
        ``(w_upper (n,), w_lower (n,), te)``.
    """
    bu, bl = _basis(upper[:, 0], n_weights), _basis(lower[:, 0], n_weights)
    a = np.zeros((len(upper) + len(lower), 2 * n_weights + 1))
    a[: len(upper), :n_weights] = bu
    a[len(upper) :, n_weights : 2 * n_weights] = bl
    a[: len(upper), -1] = upper[:, 0]
    a[len(upper) :, -1] = -lower[:, 0]
    rhs = np.concatenate([upper[:, 1], lower[:, 1]])
    sol, *_ = np.linalg.lstsq(a, rhs, rcond=None)
    return sol[:n_weights], sol[n_weights : 2 * n_weights], float(sol[-1])


def cst_eval(w: np.ndarray, x: np.ndarray, te: float = 0.0) -> np.ndarray:
    """Surface ordinates ``(k,)`` at chord positions ``x``."""
    return _basis(x, len(w)) @ w + x * te
