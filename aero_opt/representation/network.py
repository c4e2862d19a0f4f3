"""The auto-decoder network of paper Sec. III.C.

Four graph convolutions with weight normalisation and ReLU, then a per-vertex
linear layer giving a 2D displacement. The template coordinates enter every
layer; the latent code is concatenated at the first (its contribution is the
same for every vertex, so it is computed once). Vertices outside the
deformation area, on the farfield, and (for training targets) nothing else are
masked to zero displacement.

Two options beyond the paper's network, off by default: ``z_every_layer`` adds a
linear map of the code to every convolution (not the first only), and
``fourier`` octaves of sines and cosines of the coordinates
(``sin(2^k pi x)``, ``cos(2^k pi x)``, ``k < fourier``) enter beside them, so a
layer can draw detail finer than a ReLU network of the raw coordinates does
(the leading edge's curvature).
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn.utils.parametrizations import weight_norm

Tensor = torch.Tensor


def mean_adjacency(edges: Tensor, n: int) -> Tensor:
    """Row-normalised sparse adjacency ``(n, n)`` from undirected edges ``(E, 2)``."""
    both = torch.cat([edges, edges.flip(1)], 0).T
    deg = torch.bincount(both[0], minlength=n).clamp_min(1).to(torch.get_default_dtype())
    vals = 1.0 / deg[both[0]]
    # CSR: sparse-dense products are about 15x faster than with COO on the CPU (measured).
    return torch.sparse_coo_tensor(both, vals, (n, n), check_invariants=False).coalesce().to_sparse_csr()


class GraphConv(nn.Module):
    """``h_i' = W_self h_i + W_nbr mean_{j in N(i)} h_j + b`` with weight-normalised weights."""

    def __init__(self, d_in: int, d_out: int) -> None:
        super().__init__()
        self.self_lin = weight_norm(nn.Linear(d_in, d_out))
        self.nbr_lin = weight_norm(nn.Linear(d_in, d_out, bias=False))

    def forward(self, h: Tensor, adj: Tensor) -> Tensor:
        """h: ``(B, N, d_in)``; adj sparse ``(N, N)``. Returns ``(B, N, d_out)``."""
        b, n, d = h.shape
        agg = (adj @ h.transpose(0, 1).reshape(n, b * d)).reshape(n, b, d).transpose(0, 1)
        return self.self_lin(h) + self.nbr_lin(agg)


def fourier_features(x: Tensor, octaves: int) -> Tensor:
    """``x`` ``(N, 2)`` with ``sin(2^k pi x)`` and ``cos(2^k pi x)`` for ``k < octaves``: ``(N, 2 + 4 octaves)``."""
    if octaves == 0:
        return x
    freq = math.pi * 2.0 ** torch.arange(octaves, dtype=x.dtype, device=x.device)
    arg = (x.unsqueeze(-1) * freq).flatten(-2)  # (N, 2 octaves)
    return torch.cat([x, torch.sin(arg), torch.cos(arg)], -1)


class AutoDecoderNet(nn.Module):
    """g_Theta(z; M^): latent ``(B, d)`` -> displacements ``(B, N, 2)`` of the template vertices."""

    def __init__(self, latent_dim: int = 256, hidden: int = 64, layers: int = 4, coord_scale: float = 1.0,
                 z_every_layer: bool = False, fourier: int = 0) -> None:  # fmt: skip
        super().__init__()
        self.latent_dim = latent_dim
        self.hidden = hidden
        self.coord_scale = coord_scale
        self.z_every_layer = z_every_layer
        self.fourier = fourier
        c = 2 + 4 * fourier  # coordinate features
        self.z_lin = weight_norm(nn.Linear(latent_dim, hidden, bias=False))
        self.z_lins = nn.ModuleList([weight_norm(nn.Linear(latent_dim, hidden, bias=False)) for _ in range(layers - 1)] if z_every_layer else [])
        self.convs = nn.ModuleList([GraphConv(c, hidden)] + [GraphConv(hidden + c, hidden) for _ in range(layers - 1)])
        self.out = nn.Linear(hidden + c, 2)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def coordinate_features(self, coords: Tensor) -> Tensor:
        """The per-vertex input ``(N, 2 + 4 fourier)`` of the template coordinates ``(N, 2)``."""
        return fourier_features(coords / self.coord_scale, self.fourier)

    def forward(self, z: Tensor, coords: Tensor, adj: Tensor, mask: Tensor) -> Tensor:
        """z ``(B, d)``; coords ``(N, 2)`` template; adj ``(N, N)``; mask ``(N,)`` bool movable.

        Returns:
            ``(B, N, 2)`` displacement, zero where ``mask`` is False.
        """
        b = z.shape[0]
        x = self.coordinate_features(coords).unsqueeze(0).expand(b, -1, -1)
        h = torch.relu(self.convs[0](x, adj) + self.z_lin(z).unsqueeze(1))
        for i, conv in enumerate(self.convs[1:]):
            pre = conv(torch.cat([h, x], -1), adj)
            h = torch.relu(pre + self.z_lins[i](z).unsqueeze(1) if self.z_every_layer else pre)
        d = self.out(torch.cat([h, x], -1))
        return d * mask.to(d.dtype).view(1, -1, 1)
