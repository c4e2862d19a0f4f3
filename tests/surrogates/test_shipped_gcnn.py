"""The shipped GCNN checkpoint: it loads, names the data it was trained on (present in the shipped
dataset), and its training is deterministic, so `aero-opt train-surrogate` reproduces it."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from surrogates import FlowConditions, build_surrogate
from surrogates.dataset.store import SampleStore
from surrogates.gcnn.surrogate import DEFAULT_CHECKPOINT
from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate, with_defaults

CONFIG = "surrogates/gcnn/configs/default.yaml"


def test_shipped_checkpoint_loads_and_matches_the_shipped_dataset():
    sur = build_surrogate("gcnn", device="cpu")
    ck = torch.load(DEFAULT_CHECKPOINT, map_location="cpu", weights_only=False)
    cfg = SurrogateTrainConfig.from_yaml(CONFIG)
    assert {k: v for k, v in with_defaults(ck["config"]).items() if k not in ("device", "threads")} == \
        {k: v for k, v in dataclasses.asdict(cfg).items() if k not in ("device", "threads")}  # fmt: skip
    with SampleStore(cfg.data, readonly=True) as store:
        keys = {s.key for s in store.samples()}
    assert set(ck["data"]["train_keys"]) <= keys and set(ck["data"]["holdout_keys"]) <= keys
    assert sur.template == "coarse" and sur.conditions == {"alpha": 0.0, "mach": 0.85}
    from aero_opt.mesh.templates import build_template

    t = build_template("coarse")
    pred = sur.predict(torch.tensor(t.vertices[t.surface]), FlowConditions(0.85, 0.0))
    assert 0.0 < float(pred.cd[0]) < 0.2  # NACA 0012 template: CFD Cd 0.0503


@pytest.mark.slow
def test_training_is_deterministic(tmp_path):
    """Two trainings from the shipped config (a few epochs) give bit-identical weights."""
    cfg = dataclasses.replace(SurrogateTrainConfig.from_yaml(CONFIG), epochs=3, device="cpu")
    a = torch.load(train_surrogate(cfg, tmp_path / "a", progress=False), weights_only=False)["net"]
    b = torch.load(train_surrogate(cfg, tmp_path / "b", progress=False), weights_only=False)["net"]
    assert all(torch.equal(a[k], b[k]) for k in a)
