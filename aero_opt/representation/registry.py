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
WEIGHTS = Path(__file__).resolve().parent / "weights"
DEFAULT_MODEL = WEIGHTS / "default.pt"  # shipped, trained on `default`


def shipped_models() -> list[str]:
    """Names of the shipped models (``weights/NAME.pt``), e.g. ``default`` (NACA only, the paper's setting)."""
    return sorted(p.stem for p in WEIGHTS.glob("*.pt"))


def resolve_model(model: str | Path | None, where: str = "model") -> Path:
    """The checkpoint file of a shipped model's name or of a path (``None``: the default model).

    Raises:
        ConfigError: naming ``where`` when it is neither a shipped name nor an existing file.
    """
    if model is None:
        return DEFAULT_MODEL
    if isinstance(model, str) and model in shipped_models():
        return WEIGHTS / f"{model}.pt"
    path = Path(model)
    if not path.is_file():
        raise ConfigError(f"{where}: {model}: neither a shipped model ({', '.join(shipped_models())}) nor a file")
    return path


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
    path = resolve_model(path)
    ck = load_checkpoint(path, map_location="cpu")
    fmt = ck.get("format") if isinstance(ck, dict) else None
    if fmt not in REPRESENTATIONS:
        raise ConfigError(f"{path}: not a mesh-representation checkpoint (format {fmt!r}; "
                          f"known: {', '.join(sorted(REPRESENTATIONS.names()))})")  # fmt: skip
    return REPRESENTATIONS.get(fmt).load(path, template=template, device=device)
