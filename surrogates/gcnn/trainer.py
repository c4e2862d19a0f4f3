"""The GCNN's trainer, registered as ``gcnn``: single networks and ensembles (:mod:`surrogates.gcnn.ensemble`)."""

from __future__ import annotations

from pathlib import Path

from aero_opt.surrogate.training import SurrogateTrainer, register_trainer
from surrogates.gcnn.ensemble import load_train_config, train, with_changes


@register_trainer("gcnn")
class GCNNTrainer(SurrogateTrainer):
    """Options of :meth:`train`: ``member`` (an ensemble's member to train alone), ``device``, ``network``
    (``gcnn`` or ``mlp``) and ``max_samples`` override the config's."""

    surrogate = "gcnn"

    def check_config(self, path: str | Path) -> None:
        load_train_config(path)

    def train(self, config: str | Path, out: str | Path, data: str | Path | None = None, epochs: int = 0,
              progress: bool = True, jobs: int = 1, **options) -> Path | None:  # fmt: skip
        member = options.pop("member", None)
        changes = {k: v for k, v in options.items() if v is not None}
        if data is not None:
            changes["data"] = str(data)
        if epochs:
            changes["epochs"] = epochs
        cfg = load_train_config(config)
        return train(with_changes(cfg, **changes) if changes else cfg, out, progress=progress, member=member, jobs=jobs)
