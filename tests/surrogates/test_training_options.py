"""Training options for choosing settings without the holdout: a validation split (disjoint from the
holdout, scored during training) and decoupled weight decay."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch

from aero_opt.errors import ConfigError
from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate
from tests.surrogates.helpers import synthetic_store


def _cfg(db, **kw):
    base = dict(data=str(db), hidden=8, blocks=2, layers_per_block=2, epochs=4, batch_size=4, holdout=0.2,
                checkpoint_every=2, device="cpu", threads=1)  # fmt: skip
    return SurrogateTrainConfig(**{**base, **kw})


def test_validation_split_is_disjoint_and_scored(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=24)
    model = train_surrogate(_cfg(db, validation=0.3, weight_decay=0.01), tmp_path / "run", progress=False)
    d = torch.load(model, weights_only=False)["data"]
    train, hold, val = set(d["train_keys"]), set(d["holdout_keys"]), set(d["validation_keys"])
    assert val and hold and train and not (val & hold) and not (val & train) and not (train & hold)
    assert len(train | hold | val) == 24
    # the holdout is the same with or without a validation split: it depends on the key only
    d0 = torch.load(train_surrogate(_cfg(db), tmp_path / "run0", progress=False), weights_only=False)["data"]
    assert set(d0["holdout_keys"]) == hold and set(d0["train_keys"]) == train | val
    hist = [json.loads(line) for line in (tmp_path / "run/history.jsonl").read_text().splitlines()]
    scored = [h["epoch"] for h in hist if "val_cd_counts" in h]
    assert scored == [2, 4] and all(h["val_cd_counts"] >= 0 for h in hist if "val_cd_counts" in h)
    assert d0["validation_keys"] == []


def test_weight_decay_changes_the_weights(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    a = torch.load(train_surrogate(_cfg(db), tmp_path / "a", progress=False), weights_only=False)["net"]
    b = torch.load(train_surrogate(_cfg(db, weight_decay=0.1), tmp_path / "b", progress=False), weights_only=False)["net"]
    assert any(not torch.equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("field,value", [("validation", 1.0), ("validation", -0.1), ("weight_decay", -1e-3)])
def test_bad_training_options_are_rejected(field, value):
    raw = {k: v for k, v in dataclasses.asdict(SurrogateTrainConfig()).items()}
    raw[field] = value
    with pytest.raises(ConfigError, match=field):
        SurrogateTrainConfig.from_dict(raw, "cfg.yaml")
