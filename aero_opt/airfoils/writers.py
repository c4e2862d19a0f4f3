"""Write outlines as Selig ``.dat`` files, atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write_text


def write_dat(path: str | Path, name: str, coords: np.ndarray) -> Path:
    """Write ``coords`` ``(n, 2)`` in Selig format with a name line."""
    lines = [name] + [f"{x: .10f} {y: .10f}" for x, y in np.asarray(coords)]
    return atomic_write_text(Path(path), "\n".join(lines) + "\n")
