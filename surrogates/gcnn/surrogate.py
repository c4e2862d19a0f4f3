"""The trained GCNN (or MLP baseline) pressure surrogate, registered as ``gcnn``."""

from __future__ import annotations

from pathlib import Path

import torch

from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError, SurrogateError
from aero_opt.surrogate.base import FlowConditions, Prediction, Surrogate, as_batch
from aero_opt.surrogate.registry import register_surrogate
from surrogates.forces import pressure_force_coefficients
from surrogates.gcnn.ensemble import MemberMean, describe, network_from_checkpoint
from surrogates.gcnn.symmetry import symmetrized
from surrogates.gcnn.training import CHECKPOINT_FORMAT, DEFAULT_CHECKPOINT


@register_surrogate("gcnn")
class GCNNSurrogate(Surrogate):
    """Cp at every surface vertex from the GCNN; Cd and Cl by the pressure integral (inviscid).

    Args:
        checkpoint: A ``model.pt`` from ``aero-opt train-surrogate`` (default or ``"default"``: the shipped
            one); an ensemble's
            (:mod:`surrogates.gcnn.ensemble`) predicts the mean Cp of its members.
        device: ``auto``, ``cpu`` or ``cuda``.
        symmetrize: At alpha 0, average the network over the surface and its mirror image about the
            chord line (:mod:`surrogates.gcnn.symmetry`), so a mirrored airfoil gets exactly the same Cd
            and the opposite Cl. Twice the inference cost; on the shipped 109-sample GCNN's 25 held-out
            samples it lowered the Cd MAE from 32.8 to 29.3 drag counts.

    The network was trained at one flow condition; asking for another is an error.
    """

    differentiable = True

    def __init__(self, checkpoint: str | Path | None = None, device: str = "auto", symmetrize: bool = True) -> None:
        from aero_opt.device import resolve_device

        path = Path(checkpoint) if checkpoint and checkpoint != "default" else DEFAULT_CHECKPOINT
        if not path.is_file():
            hint = " (train it: aero-opt train-surrogate surrogates/gcnn/configs/default.yaml)" if not checkpoint else ""
            raise ConfigError(f"{path}: no such surrogate checkpoint{hint}")
        ck = load_checkpoint(path, map_location="cpu")
        if not isinstance(ck, dict) or ck.get("format") != CHECKPOINT_FORMAT:
            raise ConfigError(f"{path}: not an aero-opt pressure-surrogate checkpoint")
        if not isinstance(symmetrize, bool):
            raise ConfigError(f"gcnn option symmetrize: expected true or false (got {symmetrize!r})")
        self.symmetrize = symmetrize
        self.path = path
        self.device = resolve_device(device)
        self.network = describe(ck)
        self.net = network_from_checkpoint(ck)
        self.net.to(self.device).eval()
        for p in self.net.parameters():
            p.requires_grad_(False)
        self.conditions = dict(ck["conditions"])
        self.surface_template = ck.get("template", "")
        self.n_vertices = int(ck["n_vertices"])
        # the MLP baseline reads a fixed-size vector; the graph convolutions take any loop
        self.required_vertices = self.n_vertices if self.network == "mlp" else None
        self.metadata = {k: ck[k] for k in ("config", "data") if k in ck}

    def check_conditions(self, conditions: FlowConditions) -> None:
        for key in ("mach", "alpha"):
            if key in self.conditions and abs(getattr(conditions, key) - float(self.conditions[key])) > 1e-9:
                raise SurrogateError(f"the {self.network} surrogate {self.path.name} was trained at {key} = "
                                     f"{self.conditions[key]:g} (asked for {getattr(conditions, key):g})")  # fmt: skip

    def checkpoint_id(self) -> str:
        """``NAME sha1 HASH12``, plus ``symmetrized`` when it averages each surface with its mirror."""
        import hashlib

        mode = ", symmetrized" if self.symmetrize else ""
        return f"{self.path.name} sha1 {hashlib.sha1(self.path.read_bytes()).hexdigest()[:12]}{mode}"

    def predict(self, surface: torch.Tensor, conditions: FlowConditions) -> Prediction:
        """Shapes: surface ``(S, 2)`` or ``(B, S, 2)`` -> cp ``(B, S)``, cd ``(B,)``, cl ``(B,)``."""
        self.check_conditions(conditions)
        s, _ = as_batch(surface)
        s = s.to(self.device, next(self.net.parameters()).dtype)
        cp = symmetrized(self.net, s) if self.symmetrize and abs(conditions.alpha) < 1e-12 else self.net(s)
        cd, cl = pressure_force_coefficients(s, cp, conditions.alpha)
        return Prediction(cp=cp, cd=cd, cl=cl)

    def predict_members(self, surface: torch.Tensor, conditions: FlowConditions) -> list[Prediction]:
        """Each ensemble member's Cp, Cd and Cl (their mean is :meth:`predict`'s); one network: ``[predict(...)]``."""
        if not isinstance(self.net, MemberMean):
            return [self.predict(surface, conditions)]
        self.check_conditions(conditions)
        s, _ = as_batch(surface)
        s = s.to(self.device, next(self.net.parameters()).dtype)
        sym = self.symmetrize and abs(conditions.alpha) < 1e-12
        out = []
        for m in self.net.members:
            cp = symmetrized(m, s) if sym else m(s)
            cd, cl = pressure_force_coefficients(s, cp, conditions.alpha)
            out.append(Prediction(cp=cp, cd=cd, cl=cl))
        return out

    def save(self, path: str | Path) -> Path:
        import shutil

        from aero_opt.io_utils import atomic_write

        return atomic_write(Path(path), lambda tmp: shutil.copyfile(self.path, tmp))

    @classmethod
    def load(cls, path: str | Path, device: str = "auto", symmetrize: bool = True) -> "GCNNSurrogate":
        return cls(checkpoint=path, device=device, symmetrize=symmetrize)
