"""Mesh representations found by the ``format`` their checkpoints carry, and the one loader callers use.

The built-in is the paper's graph auto-decoder (``aero-opt-autodecoder``); a third party registers its own
class through the ``aero_opt.representations`` entry-point group with :func:`register_representation`.
"""

from __future__ import annotations

from pathlib import Path

from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError
from aero_opt.mesh.model import Mesh
from aero_opt.registry import Registry, subclass_check
from aero_opt.representation.interface import MeshRepresentation

ENTRY_POINT_GROUP = "aero_opt.representations"
DEFAULT_MODEL = Path(__file__).resolve().parent / "weights" / "default.pt"  # shipped, trained on `default`


REPRESENTATIONS: Registry[type[MeshRepresentation]] = Registry(
    "mesh representation", ("aero_opt.representation.autodecoder",), ENTRY_POINT_GROUP,
    subclass_check(MeshRepresentation, "register_representation"))  # fmt: skip


def register_representation(checkpoint_format: str):
    """Class decorator: the class loads checkpoints whose ``format`` is ``checkpoint_format``."""
    return REPRESENTATIONS.register(checkpoint_format)


def load_representation(path: str | Path | None = None, template: str | Mesh | None = None,
                        device: str = "auto") -> MeshRepresentation:  # fmt: skip
    """The representation a checkpoint holds (default: the shipped auto-decoder), decoding on ``template``
    (default: the one it was trained on)."""
    path = Path(path) if path is not None else DEFAULT_MODEL
    ck = load_checkpoint(path, map_location="cpu")
    fmt = ck.get("format") if isinstance(ck, dict) else None
    if fmt not in REPRESENTATIONS:
        raise ConfigError(f"{path}: not a mesh-representation checkpoint (format {fmt!r}; "
                          f"known: {', '.join(sorted(REPRESENTATIONS.names()))})")  # fmt: skip
    return REPRESENTATIONS.get(fmt).load(path, template=template, device=device)
