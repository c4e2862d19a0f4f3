"""Ensembles of pressure networks trained on the same samples: the surrogate predicts their mean Cp.

A training config with an ``ensemble:`` list trains one member per entry; each entry is a mapping of
settings that override the shared ones above it (``{}``: the shared settings as they are)::

    max_samples: 285
    hidden: 64
    ...
    ensemble:
      - {}                  # member 0: the shared settings
      - {curvature: true}   # member 1: the same with the curvature inputs

Members land in ``OUT/member-<i>/`` (each resumable as a single training), and when all are done
``OUT/model.pt`` holds them together. The members must see the same samples and the same holdout,
so ``data``, ``max_samples``, ``holdout``, ``split``, ``split_version`` and ``validation`` are shared settings only. Cd and Cl are linear in Cp,
so the ensemble's Cd is the mean of the members' Cd: averaging reduces the scatter that one
training run has from its seed and settings.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

from aero_opt.checkpoint import load_checkpoint
from aero_opt.config_utils import read_yaml_mapping
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write

SHARED_ONLY = ("data", "max_samples", "holdout", "split", "split_version", "validation")


class MemberMean(nn.Module):
    """The mean of member networks' per-vertex outputs.

    Shapes: surface ``(B, S, 2)`` -> Cp ``(B, S)``.
    """

    def __init__(self, members: list[nn.Module]) -> None:
        super().__init__()
        if not members:
            raise ConfigError("an ensemble needs at least one member network")
        self.members = nn.ModuleList(members)

    def forward(self, surface: torch.Tensor) -> torch.Tensor:
        return torch.stack([m(surface) for m in self.members]).mean(dim=0)


@dataclass(frozen=True)
class EnsembleTrainConfig:
    """The members' training settings, one :class:`~surrogates.gcnn.training.SurrogateTrainConfig` each."""

    members: tuple

    @classmethod
    def from_dict(cls, raw: dict, source: str = "config") -> "EnsembleTrainConfig":
        from surrogates.gcnn.training import SurrogateTrainConfig

        entries = raw.get("ensemble")
        if not isinstance(entries, list) or not entries:
            raise ConfigError(f"{source}: ensemble: expected a non-empty list of setting overrides, e.g. [{{}}, "
                              f"{{curvature: true}}] (got {entries!r})")  # fmt: skip
        shared = {k: v for k, v in raw.items() if k != "ensemble"}
        members = []
        for i, entry in enumerate(entries):
            where = f"{source}: ensemble[{i}]"
            if entry is None:
                entry = {}
            if not isinstance(entry, dict):
                raise ConfigError(f"{where}: expected a mapping of settings to override (got {entry!r})")
            fixed = sorted(set(entry) & set(SHARED_ONLY + ("ensemble",)))
            if fixed:
                raise ConfigError(f"{where}: {fixed} must be shared by all members; set them above the ensemble list")
            members.append(SurrogateTrainConfig.from_dict({**shared, **entry}, where))
        return cls(members=tuple(members))


def load_train_config(path: str | Path):
    """A training YAML as a :class:`SurrogateTrainConfig`, or as an :class:`EnsembleTrainConfig` when it
    has an ``ensemble:`` list."""
    from surrogates.gcnn.training import SurrogateTrainConfig

    raw = read_yaml_mapping(path)
    if "ensemble" in raw:
        return EnsembleTrainConfig.from_dict(raw, str(path))
    return SurrogateTrainConfig.from_dict(raw, str(path))


def with_changes(cfg, **changes):
    """``cfg`` (single or ensemble) with ``changes`` applied (to every member of an ensemble)."""
    if isinstance(cfg, EnsembleTrainConfig):
        return EnsembleTrainConfig(members=tuple(dataclasses.replace(m, **changes) for m in cfg.members))
    return dataclasses.replace(cfg, **changes)


def _train_member(cfg, out: str) -> str:
    """One member in a worker process (spawned: no torch state is shared with the parent)."""
    from surrogates.gcnn.training import train_surrogate

    return str(train_surrogate(cfg, out, progress=False))


def train(cfg, out: str | Path, progress: bool = True, member: int | None = None, jobs: int = 1) -> Path | None:
    """Train a single config or an ensemble into ``out``; returns ``out/model.pt``.

    For an ensemble, ``member`` trains only that member (so members can train side by side, one process
    each); the ensemble's ``model.pt`` is assembled once every member has its own, and ``None`` is
    returned while some are missing. ``jobs > 1`` trains up to that many members at once, each in its
    own process (the same networks, bit for bit, as one after another: each member has its own seed and
    its ``threads`` setting).
    """
    from surrogates.gcnn.training import train_surrogate

    out = Path(out)
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: expected a positive number of processes")
    if not isinstance(cfg, EnsembleTrainConfig):
        if member is not None:
            raise ConfigError(f"--member {member}: the config is a single network, not an ensemble")
        return train_surrogate(cfg, out, progress=progress)
    n = len(cfg.members)
    # fine-tuning an ensemble: member i starts from member i of an ensemble ``init`` (of a single network: all from it)
    cfg = EnsembleTrainConfig(members=tuple(dataclasses.replace(m, init_member=i) if m.init and _is_ensemble(m.init) else m
                                            for i, m in enumerate(cfg.members)))  # fmt: skip
    if member is not None and not 0 <= member < n:
        raise ConfigError(f"--member {member}: the ensemble has members 0-{n - 1}")
    todo = [member] if member is not None else list(range(n))
    if jobs > 1 and len(todo) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        from tqdm import tqdm

        from aero_opt.openfoam_env import die_with_parent

        ctx = multiprocessing.get_context("spawn")  # a killed loop takes its training workers with it
        with ProcessPoolExecutor(max_workers=min(jobs, len(todo)), mp_context=ctx, initializer=die_with_parent) as pool:
            futures = [pool.submit(_train_member, cfg.members[i], str(out / f"member-{i}")) for i in todo]
            for f in tqdm(futures, desc=f"train {n} members, {min(jobs, len(todo))} at a time", unit="member",
                          disable=not progress):
                f.result()  # a member's error (e.g. ConfigError) is raised here, by name
    else:
        for i in todo:
            train_surrogate(cfg.members[i], out / f"member-{i}", progress=progress)
    paths = [out / f"member-{i}" / "model.pt" for i in range(n)]
    if not all(p.is_file() for p in paths):
        return None
    return assemble(paths, out / "model.pt")


def _is_ensemble(path: str) -> bool:
    from surrogates.gcnn.training import DEFAULT_CHECKPOINT

    ck = load_checkpoint(DEFAULT_CHECKPOINT if path == "default" else path, map_location="cpu")
    return isinstance(ck, dict) and ck.get("network") == "ensemble"


def assemble(paths: list[Path], out: Path) -> Path:
    """Write the ensemble checkpoint ``out`` from finished member checkpoints trained on the same samples."""
    from surrogates.gcnn.training import CHECKPOINT_FORMAT

    cks = [load_checkpoint(p, map_location="cpu") for p in paths]
    first = cks[0]
    for p, ck in zip(paths[1:], cks[1:]):
        for key in ("conditions", "template", "n_vertices"):
            if ck[key] != first[key]:
                raise ConfigError(f"{p}: {key} {ck[key]!r} differs from {paths[0]}'s {first[key]!r}")
        if ck["data"]["train_keys"] != first["data"]["train_keys"] or ck["data"]["holdout_keys"] != first["data"]["holdout_keys"]:
            raise ConfigError(f"{p}: trained on other samples than {paths[0]}; ensemble members share their data")
    ck = {"format": CHECKPOINT_FORMAT, "network": "ensemble",
          "members": [{"network": c["network"], "arch": c["arch"], "net": c["net"], "config": c["config"]} for c in cks],
          "conditions": first["conditions"], "template": first["template"], "n_vertices": first["n_vertices"],
          "config": {"ensemble": [c["config"] for c in cks]}, "data": first["data"]}  # fmt: skip
    atomic_write(out, lambda tmp: torch.save(ck, tmp))
    return out


def network_from_checkpoint(ck: dict) -> nn.Module:
    """The network a surrogate checkpoint holds (a :class:`MemberMean` for an ensemble), weights loaded."""
    from surrogates.gcnn.model import NETWORKS

    def one(entry: dict) -> nn.Module:
        net = NETWORKS[entry["network"]](**entry["arch"])
        net.load_state_dict(entry["net"])
        return net

    if ck["network"] == "ensemble":
        return MemberMean([one(m) for m in ck["members"]])
    return one(ck)


def describe(ck: dict) -> str:
    """``gcnn``, ``mlp``, or for an ensemble e.g. ``ensemble of 2 (gcnn, gcnn)``."""
    if ck["network"] != "ensemble":
        return ck["network"]
    return f"ensemble of {len(ck['members'])} ({', '.join(m['network'] for m in ck['members'])})"
