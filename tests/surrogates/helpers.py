"""Synthetic CFD samples and a tiny trained GCNN for fast surrogate tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.cfd.store import Sample, SampleStore


def ellipse_loop(n: int = 64, thickness: float = 0.12, camber: float = 0.0) -> np.ndarray:
    """A closed loop ``(n, 2)`` from the trailing edge over the upper side (counter-clockwise)."""
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    x = 0.5 + 0.5 * np.cos(t)
    y = 0.5 * thickness * np.sin(t) + camber * np.sin(np.pi * x)
    return np.stack([x, y], axis=1)


def synthetic_store(path: Path, n: int = 12, vertices: int = 64) -> Path:
    """Samples whose 'Cp' is a smooth function of the shape; Cd/Cl are their pressure integrals."""
    import torch

    from surrogates.forces import pressure_force_coefficients

    rng = np.random.default_rng(0)
    with SampleStore(path) as store:
        for i in range(n):
            s = ellipse_loop(vertices, thickness=rng.uniform(0.08, 0.16), camber=rng.uniform(0.0, 0.04))
            cp = 1.0 - 4.0 * (s[:, 1] / 0.1) ** 2 * 0.1 + 0.3 * s[:, 0]
            cd, cl = pressure_force_coefficients(torch.tensor(s)[None], torch.tensor(cp)[None])
            store.put(Sample(key=f"s{i:02d}", spec=f"synthetic:{i}", source="test", status="converged",
                             conditions={"alpha": 0.0, "mach": 0.85}, template="coarse", cd=float(cd), cl=float(cl),
                             surface=s, cp=cp, p=cp, latent=np.zeros(4)))  # fmt: skip
        store.put(Sample(key="zz-failed", spec="synthetic:bad", source="test", status="failed", reason="diverged",
                         conditions={"alpha": 0.0, "mach": 0.85}, template="coarse"))  # fmt: skip
    return path


def tiny_gcnn(tmp: Path, network: str = "gcnn", epochs: int = 3) -> Path:
    from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate

    db = synthetic_store(tmp / "data.sqlite")
    cfg = SurrogateTrainConfig(data=str(db), network=network, hidden=8, blocks=2, layers_per_block=2, epochs=epochs,
                               batch_size=4, holdout=0.25, device="cpu", checkpoint_every=2)  # fmt: skip
    return train_surrogate(cfg, tmp / f"train-{network}", progress=False)
