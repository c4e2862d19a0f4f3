"""The auto-decoder mesh representation: template, network, K, AM layer and encoding."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from aero_opt.checkpoint import load_checkpoint
from aero_opt.device import resolve_device
from aero_opt.errors import AeroOptWarning, ConfigError, GeometryError
from aero_opt.mesh.model import Mesh
from aero_opt.mesh.templates import build_template
from aero_opt.representation.active_model import ActiveModelLayer, ExactEnergySolve
from aero_opt.representation.interface import Encoding, MeshRepresentation
from aero_opt.representation.kmatrix import build_k_matrix
from aero_opt.representation.losses import LossWeights, distance_loss, z_loss
from aero_opt.representation.network import AutoDecoderNet, mean_adjacency
from aero_opt.representation.registry import register_representation
from aero_opt.representation.subgraph import k_hop

CHECKPOINT_FORMAT = "aero-opt-autodecoder"


NEAREST_POINTS = 512  # target points used to pick the nearest training code
NEAREST_BUDGET = 2e7  # surface vertices x target points per chunk when ranking training codes (~160 MB a tensor)
NEAREST_SHORTLIST = 32  # codes ranked by the exact distance loss after the cheap vertex-only screen


@dataclass
class EncodeSettings:
    """Inference of Eq. 3: Adam on z.

    800 steps as in the paper, but lr 3e-2 (paper 5e-4): with the shipped model the mean of the max
    surface error over 6 UIUC airfoils (100 points) was 16.7e-3 c at 5e-4, 6.5e-3 at 3e-3, 2.6e-3 at 1e-2,
    1.8e-3 at 3e-2 and 2.3e-3 at 1e-1 (the model shipped at the time).
    """

    steps: int = 800
    lr: float = 3e-2
    lr_final: float | None = None  # cosine decay from lr to lr_final over the steps (None: constant lr)
    init: str = "mean"  # "noise" (paper), "mean" (mean training code), "nearest" (best training code)
    seed: int = 0
    am_iterations: int = 240
    post: str = "am"  # "am", "exact" or "none"
    weights: LossWeights = field(default_factory=LossWeights)
    max_points: int = 4096  # a larger cloud is subsampled (seeded, uniformly) so memory stays bounded


class _Graph:
    """Template tensors for the network on a vertex subset."""

    def __init__(self, mesh: Mesh, nodes: np.ndarray, device: torch.device) -> None:
        self.nodes = torch.as_tensor(nodes, device=device)
        local = np.full(mesh.n_vertices, -1)
        local[nodes] = np.arange(len(nodes))
        e = mesh.edges
        keep = (local[e[:, 0]] >= 0) & (local[e[:, 1]] >= 0)
        le = torch.as_tensor(local[e[keep]], device=device)
        self.adj = mean_adjacency(le, len(nodes)).to(device)
        self.coords = torch.tensor(mesh.vertices[nodes], dtype=torch.float32, device=device)
        self.mask = torch.as_tensor(mesh.movable[nodes], device=device)
        self.local = local


@register_representation(CHECKPOINT_FORMAT)
class AutoDecoder(MeshRepresentation):
    """g_Theta(z; M^) of the paper with its template mesh.

    Args:
        template: The template mesh (may differ from the training template, paper Eq. 19).
        net: The trained network.
        codes: ``(T, d)`` training latent codes (for the mean/nearest initialisation).
        hops: Graph-convolution depth, for neighbourhood subgraphs.
    """

    def __init__(self, template: Mesh, net: AutoDecoderNet, codes: torch.Tensor | None = None,
                 device: str | torch.device = "cpu", code_surfaces: torch.Tensor | None = None) -> None:  # fmt: skip
        self.device = resolve_device(device) if isinstance(device, str) else device
        self.template = template
        self.net = net.to(self.device).eval()
        for p in self.net.parameters():
            p.requires_grad_(False)
        self.latent_dim = net.latent_dim
        self.codes = codes.to(self.device) if codes is not None else None
        self.hops = len(net.convs)
        movable = np.flatnonzero(template.movable)
        self._full = _Graph(template, k_hop(template, movable, self.hops), self.device)
        self._surf = _Graph(template, k_hop(template, template.surface, self.hops), self.device)
        self._surf_idx = torch.as_tensor(self._surf.local[template.surface], device=self.device)
        self._k = None
        self._post: dict[str, torch.nn.Module] = {}
        self._code_surfaces = code_surfaces.to(self.device) if code_surfaces is not None else None

    # ----------------------------------------------------------------- decode
    def _displacement(self, z: torch.Tensor, graph: _Graph) -> torch.Tensor:
        return self.net(z, graph.coords, graph.adj, graph.mask)

    def decode(self, z: torch.Tensor, post: str = "none") -> torch.Tensor:
        """Vertex positions ``(N, 2)``/``(B, N, 2)``; ``post`` = ``none``, ``am`` or ``exact``."""
        single = z.dim() == 1
        zb = z.reshape(-1, self.latent_dim).to(self.device, torch.float32)
        base = torch.tensor(self.template.vertices, dtype=torch.float32, device=self.device)
        v = base.expand(zb.shape[0], -1, -1).clone()
        d = self._displacement(zb, self._full)
        v = v.index_add(1, self._full.nodes, d)
        if post != "none":
            v = self.post_layer(post)(v)
        return v[0] if single else v

    def post_layer(self, kind: str, am_iterations: int = 240) -> torch.nn.Module:
        key = f"{kind}-{am_iterations}"
        if key not in self._post:
            if self._k is None:
                self._k = build_k_matrix(self.template)
            if kind == "am":
                self._post[key] = ActiveModelLayer(self.template, self._k, iterations=am_iterations).to(self.device)
            elif kind == "exact":
                self._post[key] = ExactEnergySolve(self.template, self._k).to(self.device)
            else:
                raise ConfigError(f"unknown post-processing '{kind}'; choose one of: none, am, exact")
        return self._post[key]

    def surface(self, z: torch.Tensor) -> torch.Tensor:
        """Surface vertices ``(B, S, 2)`` computed on the surface's neighbourhood subgraph only."""
        zb = z.reshape(-1, self.latent_dim)
        d = self._displacement(zb, self._surf)
        base = self._surf.coords.unsqueeze(0) + d
        return base.index_select(1, self._surf_idx)

    def code_surfaces(self) -> torch.Tensor:
        """Decoded surfaces ``(T, S, 2)`` of the training codes (stored in the checkpoint, else computed once)."""
        if self._code_surfaces is None or self._code_surfaces.shape[1] != len(self.template.surface):
            with torch.no_grad():
                self._code_surfaces = torch.cat([self.surface(c) for c in torch.split(self.codes, 50)])
        return self._code_surfaces

    # ----------------------------------------------------------------- encode
    def initial_code(self, targets: torch.Tensor, settings: EncodeSettings) -> torch.Tensor:
        g = torch.Generator(device="cpu").manual_seed(settings.seed)
        if settings.init == "noise" or self.codes is None:
            return (0.01 * torch.randn(self.latent_dim, generator=g)).to(self.device)
        if settings.init == "mean":
            return self.codes.mean(0).clone()
        if settings.init == "nearest":
            surfaces = self.code_surfaces()
            if targets.shape[1] > NEAREST_POINTS:  # ranking the codes needs no more points than this
                targets = targets[:, torch.linspace(0, targets.shape[1] - 1, NEAREST_POINTS).long()]
            return self.codes[self.nearest_code_index(surfaces, targets)].clone()
        raise ConfigError(f"unknown encode init '{settings.init}'; choose one of: noise, mean, nearest")

    @staticmethod
    def nearest_code_index(surfaces: torch.Tensor, targets: torch.Tensor) -> int:
        """Index of the surface ``(T, S, 2)`` with the least distance loss (Eq. 5) to ``targets`` ``(1, P, 2)``.

        The point-to-edge term is the costly part; a screen with both terms measured to the vertices (two
        ``cdist`` reductions) keeps the :data:`NEAREST_SHORTLIST` best codes, and the exact loss ranks those.
        """
        chunk = max(1, int(NEAREST_BUDGET // (surfaces.shape[1] * targets.shape[1])))  # bounded memory
        with torch.no_grad():
            screen = []
            for c in torch.split(surfaces, chunk):
                d = torch.cdist(c, targets.expand(len(c), -1, -1)) ** 2  # (t, S, P)
                screen.append(d.min(-1).values.mean(-1) + d.min(-2).values.mean(-1))
            short = torch.topk(torch.cat(screen), min(NEAREST_SHORTLIST, len(surfaces)), largest=False).indices
            exact = distance_loss(surfaces[short], targets.expand(len(short), -1, -1))
        return int(short[int(torch.argmin(exact))])

    def encode(self, points: np.ndarray, settings: EncodeSettings | None = None, progress=None) -> Encoding:
        """Eq. 3 with the decoder frozen: Adam on z for the surface distance, then the AM layer."""
        settings = settings or EncodeSettings()
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 10:
            raise GeometryError(f"expected at least 10 surface points as an (n, 2) array (got shape {pts.shape})")
        if not np.isfinite(pts).all():
            raise GeometryError("the point cloud contains NaN or inf")
        if np.ptp(pts[:, 0]) < 0.5 or np.ptp(pts[:, 0]) > 2.0:
            raise GeometryError(f"the points span {np.ptp(pts[:, 0]):.3g} chords in x; expected a unit-chord airfoil")
        if len(pts) > settings.max_points:
            # The distance loss holds an (S, P) matrix and its gradient: 10^6 points would need tens of GB.
            keep = np.sort(np.random.default_rng(settings.seed).choice(len(pts), settings.max_points, replace=False))
            warnings.warn(f"encode: {len(pts):,} points subsampled to {settings.max_points:,} (uniformly at random, "
                          f"seed {settings.seed}); EncodeSettings.max_points sets the limit", AeroOptWarning, stacklevel=2)  # fmt: skip
            pts = pts[keep]
        t0 = time.perf_counter()
        targets = torch.tensor(pts, dtype=torch.float32, device=self.device).unsqueeze(0)  # a copy (pts may be read-only)
        z = self.initial_code(targets, settings).clone().requires_grad_(True)
        opt = torch.optim.Adam([z], lr=settings.lr)
        sched = None
        if settings.lr_final is not None and settings.steps > 1:
            sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=settings.steps - 1, eta_min=settings.lr_final)
        w = settings.weights
        loss = torch.tensor(0.0)
        for step in range(settings.steps):
            opt.zero_grad()
            loss = w.dist * distance_loss(self.surface(z), targets).mean() + w.z * z_loss(z.unsqueeze(0)).mean()
            loss.backward()
            opt.step()
            if sched is not None:
                sched.step()
            if progress is not None:
                progress(step, float(loss.detach()))
        zf = z.detach()
        with torch.no_grad():
            v = self.decode(zf, post="none").unsqueeze(0)
            if settings.post != "none":
                v = self.post_layer(settings.post, settings.am_iterations)(v)
        mesh = self.template.with_vertices(v[0].double().cpu().numpy(), name=f"{self.template.name}-decoded")
        return Encoding(z=zf.cpu(), mesh=mesh, loss=float(loss.detach()), seconds=time.perf_counter() - t0)

    # ------------------------------------------------------------- checkpoint
    @classmethod
    def load(cls, path: str | Path, template: str | Mesh | None = None, device: str = "auto") -> AutoDecoder:
        """Load a trained model; ``template`` overrides the training template (paper Eq. 19)."""
        path = Path(path)
        ck = load_checkpoint(path, map_location="cpu")
        if not isinstance(ck, dict) or ck.get("format") != CHECKPOINT_FORMAT:
            raise ConfigError(f"{path}: not an aero-opt auto-decoder checkpoint")
        arch = ck["arch"]
        net = AutoDecoderNet(**arch)
        net.load_state_dict(ck["net"])
        mesh = template if isinstance(template, Mesh) else build_template(template or ck["template"])
        same = mesh.name == ck["template"]
        return cls(mesh, net, ck.get("codes"), device=device, code_surfaces=ck.get("code_surfaces") if same else None)


def attach_code_surfaces(path: str | Path) -> None:
    """Store the decoded training-code surfaces in a checkpoint (fast nearest-code initialisation)."""
    from aero_opt.io_utils import atomic_write

    path = Path(path)
    ck = load_checkpoint(path, map_location="cpu")
    model = AutoDecoder.load(path, device="cpu")
    model._code_surfaces = None
    ck["code_surfaces"] = model.code_surfaces().cpu()
    atomic_write(path, lambda tmp: torch.save(ck, tmp))
