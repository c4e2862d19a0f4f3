"""NeuralFoil (an MLP trained on XFoil data) as a differentiable low-speed viscous surrogate: ``neuralfoil``."""

from __future__ import annotations

import torch

from aero_opt.errors import SurrogateError
from aero_opt.mesh.loops import to_selig
from aero_opt.surrogate.base import FlowConditions, Prediction, Surrogate, as_batch
from aero_opt.surrogate.registry import register_surrogate
from surrogates.neuralfoil.kulfan import kulfan_parameters, normalize
from surrogates.neuralfoil.network import MODEL_SIZES, bl_x_points, evaluate


@register_surrogate("neuralfoil")
class NeuralFoilSurrogate(Surrogate):
    """Surface -> normalised Selig coordinates -> least-squares Kulfan fit -> NeuralFoil's network, all in torch.

    Args:
        model_size: NeuralFoil network size (``xxsmall`` ... ``xxxlarge``; default ``xlarge`` as neuralfoil).
        n_crit: e^N transition amplification factor (9: an average wind tunnel).

    ``conditions.reynolds`` is required; Mach is ignored (NeuralFoil is incompressible).
    Cp at the vertices is ``1 - (u_e / V_inf)^2`` of NeuralFoil's boundary-layer edge velocity,
    interpolated in x on each side (for plots; Cd and Cl come from the network directly).
    """

    differentiable = True

    def __init__(self, model_size: str = "xlarge", n_crit: float = 9.0) -> None:
        if model_size not in MODEL_SIZES:
            raise SurrogateError(f"unknown NeuralFoil model_size '{model_size}'; choose one of: {', '.join(MODEL_SIZES)}")
        self.model_size = model_size
        self.n_crit = float(n_crit)

    def predict(self, surface: torch.Tensor, conditions: FlowConditions) -> Prediction:
        """Shapes: surface ``(S, 2)`` or ``(B, S, 2)`` -> cp ``(B, S)``, cd ``(B,)``, cl ``(B,)``."""
        if conditions.reynolds is None:
            raise SurrogateError("the neuralfoil surrogate needs a Reynolds number (flow conditions: reynolds)")
        s, _ = as_batch(surface)
        s = s.double()
        selig = to_selig(s)
        params, alphas, res = [], [], []
        for c in selig:
            coords, angle, scale = normalize(c)
            params.append(kulfan_parameters(coords))
            alphas.append(conditions.alpha + angle)
            res.append(conditions.reynolds / scale)
        kulfan = {k: torch.stack([p[k] for p in params]) for k in params[0]}
        out = evaluate(kulfan, torch.stack(alphas), torch.stack(res), n_crit=self.n_crit, model_size=self.model_size)
        cp = self._vertex_cp(s, out)
        return Prediction(cp=cp, cd=out["CD"], cl=out["CL"])

    @staticmethod
    def _vertex_cp(s: torch.Tensor, out: dict[str, torch.Tensor]) -> torch.Tensor:
        from aero_opt.mesh.loops import split_sides

        xs = torch.as_tensor(bl_x_points(), dtype=s.dtype, device=s.device)
        cps = []
        for b in range(s.shape[0]):
            x = s[b, :, 0]
            upper_idx, _ = split_sides(s[b].detach().cpu().numpy())
            upper = torch.zeros(len(x), dtype=torch.bool, device=s.device)
            upper[torch.as_tensor(upper_idx, device=s.device)] = True
            cp_u = 1 - out["upper_ue"][b] ** 2
            cp_l = 1 - out["lower_ue"][b] ** 2
            cps.append(torch.where(upper, _interp(x, xs, cp_u), _interp(x, xs, cp_l)))
        return torch.stack(cps)


def _interp(x: torch.Tensor, xp: torch.Tensor, fp: torch.Tensor) -> torch.Tensor:
    """Linear interpolation with constant extension (``np.interp``), differentiable in ``x`` and ``fp``."""
    xc = x.clamp(float(xp[0]), float(xp[-1]))
    i = torch.searchsorted(xp, xc.detach()).clamp(1, len(xp) - 1)
    x0, x1 = xp[i - 1], xp[i]
    w = (xc - x0) / (x1 - x0)
    return fp[i - 1] * (1 - w) + fp[i] * w


__all__ = ["NeuralFoilSurrogate"]
