"""Auto-decoding training (paper Eq. 2) with checkpoints every epoch and resume."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import yaml
from tqdm.auto import tqdm

from aero_opt.airfoils import naca_set, paper_split
from aero_opt.airfoils.dataset import broad_set
from aero_opt.checkpoint import load_checkpoint
from aero_opt.config_utils import YamlConfig, dataclass_from_mapping
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write
from aero_opt.mesh.templates import build_template
from aero_opt.representation.autodecoder import CHECKPOINT_FORMAT, _Graph, attach_code_surfaces, resolve_device
from aero_opt.representation.kmatrix import build_k_matrix
from aero_opt.representation.losses import LossWeights, dec_loss, distance_loss, reg_loss, z_loss
from aero_opt.representation.network import AutoDecoderNet
from aero_opt.representation.subgraph import k_hop


@dataclass(frozen=True)
class TrainConfig(YamlConfig):
    """Training settings (paper Sec. III.D defaults); read from YAML by :meth:`from_yaml`."""

    template: str = "default"
    latent_dim: int = 256
    hidden: int = 64
    layers: int = 4
    z_every_layer: bool = False  # the code enters every graph convolution, not the first only (network.py)
    fourier: int = 0  # octaves of sine/cosine coordinate features (network.py; 0: the raw coordinates, as the paper)
    n_train: int = 1000
    n_test: int = 100
    uiuc: int = 0  # UIUC airfoils added to the NACA ones (test list left out; -1: all): a broad training set
    perturbed: int = 0  # smooth variants (bumps, thickness, aft loading) of those and of NACA 0012
    uiuc_validation: int = 0  # UIUC airfoils left out of the broad set to choose settings on (uiuc_validation_airfoils)
    n_points: int = 600
    epochs: int = 20
    batch_size: int = 5
    lr_net: float = 5e-4
    lr_codes: float = 1e-3
    lr_final_ratio: float = 1.0  # cosine decay of both learning rates to this fraction by the last step (1: constant)
    code_optimizer: str = "adam"  # see CODE_OPTIMIZERS
    code_init_std: float = 0.01
    w_dist: float = 3e3
    w_reg: float = 1e3
    w_dec: float = 1e-3
    w_z: float = 1e-4
    use_reg: bool = True  # False trains without L_reg (models #1/#2 of Table 2)
    seed: int = 0
    device: str = "auto"
    threads: int = 0  # torch intra-op threads; 0 keeps torch's default

    @classmethod
    def from_dict(cls, raw: dict, source: str = "config") -> "TrainConfig":
        raw = dict(raw)
        uiuc = raw.pop("uiuc", 0)
        if not isinstance(uiuc, int) or isinstance(uiuc, bool) or uiuc < -1:
            raise ConfigError(f"{source}: expected an integer >= 0 for uiuc, or -1 for all UIUC airfoils (got {uiuc!r})")
        cfg = dataclass_from_mapping(cls, raw, source, allow_zero=("seed", "threads", "perturbed", "uiuc_validation", "fourier"))
        if cfg.code_optimizer not in CODE_OPTIMIZERS:
            raise ConfigError(f"{source}: unknown code_optimizer {cfg.code_optimizer!r}; expected one of {', '.join(CODE_OPTIMIZERS)}")
        return dataclasses.replace(cfg, uiuc=uiuc)

    @property
    def weights(self) -> LossWeights:
        return LossWeights(self.w_dist, self.w_reg if self.use_reg else 0.0, self.w_dec, self.w_z)


#: How the training codes are optimised. ``adam``: in the network's Adam (the paper's and DeepSDF's choice); the
#: embedding's gradient is dense, so a code keeps moving on its Adam momentum for tens of steps after its
#: batch, while it has no gradient: about 25 ``lr_codes`` a coordinate a visit, in the sign of its gradient.
#: ``sparse_adam``: a sparse embedding under ``torch.optim.SparseAdam``: only the batch's codes and their
#: moments move, one Adam step a visit.
CODE_OPTIMIZERS = ("adam", "sparse_adam")


def make_optimizers(cfg: TrainConfig, net: torch.nn.Module, codes: torch.nn.Embedding) -> list[torch.optim.Optimizer]:
    """The optimisers of a training step, by ``cfg.code_optimizer``: one Adam over the network and the codes
    (``adam``), or Adam for the network and SparseAdam for ``codes`` (``sparse_adam``; a sparse embedding).
    Their parameter groups run network first, codes second."""
    if cfg.code_optimizer == "sparse_adam":
        if not codes.sparse:
            raise ConfigError("code_optimizer sparse_adam needs a sparse embedding (torch.nn.Embedding(..., sparse=True))")
        return [torch.optim.Adam(net.parameters(), lr=cfg.lr_net), torch.optim.SparseAdam(codes.parameters(), lr=cfg.lr_codes)]
    return [torch.optim.Adam([{"params": net.parameters(), "lr": cfg.lr_net}, {"params": codes.parameters(), "lr": cfg.lr_codes}])]


def _resume_key(cfg: dict) -> dict:
    """Settings that must match to resume (epochs may grow; device and threads may change). A setting that
    a checkpoint predates counts at its default."""
    full = {**dataclasses.asdict(TrainConfig()), **cfg}
    return {k: v for k, v in full.items() if k not in ("epochs", "device", "threads")}


def _save(path: Path, obj: dict) -> None:
    atomic_write(path, lambda tmp: torch.save(obj, tmp))


def _lr_factor(cfg: TrainConfig, step: int, total: int) -> float:
    """Cosine from 1 to ``cfg.lr_final_ratio`` over ``total`` steps (a function of the step, so a resume needs no state)."""
    if cfg.lr_final_ratio == 1.0 or total <= 1:
        return 1.0
    return cfg.lr_final_ratio + (1.0 - cfg.lr_final_ratio) * 0.5 * (1.0 + math.cos(math.pi * step / (total - 1)))


def train(cfg: TrainConfig, out: str | Path, progress: bool = True) -> Path:
    """Train (or resume) into ``out``; returns the path of the final ``model.pt``.

    ``out`` receives ``latest.pt`` after every epoch, ``history.jsonl`` (one
    line of mean losses per epoch) and, at the end, ``model.pt`` and ``config.yaml``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    device = resolve_device(cfg.device)
    torch.manual_seed(cfg.seed)
    template = build_template(cfg.template)
    names, shapes = _training_shapes(cfg, progress)
    targets = torch.as_tensor(shapes.points, dtype=torch.float32, device=device)
    net = AutoDecoderNet(**_arch(cfg)).to(device)
    codes = torch.nn.Embedding(len(names), cfg.latent_dim, sparse=cfg.code_optimizer == "sparse_adam").to(device)
    torch.nn.init.normal_(codes.weight, std=cfg.code_init_std)
    optimizers = make_optimizers(cfg, net, codes)
    start = 0
    latest = out / "latest.pt"
    if latest.exists():
        ck = load_checkpoint(latest, map_location=device)
        if _resume_key(ck.get("config", {})) != _resume_key(dataclasses.asdict(cfg)):
            raise ConfigError(f"{latest}: was written with another config; use a new output folder")
        net.load_state_dict(ck["net"])
        codes.load_state_dict(ck["codes"])
        for o, state in zip(optimizers, [ck["optim"], *ck.get("optim_codes", [])]):
            o.load_state_dict(state)
        start = ck["epoch"]
        torch.set_rng_state(ck["torch_rng"])
    # the network's parameter group, then the codes'; read after a resume, whose load_state_dict replaces them
    groups = [group for o in optimizers for group in o.param_groups]
    graph = _Graph(template, k_hop(template, np.flatnonzero(template.movable), cfg.layers), device)
    K = build_k_matrix(template).to_torch(torch.float32, device)
    base = torch.tensor(template.vertices, dtype=torch.float32, device=device)
    surf = torch.as_tensor(np.array(template.surface), device=device)  # a copy: the template's arrays are read-only
    w = cfg.weights
    rng = np.random.default_rng(cfg.seed)
    for _ in range(start):
        rng.permutation(len(names))  # keep the epoch order identical after a resume
    n_batches = int(np.ceil(len(names) / cfg.batch_size))
    for epoch in range(start, cfg.epochs):
        t0 = time.perf_counter()
        perm = rng.permutation(len(names))
        sums = {"total": 0.0, "dist": 0.0, "reg": 0.0, "dec": 0.0, "z": 0.0}
        bar = tqdm(range(n_batches), desc=f"epoch {epoch + 1}/{cfg.epochs}", unit="batch", disable=not progress)
        for b in bar:
            factor = _lr_factor(cfg, epoch * n_batches + b, cfg.epochs * n_batches)
            for group, lr in zip(groups, (cfg.lr_net, cfg.lr_codes)):
                group["lr"] = lr * factor
            idx = torch.as_tensor(perm[b * cfg.batch_size : (b + 1) * cfg.batch_size], device=device)
            z = codes(idx)
            d = net(z, graph.coords, graph.adj, graph.mask)
            v = base.expand(len(idx), -1, -1).index_add(1, graph.nodes, d)
            parts = {"dist": distance_loss(v[:, surf], targets[idx]).mean(), "dec": dec_loss(d).mean() * d.shape[1] / base.shape[0],
                     "z": z_loss(z).mean()}  # fmt: skip
            parts["reg"] = reg_loss(K, v).mean() if w.reg else torch.zeros((), device=device)
            loss = w.dist * parts["dist"] + w.reg * parts["reg"] + w.dec * parts["dec"] + w.z * parts["z"]
            for o in optimizers:
                o.zero_grad()
            loss.backward()
            for o in optimizers:
                o.step()
            sums["total"] += float(loss.detach())
            for k, val in parts.items():
                sums[k] += float(val.detach())
            bar.set_postfix(loss=f"{float(loss.detach()):.4g}", dist=f"{float(parts['dist'].detach()):.3g}")
        bar.close()
        record = {"epoch": epoch + 1, "seconds": time.perf_counter() - t0, **{k: s / n_batches for k, s in sums.items()}}
        with open(out / "history.jsonl", "a") as fh:
            fh.write(json.dumps(record) + "\n")
        _save(latest, {"config": dataclasses.asdict(cfg), "net": net.state_dict(), "codes": codes.state_dict(),
                       "optim": optimizers[0].state_dict(), "optim_codes": [o.state_dict() for o in optimizers[1:]],
                       "epoch": epoch + 1, "torch_rng": torch.get_rng_state()})  # fmt: skip
    model = _write_model(out / "model.pt", cfg, net.state_dict(), codes.weight.detach().cpu(), names)
    (out / "config.yaml").write_text(yaml.safe_dump(dataclasses.asdict(cfg), sort_keys=False))
    return model


def _training_shapes(cfg: TrainConfig, progress: bool):
    """The training shapes' names and target points (the NACA split, or the broad set)."""
    names, _ = paper_split(cfg.seed, cfg.n_train, cfg.n_test)
    if cfg.uiuc or cfg.perturbed:
        shapes = broad_set(names, cfg.uiuc, cfg.perturbed, cfg.n_points, seed=cfg.seed, progress=progress,
                           validation=cfg.uiuc_validation)  # fmt: skip
        return list(shapes.names), shapes
    return names, naca_set(names, cfg.n_points, progress=progress)


def _arch(cfg: TrainConfig) -> dict:
    """The network's constructor arguments (a checkpoint's ``arch``; the options only where set, so a model
    of the paper's network loads in an older aero-opt too)."""
    arch = {"latent_dim": cfg.latent_dim, "hidden": cfg.hidden, "layers": cfg.layers}
    if cfg.z_every_layer:
        arch["z_every_layer"] = True
    if cfg.fourier:
        arch["fourier"] = cfg.fourier
    return arch


def _write_model(path: Path, cfg: TrainConfig, net_state: dict, codes: torch.Tensor, names: list[str]) -> Path:
    """A loadable model checkpoint (``format``, ``arch``, weights ``net``, training codes ``(N, latent_dim)``)."""
    _save(path, {"format": CHECKPOINT_FORMAT, "arch": _arch(cfg), "net": net_state, "codes": codes, "template": cfg.template,
                 "config": dataclasses.asdict(cfg), "train_names": list(names)})  # fmt: skip
    attach_code_surfaces(path)
    return path


def snapshot(cfg: TrainConfig, out: str | Path, path: str | Path, progress: bool = True) -> tuple[Path, int]:
    """Write the model of ``out/latest.pt`` (the last finished epoch of a training in progress) to ``path``,
    loadable like a finished ``model.pt``; returns the path and that epoch. The training is not touched."""
    latest = Path(out) / "latest.pt"
    if not latest.is_file():
        raise ConfigError(f"{latest}: no training checkpoint (train first: aero-opt train CONFIG --out {out})")
    ck = load_checkpoint(latest, map_location="cpu")
    if _resume_key(ck.get("config", {})) != _resume_key(dataclasses.asdict(cfg)):
        raise ConfigError(f"{latest}: was written with another config than the one given")
    names, _ = _training_shapes(cfg, progress)
    codes = ck["codes"]["weight"]
    if codes.shape[0] != len(names):
        raise ConfigError(f"{latest}: holds {codes.shape[0]} training codes, the config gives {len(names)} shapes")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _write_model(path, cfg, ck["net"], codes, names), int(ck["epoch"])
