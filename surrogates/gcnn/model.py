"""The GCNN pressure network of paper Appendix D (after ref. [67]) on the closed surface loop.

5 blocks of 3 graph-convolution layers; batch norm after every layer and ELU activations.
The surface graph is the ordered loop of surface vertices (each vertex joined to the one
before and after). Two choices beyond the paper's text, both for the transonic case where
the pressure at a vertex depends on the whole shape (shock position): each block adds a
residual connection and a global context (a linear map of the mean over the loop).
"""

from __future__ import annotations

import torch
from torch import nn


def surface_features(surface: torch.Tensor, curvature: bool = False) -> torch.Tensor:
    """Per-vertex input features ``(B, S, F)``: scaled x, y, unit outward-ish normal, log edge lengths
    (``F`` = 6), and with ``curvature`` also the turning angle and the discrete curvature (``F`` = 8).

    The turning angle at a vertex is the signed angle from the edge before it to the edge after it; the
    discrete curvature is that angle over the mean of the two edge lengths (``1 / r`` on a circle of radius
    ``r``), fed as ``asinh(kappa / 10)`` since it reaches hundreds at a leading edge. Both are unchanged when
    the loop is mirrored about the chord line (the reflection and the reversed order each flip the sign).

    Shapes:
        surface: ``(B, S, 2)`` ordered closed loop.
    """
    prev, nxt = torch.roll(surface, 1, dims=1), torch.roll(surface, -1, dims=1)
    t = nxt - prev
    tn = t / t.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    normal = torch.stack([tn[..., 1], -tn[..., 0]], dim=-1)
    e_prev, e_next = surface - prev, nxt - surface  # the edges into and out of each vertex
    l_next = e_next.norm(dim=-1).clamp_min(1e-9)
    l_prev = e_prev.norm(dim=-1).clamp_min(1e-9)
    x = 2.0 * surface[..., 0:1] - 1.0
    y = 10.0 * surface[..., 1:2]
    feats = [x, y, normal, torch.log(l_next).unsqueeze(-1) / 5.0, torch.log(l_prev).unsqueeze(-1) / 5.0]
    if curvature:
        cross = e_prev[..., 0] * e_next[..., 1] - e_prev[..., 1] * e_next[..., 0]
        theta = torch.atan2(cross, (e_prev * e_next).sum(-1))
        kappa = theta / (0.5 * (l_next + l_prev))
        feats += [theta.unsqueeze(-1), torch.asinh(kappa / 10.0).unsqueeze(-1)]
    return torch.cat(feats, dim=-1)


N_FEATURES = {False: 6, True: 8}


def n_features(curvature: bool = False, panel: bool = False) -> int:
    """Input channels of the first graph convolution."""
    return N_FEATURES[bool(curvature)] + int(bool(panel))


class LoopGraphConv(nn.Module):
    """h_i' = W_0 h_i + W_1 (h_{i-d} + h_{i+d}) / 2 on a closed loop (``d``: the dilation, 1 by default).

    A dilation ``d`` > 1 joins each vertex to the ones ``d`` steps along the loop: the same convolution on
    a graph with longer edges, which widens the receptive field without more layers.

    Shapes:
        h: ``(B, S, C_in)`` -> ``(B, S, C_out)``.
    """

    def __init__(self, c_in: int, c_out: int, dilation: int = 1) -> None:
        super().__init__()
        self.self_lin = nn.Linear(c_in, c_out)
        self.nb_lin = nn.Linear(c_in, c_out, bias=False)
        self.dilation = dilation

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        d = self.dilation
        nb = 0.5 * (torch.roll(h, d, dims=1) + torch.roll(h, -d, dims=1))
        return self.self_lin(h) + self.nb_lin(nb)


class ConvBNELU(nn.Module):
    def __init__(self, c_in: int, c_out: int, dilation: int = 1) -> None:
        super().__init__()
        self.conv = LoopGraphConv(c_in, c_out, dilation)
        self.bn = nn.BatchNorm1d(c_out)
        self.act = nn.ELU()

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        h = self.conv(h)
        return self.act(self.bn(h.transpose(1, 2)).transpose(1, 2))


class GCNNBlock(nn.Module):
    """Three conv-BN-ELU layers, a residual connection and the global loop context; layer ``i`` has
    dilation ``dilations[i % len(dilations)]``."""

    def __init__(self, c_in: int, c_out: int, layers: int = 3, dilations: tuple[int, ...] = (1,)) -> None:
        super().__init__()
        self.layers = nn.ModuleList([ConvBNELU(c_in if i == 0 else c_out, c_out, dilations[i % len(dilations)])
                                     for i in range(layers)])  # fmt: skip
        self.skip = nn.Linear(c_in, c_out, bias=False) if c_in != c_out else nn.Identity()
        self.context = nn.Linear(c_out, c_out)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        out = h
        for layer in self.layers:
            out = layer(out)
        out = out + self.skip(h)
        return out + self.context(out.mean(dim=1, keepdim=True))


class PressureGCNN(nn.Module):
    """Surface loop ``(B, S, 2)`` -> Cp at every vertex ``(B, S)``.

    Args:
        hidden: Channels of every graph-convolution layer.
        blocks: Number of blocks (paper: 5).
        layers_per_block: Graph-convolution layers per block (paper: 3).
        dilations: Loop steps to the neighbours of each layer in a block, cycled (1: the adjacent vertices).
        curvature: Also feed each vertex's turning angle and discrete curvature (see :func:`surface_features`).
        panel: Also feed each vertex's incompressible Cp from the Hess-Smith panel method at alpha 0
            (:func:`surrogates.panel.panel_cp_feature`), so the network learns the transonic correction to potential flow.
    """

    def __init__(self, hidden: int = 64, blocks: int = 5, layers_per_block: int = 3,
                 dilations: tuple[int, ...] | list[int] = (1,), curvature: bool = False,
                 panel: bool = False) -> None:  # fmt: skip
        super().__init__()
        dilations = tuple(int(d) for d in dilations)
        self.arch = {"hidden": hidden, "blocks": blocks, "layers_per_block": layers_per_block}
        if dilations != (1,):
            self.arch["dilations"] = list(dilations)  # a plain checkpoint keeps the arch it always had
        if curvature:
            self.arch["curvature"] = True
        if panel:
            self.arch["panel"] = True
        self.curvature = bool(curvature)
        self.panel = bool(panel)
        c0 = n_features(self.curvature, self.panel)
        self.blocks = nn.ModuleList([GCNNBlock(c0 if i == 0 else hidden, hidden, layers_per_block, dilations)
                                     for i in range(blocks)])  # fmt: skip
        self.head = nn.Linear(hidden, 1)

    def forward(self, surface: torch.Tensor, panel_cp: torch.Tensor | None = None) -> torch.Tensor:
        """Shapes: surface ``(B, S, 2)``; ``panel_cp`` ``(B, S)``, the panel method's Cp of these loops when
        already known (training computes it once per sample), else solved here -> Cp ``(B, S)``."""
        h = surface_features(surface, self.curvature)
        if self.panel:
            if panel_cp is None:
                from surrogates.panel import panel_cp_feature

                panel_cp = panel_cp_feature(surface)
            h = torch.cat([h, panel_cp.unsqueeze(-1)], dim=-1)
        for block in self.blocks:
            h = block(h)
        return self.head(h).squeeze(-1)


class PressureMLP(nn.Module):
    """The plain baseline: all surface coordinates flattened -> Cp at every vertex (fixed vertex count)."""

    def __init__(self, n_vertices: int, hidden: int = 256, layers: int = 4) -> None:
        super().__init__()
        self.arch = {"n_vertices": n_vertices, "hidden": hidden, "layers": layers}
        dims = [2 * n_vertices] + [hidden] * layers
        mods: list[nn.Module] = []
        for a, b in zip(dims[:-1], dims[1:]):
            mods += [nn.Linear(a, b), nn.ELU()]
        mods.append(nn.Linear(hidden, n_vertices))
        self.net = nn.Sequential(*mods)
        self.n_vertices = n_vertices

    def forward(self, surface: torch.Tensor) -> torch.Tensor:
        if surface.shape[1] != self.n_vertices:
            from aero_opt.errors import SurrogateError

            raise SurrogateError(f"the MLP baseline takes {self.n_vertices} surface vertices (got {surface.shape[1]})")
        s = surface.clone()
        s[..., 1] = 10.0 * s[..., 1]
        return self.net(s.flatten(1))


NETWORKS = {"gcnn": PressureGCNN, "mlp": PressureMLP}
