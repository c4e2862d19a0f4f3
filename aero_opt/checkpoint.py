"""Safe loading of the files aero-opt writes with ``torch.save``.

Every checkpoint (weights, training state, optimiser resume state, stored optimisation results) is read
with ``torch.load(..., weights_only=True)``: tensors, plain containers and numbers, numpy arrays, and the
few classes that modules allow-list with :func:`allow_globals` (the optimisation result types do, as they are
imported). A file that asks the unpickler for anything else (a
crafted ``--checkpoint`` carrying a callable, say) is refused with a :class:`CheckpointError` before any of
its code can run.
"""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path

import numpy as np
import torch

from aero_opt.errors import CheckpointError


def _numpy_globals() -> list:
    try:
        from numpy._core import multiarray  # numpy >= 2
    except ImportError:  # pragma: no cover - numpy 1.x
        from numpy.core import multiarray

    dtypes = [type(np.dtype(t)) for t in ("float16", "float32", "float64", "int32", "int64", "bool", "uint8")]
    return [np.ndarray, np.dtype, multiarray._reconstruct, multiarray.scalar, *dtypes]


SAFE_GLOBALS: list = _numpy_globals()


def allow_globals(*objs) -> None:
    """Let :func:`load_checkpoint` rebuild these classes (plain-data dataclasses and enums a module saves)."""
    SAFE_GLOBALS.extend(o for o in objs if o not in SAFE_GLOBALS)


def load_checkpoint(path: str | Path, map_location: str | torch.device | None = "cpu"):
    """Read a file written by aero-opt's ``torch.save``, allowing only plain data.

    Args:
        path: The ``.pt`` file.
        map_location: Device for the tensors (``"cpu"`` by default).

    Raises:
        CheckpointError: The file is missing, unreadable, or holds objects outside :data:`SAFE_GLOBALS`.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    if not zipfile.is_zipfile(path):
        raise CheckpointError(f"{path}: not a readable torch checkpoint (not the zip archive torch.save writes)")
    try:
        with torch.serialization.safe_globals(SAFE_GLOBALS):
            return torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as exc:
        detail = next((ln.strip() for ln in str(exc).splitlines() if "GLOBAL" in ln or "Unsupported" in ln), "")
        raise CheckpointError(
            f"{path}: refused to load: it holds objects other than tensors and plain data"
            f"{' (' + detail + ')' if detail else ''}; aero-opt reads only the checkpoints it writes"
        ) from None
    except (RuntimeError, EOFError, zipfile.BadZipFile, OSError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CheckpointError(f"{path}: not a readable torch checkpoint ({first})") from None
