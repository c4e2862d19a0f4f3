"""Train the GCNN pressure surrogate (or the MLP baseline) on a CFD dataset: ``aero-opt train-surrogate``.

Paper Appendix D: Adam at lr 5e-4 for 900 epochs. The loss is the mean squared Cp error
at the surface vertices plus weighted squared errors of the Cd and Cl that the pressure
integral gives (w_cd, w_cl), since drag is what the optimiser will minimise.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import yaml
from tqdm.auto import tqdm

from aero_opt.cfd.store import Sample, SampleStore
from aero_opt.checkpoint import load_checkpoint
from aero_opt.config_utils import YamlConfig, dataclass_from_mapping
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write
from surrogates.forces import pressure_force_coefficients
from surrogates.gcnn.model import NETWORKS
from surrogates.gcnn.symmetry import mirror_index, mirror_surface, symmetrized

CHECKPOINT_FORMAT = "aero-opt-pressure-surrogate"
DEFAULT_CHECKPOINT = Path(__file__).resolve().parent / "weights" / "default.pt"
"""The shipped checkpoint: what ``checkpoint: default`` and ``init: default`` name."""
SPLITS = ("family", "key")
SPLIT_VERSIONS = (1, 2)
LEGACY_DEFAULTS = {"split": "key", "split_version": 1}
"""What a checkpoint written before a setting existed was trained with, where that differs from today's default."""


@dataclass(frozen=True)
class SurrogateTrainConfig(YamlConfig):
    """Training settings; read from YAML by :meth:`from_yaml`.

    Attributes:
        data: The CFD dataset (SQLite) to train on; converged samples only.
        max_samples: Use only the first N converged samples in the order they finished (0 = all), so that a
            shipped checkpoint can be reproduced after the dataset has grown.
        network: ``gcnn`` (paper) or ``mlp`` (the plain baseline).
        holdout: Fraction of samples held out for the accuracy report (fixed by a hash, so a sample stays on
            its side as the dataset grows). With ``init``, a held-out family that the initial weights trained
            or chose settings on trains instead (:func:`split_for_training`).
        split: What the holdout and validation hashes are taken of: ``family`` (the airfoil a key names,
            :func:`family`, so a design-of-experiments or optimised variant ``naca:0012@doe3`` lands on the side of its
            parent ``naca:0012``: the holdout holds shapes unlike any training shape) or ``key`` (each
            sample on its own; near-duplicates of training shapes land in the holdout).
        split_version: How a ``family`` is named. 2 (default): the airfoil alone, before any ``@variant`` and
            before the flow conditions (``naca:0012@doe3|alpha=0,mach=0.85`` -> ``naca:0012``). 1: the key up
            to its ``@``, so a parent's key kept its conditions (``naca:0012|alpha=0,mach=0.85``) and was
            hashed apart from its variants: a parent and its variants could fall on opposite sides. The
            shipped ``default.pt`` was split so (none of its 13 multi-member families fell apart); its
            config keeps version 1 to reproduce it.
        lr_final: When positive, the learning rate decays from ``lr`` to ``lr_final`` on a cosine over the
            epochs (0 keeps it constant, the paper's setting).
        mirror: At alpha 0, also train on every sample mirrored about the chord line (the mirrored airfoil
            has the same Cd and pressure, and the opposite Cl): twice the data for free.
        dilations: Loop steps to each graph-convolution layer's neighbours within a block, cycled
            (``[1]``: adjacent vertices only, the paper's graph; ``[1, 4, 16]`` lets 5 blocks see the whole loop).
        curvature: Feed the GCNN each vertex's turning angle and discrete curvature as two more inputs.
        panel: Feed the GCNN each vertex's incompressible Cp from the Hess-Smith panel method as one more
            input (:mod:`surrogates.panel`; computed once per training sample).
        weight_decay: Decoupled weight decay (AdamW) when positive; 0 is plain Adam (the paper's).
        oscillating: Also train on runs that ended in a limit cycle (``oscillating``), at their mean Cd and
            the pressure of their last iteration. Off by default: their Cd is a band, not a value.
        validation: Fraction of the training samples (by a second hash of each key, so never the holdout)
            set aside and scored every ``checkpoint_every`` epochs (``val_cd_counts`` in ``history.jsonl``):
            for choosing settings without looking at the holdout. 0 trains on all of them.
        init: Fine-tuning: a surrogate ``model.pt`` (``default``: the shipped one) whose weights the network
            starts from instead of random ones; its architecture must be this config's. Of an ensemble
            checkpoint, member ``init_member`` (an ensemble config sets each member's own index). Its
            training data may be of another template: only the weights carry over.
        init_member: Which member of an ensemble ``init`` to start from.
        recent / recent_repeat: More weight near an SBO loop's incumbent: the last ``recent`` training
            samples to finish (the latest rounds', next to the incumbent) appear ``recent_repeat`` times in
            every epoch (their mirrored copies too). ``recent: 0`` weighs all samples alike.
        low_drag / low_drag_repeat: More weight where drag-minimised designs end: the training samples with a
            CFD Cd below ``low_drag`` appear ``low_drag_repeat`` times in every epoch (their mirrored copies
            too). ``low_drag: 0`` weighs all samples alike.
        bn_recalibrate: When positive, the batch-norm running statistics are recomputed after the last epoch
            as the plain average over the training samples (and mirror images) in batches of this size
            (:func:`recalibrate_batch_norm`); 0 keeps the running averages of the last batches.
    """

    data: str = "data/cfd-dataset.sqlite"
    max_samples: int = 0
    network: str = "gcnn"
    hidden: int = 64
    blocks: int = 5
    layers_per_block: int = 3
    dilations: tuple = (1,)
    curvature: bool = False
    panel: bool = False
    mlp_layers: int = 4
    epochs: int = 900
    batch_size: int = 16
    lr: float = 5e-4
    lr_final: float = 0.0
    w_cd: float = 1000.0
    w_cl: float = 10.0
    holdout: float = 0.2
    split: str = "family"
    split_version: int = 2
    mirror: bool = True
    weight_decay: float = 0.0
    validation: float = 0.0
    seed: int = 0
    device: str = "auto"
    threads: int = 0
    checkpoint_every: int = 25
    oscillating: bool = False
    init: str = ""
    init_member: int = 0
    recent: int = 0
    recent_repeat: int = 1
    low_drag: float = 0.0
    low_drag_repeat: int = 1
    bn_recalibrate: int = 0

    @classmethod
    def from_dict(cls, raw: dict, source: str = "config") -> "SurrogateTrainConfig":
        cfg = dataclass_from_mapping(cls, raw, source, allow_zero=("seed", "threads", "max_samples", "init_member", "recent",
                                                                      "low_drag", "bn_recalibrate"))
        if cfg.network not in NETWORKS:
            raise ConfigError(f"{source}: unknown network '{cfg.network}'; choose one of: {', '.join(sorted(NETWORKS))}")
        if cfg.split not in SPLITS:
            raise ConfigError(f"{source}: unknown split '{cfg.split}'; choose one of: {', '.join(SPLITS)}")
        if cfg.split_version not in SPLIT_VERSIONS:
            raise ConfigError(f"{source}: unknown split_version {cfg.split_version!r}; choose one of: "
                              f"{', '.join(map(str, SPLIT_VERSIONS))}")  # fmt: skip
        for key in ("holdout", "validation"):
            if not 0.0 <= getattr(cfg, key) < 1.0:
                raise ConfigError(f"{source}: expected {key} in [0, 1) (got {getattr(cfg, key)})")
        d = cfg.dilations
        if not isinstance(d, (list, tuple)) or not d or not all(isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in d):
            raise ConfigError(f"{source}: expected dilations as a list of positive integers, e.g. [1, 4, 16] (got {d!r})")
        cfg = dataclasses.replace(cfg, dilations=tuple(d))
        if cfg.panel and cfg.network != "gcnn":
            raise ConfigError(f"{source}: panel: true needs network: gcnn (got network: {cfg.network})")
        if not cfg.weight_decay >= 0.0:
            raise ConfigError(f"{source}: expected weight_decay >= 0 (got {cfg.weight_decay})")
        if cfg.init and cfg.init != "default" and not Path(cfg.init).is_file():
            raise ConfigError(f"{source}: init: {cfg.init!r}: no such surrogate checkpoint")
        return cfg


def with_defaults(config: dict) -> dict:
    """A checkpoint's stored config with the defaults of keys added since it was written."""
    return {**dataclasses.asdict(SurrogateTrainConfig()), **LEGACY_DEFAULTS, **config}


def config_differences(stored: dict, cfg: SurrogateTrainConfig, ignore: tuple[str, ...] = ()) -> list[str]:
    """The settings in which a checkpoint's stored config (``ck["config"]``; keys added since it was written
    read as their defaults) differs from ``cfg``, outside ``ignore``: ``["hidden: 128 in the checkpoint, 64 in
    the config", ...]`` sorted by key; empty when they agree."""
    have, want = with_defaults(stored), dataclasses.asdict(cfg)
    return [f"{k}: {have.get(k)!r} in the checkpoint, {want.get(k)!r} in the config"
            for k in sorted(set(have) | set(want)) if k not in ignore and have.get(k) != want.get(k)]


def family(key: str, version: int = 2) -> str:
    """The shape family of a sample key: the parent airfoil before any ``@variant`` and, with ``version`` 2,
    before the flow conditions (``naca:0012@doe3|alpha=0,mach=0.85`` -> ``naca:0012``; version 1 kept a
    parent's conditions, see :class:`SurrogateTrainConfig`)."""
    head = key.split("|", 1)[0] if version >= 2 else key
    return head.split("@", 1)[0]


def is_holdout(key: str, fraction: float, salt: str = "", split: str = "key", version: int = 2) -> bool:
    """Deterministic split by the hash of the key (``split="key"``) or of its :func:`family`
    (``split="family"``, named by ``version``); ``salt`` gives an independent second split."""
    name = family(key, version) if split == "family" else key
    h = int(hashlib.sha1((salt + name).encode()).hexdigest()[:8], 16) / 0xFFFFFFFF
    return h < fraction


def split_samples(samples: list[Sample], fraction: float, salt: str = "", split: str = "key",
                  version: int = 2) -> tuple[list[Sample], list[Sample]]:  # fmt: skip
    """``(kept, held out)`` by :func:`is_holdout`."""
    out = ([], [])
    for s in samples:
        out[is_holdout(s.key, fraction, salt, split, version)].append(s)
    return out


def load_training_samples(path: str | Path, max_samples: int = 0, oscillating: bool = False) -> list[Sample]:
    """Converged samples (with ``oscillating``, limit cycles too, at their mean Cd) of one flow condition,
    one CFD template and one surface size; a mix is an error (Cd depends on the mesh: samples of two
    templates are two referees)."""
    with SampleStore(path, readonly=True) as store:
        if oscillating:
            samples = [s for s in store.samples(status=None, order="finished") if s.status in ("converged", "oscillating")]
        else:
            samples = store.samples(status="converged", order="finished")
    if max_samples:
        samples = samples[:max_samples]
    samples.sort(key=lambda s: s.key)
    if len(samples) < 5:
        raise ConfigError(f"{path}: only {len(samples)} converged CFD samples; at least 5 are needed to train")
    conds = {json.dumps(s.conditions, sort_keys=True) for s in samples}
    sizes = {len(s.surface) for s in samples}
    templates = {s.template for s in samples}
    if len(conds) > 1 or len(sizes) > 1:
        raise ConfigError(f"{path}: samples mix flow conditions {sorted(conds)} or surface sizes {sorted(sizes)}")
    if len(templates) > 1:
        raise ConfigError(f"{path}: samples of several CFD templates {sorted(templates)}; train on one template's")
    return samples


def saw_first_n(ck: dict, data: str | Path, n: int, oscillating: bool = False) -> bool:
    """Whether the checkpoint ``ck`` (a loaded ``model.pt``) was trained and held out on exactly the first
    ``n`` converged samples of ``data`` (with ``oscillating``, settled ones: limit cycles too) in the order
    they finished (``max_samples: n``; a checkpoint trained with ``max_samples: 0`` when the store held
    exactly ``n`` such samples saw the same ones)."""
    d = ck["data"]
    seen = set(d["train_keys"]) | set(d["holdout_keys"]) | set(d.get("validation_keys", []))
    return seen == {s.key for s in load_training_samples(data, n, oscillating)}


def recent_indices(path: str | Path, train: list[Sample], n: int) -> list[int]:
    """Positions in ``train`` of its last ``n`` samples to finish (by the store's finish time); none for 0."""
    if n <= 0:
        return []
    keys = {s.key for s in train}
    with SampleStore(path, readonly=True) as store:
        finished = [k for k in store.finished_keys() if k in keys]
    latest = set(finished[-n:])
    return [i for i, s in enumerate(train) if s.key in latest]


def epoch_pool(n: int, recent: list[int], repeat: int, copies: int = 1,
               low: list[int] = (), low_repeat: int = 1) -> torch.Tensor:  # fmt: skip
    """The sample indices one epoch draws from ``(n * copies + extra,)``: every sample of the ``n``
    (and of each of its ``copies - 1`` mirrored blocks, sample i's copy at ``i + n``) once, the
    ``recent`` ones ``repeat`` times and the ``low`` ones ``low_repeat`` times (a sample in both gets
    the extra draws of each)."""
    parts = [torch.arange(n * copies)]
    for group, times in ((recent, repeat), (low, low_repeat)):
        if len(group) and times > 1:
            g = torch.as_tensor(list(group), dtype=torch.long)
            parts.append(torch.cat([g + c * n for c in range(copies)]).repeat(times - 1))
    return torch.cat(parts)


def recalibrate_batch_norm(net: torch.nn.Module, surface: torch.Tensor, batch_size: int, seed: int = 0,
                           panel_cp: torch.Tensor | None = None) -> torch.nn.Module:  # fmt: skip
    """Recompute every batch norm's running mean and variance of ``net`` as the plain average over the
    loops ``surface`` ``(N, S, 2)`` (``panel_cp`` ``(N, S)`` when the net takes it), fed in shuffled batches
    of ``batch_size`` in train mode; the weights are untouched and ``net`` is left in eval mode."""
    bns = [m for m in net.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    momenta = [m.momentum for m in bns]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None  # a cumulative average over the batches
    net.train()
    perm = torch.randperm(len(surface), generator=torch.Generator().manual_seed(seed)).to(surface.device)
    with torch.no_grad():
        for i in range(0, len(surface), batch_size):
            idx = perm[i : i + batch_size]
            net(surface[idx]) if panel_cp is None else net(surface[idx], panel_cp=panel_cp[idx])
    for m, momentum in zip(bns, momenta):
        m.momentum = momentum
    return net.eval()


def tensors(samples: list[Sample], device: torch.device) -> dict[str, torch.Tensor]:
    f = lambda a: torch.as_tensor(np.stack(a), dtype=torch.float32, device=device)  # noqa: E731
    return {"surface": f([s.surface for s in samples]), "cp": f([s.cp for s in samples]),
            "cd": f([s.cd for s in samples]), "cl": f([s.cl for s in samples])}  # fmt: skip


def mirrored(data: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """Samples mirrored about y = 0 (valid at alpha 0), loop order reversed to keep the orientation.

    Shapes: surface ``(B, S, 2)``, cp ``(B, S)``, cd/cl ``(B,)``.
    """
    idx = mirror_index(data["surface"].shape[1], data["surface"].device)
    return {"surface": mirror_surface(data["surface"]), "cp": data["cp"][:, idx], "cd": data["cd"], "cl": -data["cl"]}


def build_network(cfg: SurrogateTrainConfig, n_vertices: int) -> torch.nn.Module:
    if cfg.network == "gcnn":
        return NETWORKS["gcnn"](hidden=cfg.hidden, blocks=cfg.blocks, layers_per_block=cfg.layers_per_block,
                                dilations=cfg.dilations, curvature=cfg.curvature, panel=cfg.panel)
    return NETWORKS["mlp"](n_vertices=n_vertices, hidden=4 * cfg.hidden, layers=cfg.mlp_layers)


def _init_path(init: str) -> Path:
    """The checkpoint an ``init`` setting names (``default``: the shipped one)."""
    return DEFAULT_CHECKPOINT if init == "default" else Path(init)


def initial_weights(cfg: SurrogateTrainConfig, net: torch.nn.Module) -> dict:
    """The state dict ``cfg.init`` holds for ``net`` (member ``cfg.init_member`` of an ensemble); a checkpoint of
    another architecture or format is a :class:`ConfigError` naming the file."""
    path = _init_path(cfg.init)
    ck = load_checkpoint(path, map_location="cpu")
    if not isinstance(ck, dict) or ck.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(f"{path}: init: not an aero-opt pressure-surrogate checkpoint")
    entry = ck
    if ck["network"] == "ensemble":
        if not 0 <= cfg.init_member < len(ck["members"]):
            raise ConfigError(f"{path}: init_member {cfg.init_member}: the ensemble has members 0-{len(ck['members']) - 1}")
        entry = ck["members"][cfg.init_member]
    if entry["network"] != cfg.network or entry["arch"] != net.arch:
        raise ConfigError(f"{path}: init: a {entry['network']} with {entry['arch']}, but the config builds a "
                          f"{cfg.network} with {net.arch}")  # fmt: skip
    return entry["net"]


def families_seen_by_init(cfg: SurrogateTrainConfig, validation: bool = True) -> set[str]:
    """The shape families (:func:`family`, version 2) whose samples the ``cfg.init`` weights trained on, and
    with ``validation`` also chose settings on: its training (and validation) keys, and those of the weights
    it was fine-tuned from in turn. Empty without ``init``."""
    seen: set[str] = set()
    path = _init_path(cfg.init) if cfg.init else None
    for _ in range(16):  # a chain of fine-tunes; a checkpoint naming itself ends it
        if path is None or not path.is_file():
            break
        ck = load_checkpoint(path, map_location="cpu")
        data = ck.get("data", {}) if isinstance(ck, dict) else {}
        keys = [*data.get("train_keys", []), *(data.get("validation_keys", []) if validation else [])]
        seen |= {family(k) for k in keys}
        configs = ck.get("config", {}).get("ensemble") or [ck.get("config", {})]
        init = next((c.get("init") for c in configs if c.get("init")), "")
        nxt = _init_path(init) if init else None
        path = None if nxt is None or nxt.resolve() == path.resolve() else nxt
    return seen


def split_for_training(samples: list[Sample], cfg: SurrogateTrainConfig) -> tuple[list[Sample], list[Sample], list[Sample], int]:
    """``(train, validation, test, moved)``: the family (or key) split of ``cfg``, then every test sample of a
    family the ``init`` weights trained or chose settings on, and every validation sample of a family they
    trained on (:func:`families_seen_by_init`), moved to training, so the test split holds only families no
    weight has learned from and the validation split none that a weight has fitted. Weights validated on
    the same families as this split (a pretraining with the same split) keep their validation split.
    ``moved`` counts the samples moved."""
    train, test = split_samples(samples, cfg.holdout, split=cfg.split, version=cfg.split_version)
    train, val = split_samples(train, cfg.validation, salt="validation:", split=cfg.split, version=cfg.split_version)
    seen, trained = families_seen_by_init(cfg), families_seen_by_init(cfg, validation=False)
    moved = [s for s in test if family(s.key) in seen] + [s for s in val if family(s.key) in trained]
    if moved:
        ids = {id(s) for s in moved}
        val, test = [s for s in val if id(s) not in ids], [s for s in test if id(s) not in ids]
        order = {id(s): i for i, s in enumerate(samples)}
        train = sorted(train + moved, key=lambda s: order[id(s)])
    return train, val, test, len(moved)


def with_panel_cp(data: dict[str, torch.Tensor], chunk: int = 64) -> dict[str, torch.Tensor]:
    """``data`` plus ``panel_cp`` ``(B, S)``: the panel-method input of every surface, solved once (no gradient)."""
    from surrogates.panel import panel_cp_feature

    with torch.no_grad():
        cps = [panel_cp_feature(s) for s in data["surface"].split(chunk)]
    return {**data, "panel_cp": torch.cat(cps)}


def _loss(net, batch: dict[str, torch.Tensor], alpha: float, cfg: SurrogateTrainConfig) -> tuple[torch.Tensor, dict]:
    cp = net(batch["surface"], panel_cp=batch["panel_cp"]) if "panel_cp" in batch else net(batch["surface"])
    cd, cl = pressure_force_coefficients(batch["surface"], cp, alpha)
    parts = {"cp": ((cp - batch["cp"]) ** 2).mean(), "cd": ((cd - batch["cd"]) ** 2).mean(),
             "cl": ((cl - batch["cl"]) ** 2).mean()}  # fmt: skip
    return parts["cp"] + cfg.w_cd * parts["cd"] + cfg.w_cl * parts["cl"], parts


def _val_cd_counts(net, data: dict[str, torch.Tensor], alpha: float, cfg: SurrogateTrainConfig) -> float:
    """Cd mean absolute error in drag counts on the validation samples, predicted as the ``gcnn``
    surrogate predicts (mirror-averaged at alpha 0 when ``mirror`` is on)."""
    net.eval()
    with torch.no_grad():
        sym = cfg.mirror and abs(alpha) < 1e-12
        cp = symmetrized(net, data["surface"]) if sym else net(data["surface"])
        cd, _ = pressure_force_coefficients(data["surface"], cp, alpha)
    net.train()
    return float(1e4 * (cd - data["cd"]).abs().mean())


def train_surrogate(cfg: SurrogateTrainConfig, out: str | Path, progress: bool = True) -> Path:
    """Train (or resume) into ``out``; returns ``out/model.pt``.

    ``out`` receives ``latest.pt`` every ``checkpoint_every`` epochs, ``history.jsonl`` and at the end
    ``model.pt`` and ``config.yaml``.
    """
    from aero_opt.device import resolve_device

    out = Path(out)
    samples = load_training_samples(cfg.data, cfg.max_samples, oscillating=cfg.oscillating)
    train, val, test, moved = split_for_training(samples, cfg)
    if not train:
        raise ConfigError(f"{cfg.data}: the holdout of {cfg.holdout} leaves no training samples")
    out.mkdir(parents=True, exist_ok=True)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    device = resolve_device(cfg.device)
    torch.manual_seed(cfg.seed)
    alpha = float(samples[0].conditions.get("alpha", 0.0))
    data = tensors(train, device)
    if cfg.mirror and abs(alpha) < 1e-12:
        data = {k: torch.cat([v, mirrored(data)[k]]) for k, v in data.items()}
    if cfg.panel and cfg.network == "gcnn":
        data = with_panel_cp(data)
    net = build_network(cfg, data["surface"].shape[1]).to(device)
    if cfg.init:
        net.load_state_dict(initial_weights(cfg, net))
    if cfg.weight_decay > 0:
        opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    else:
        opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    val_data = tensors(val, device) if val else None
    keys = [s.key for s in train]
    start, latest = 0, out / "latest.pt"
    if latest.exists():
        ck = load_checkpoint(latest, map_location=device)
        diffs = config_differences(ck["config"], cfg, ignore=("epochs", "device", "threads"))
        if ck["train_keys"] != keys:
            diffs.append(f"training samples: {len(ck['train_keys'])} in the checkpoint, {len(keys)} now, or other keys")
        if diffs:
            raise ConfigError(f"{latest}: was written with another config or dataset ({'; '.join(diffs)}); "
                              "use a new output folder")
        net.load_state_dict(ck["net"])
        opt.load_state_dict(ck["optim"])
        start = ck["epoch"]
        torch.set_rng_state(ck["torch_rng"])
    low = [i for i, s in enumerate(train) if s.cd < cfg.low_drag]
    pool = epoch_pool(len(train), recent_indices(cfg.data, train, cfg.recent), cfg.recent_repeat,
                      copies=len(data["cd"]) // len(train), low=low, low_repeat=cfg.low_drag_repeat)  # fmt: skip
    n = len(pool)
    gen = torch.Generator().manual_seed(cfg.seed)
    for _ in range(start):
        torch.randperm(n, generator=gen)
    bar = tqdm(range(start, cfg.epochs), desc=f"train {cfg.network}", unit="epoch", disable=not progress)
    for epoch in bar:
        t0 = time.perf_counter()
        if cfg.lr_final > 0:
            lr = cfg.lr_final + 0.5 * (cfg.lr - cfg.lr_final) * (1 + math.cos(math.pi * epoch / cfg.epochs))
            for group in opt.param_groups:
                group["lr"] = lr
        net.train()
        perm = pool[torch.randperm(n, generator=gen)].to(device)
        sums = {"loss": 0.0, "cp": 0.0, "cd": 0.0, "cl": 0.0}
        batches = [perm[i : i + cfg.batch_size] for i in range(0, n, cfg.batch_size)]
        batches = [b for b in batches if len(b) > 1] or batches  # batch norm needs two samples
        for idx in batches:
            loss, parts = _loss(net, {k: v[idx] for k, v in data.items()}, alpha, cfg)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sums["loss"] += float(loss.detach())
            for k, v in parts.items():
                sums[k] += float(v.detach())
        rec = {"epoch": epoch + 1, "seconds": time.perf_counter() - t0, **{k: v / len(batches) for k, v in sums.items()}}
        at_checkpoint = (epoch + 1) % cfg.checkpoint_every == 0 or epoch + 1 == cfg.epochs
        if val_data is not None and at_checkpoint:
            rec["val_cd_counts"] = _val_cd_counts(net, val_data, alpha, cfg)
        bar.set_postfix(cp=f"{rec['cp']:.2e}", cd_counts=f"{1e4 * rec['cd'] ** 0.5:.1f}",
                        **({"val": f"{rec['val_cd_counts']:.1f}"} if "val_cd_counts" in rec else {}))
        with open(out / "history.jsonl", "a") as fh:
            fh.write(json.dumps(rec) + "\n")
        if at_checkpoint:
            ck = {"config": dataclasses.asdict(cfg), "net": net.state_dict(), "optim": opt.state_dict(),
                  "epoch": epoch + 1, "torch_rng": torch.get_rng_state(), "train_keys": keys}  # fmt: skip
            atomic_write(latest, lambda tmp: torch.save(ck, tmp))
    if cfg.bn_recalibrate > 0:
        recalibrate_batch_norm(net, data["surface"], cfg.bn_recalibrate, cfg.seed, data.get("panel_cp"))
    net.eval()
    model = out / "model.pt"
    ck = {"format": CHECKPOINT_FORMAT, "network": cfg.network, "arch": net.arch, "net": net.state_dict(),
          "conditions": samples[0].conditions, "template": samples[0].template,
          "n_vertices": int(data["surface"].shape[1]), "config": dataclasses.asdict(cfg),
          "data": {"path": str(cfg.data), "n_train": len(train), "n_holdout": len(test), "moved_seen_by_init": moved,
                   "train_keys": keys, "holdout_keys": [s.key for s in test],
                   "validation_keys": [s.key for s in val]}}  # fmt: skip
    atomic_write(model, lambda tmp: torch.save(ck, tmp))
    plain = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(cfg).items()}
    (out / "config.yaml").write_text(yaml.safe_dump(plain, sort_keys=False))
    return model
