"""The shipped GCNN checkpoint: it loads, names the data it was trained on (present in the shipped
dataset), and its training is deterministic, so `aero-opt train-surrogate` reproduces it."""

from __future__ import annotations

import pytest
import torch

from aero_opt.checkpoint import load_checkpoint
from surrogates import FlowConditions, build_surrogate
from surrogates.gcnn.ensemble import EnsembleTrainConfig, load_train_config, train, with_changes
from surrogates.gcnn.surrogate import DEFAULT_CHECKPOINT
from surrogates.gcnn.training import config_differences, saw_first_n

CONFIG = "surrogates/gcnn/configs/default.yaml"


SHIPPED = [(CONFIG, DEFAULT_CHECKPOINT),
           # the 180-sample checkpoint that produced the batch-50 results, kept so that study reproduces
           ("surrogates/gcnn/configs/gcnn-180.yaml", DEFAULT_CHECKPOINT.parent / "gcnn-180.pt")]


def _checkpoint_and_config(config: str, checkpoint) -> tuple[dict, tuple, list[dict]]:
    """``(ck, members, stored)``: the loaded checkpoint, the config's member configs and the checkpoint's
    stored member configs, as many of each."""
    ck = load_checkpoint(checkpoint, map_location="cpu")
    parsed = load_train_config(config)
    members = parsed.members if isinstance(parsed, EnsembleTrainConfig) else (parsed,)
    stored = ck["config"]["ensemble"] if ck["network"] == "ensemble" else [ck["config"]]
    assert len(stored) == len(members)
    return ck, members, stored


@pytest.mark.parametrize("config, checkpoint", SHIPPED, ids=["default", "gcnn-180"])
def test_shipped_checkpoint_loads_and_matches_its_config_and_the_shipped_dataset(config, checkpoint):
    sur = build_surrogate("gcnn", checkpoint=str(checkpoint), device="cpu")
    ck, members, stored = _checkpoint_and_config(config, checkpoint)
    for have, cfg in zip(stored, members):
        # ``data`` is where the samples live (the dataset file was renamed when the templates' farfield moved);
        # saw_first_n below checks that the config's file holds exactly the samples the checkpoint saw.
        assert config_differences(have, cfg, ignore=("device", "threads", "max_samples", "data")) == []
        # The config's max_samples picks exactly the samples the checkpoint saw (a checkpoint trained with
        # max_samples 0 when the store held that many converged samples saw the same first N).
        assert have["max_samples"] in (0, cfg.max_samples)
    assert saw_first_n(ck, members[0].data, members[0].max_samples)
    assert sur.surface_template == "coarse" and sur.conditions == {"alpha": 0.0, "mach": 0.85}
    from aero_opt.mesh.templates import build_template

    t = build_template("coarse")
    pred = sur.predict(torch.tensor(t.vertices[t.surface]), FlowConditions(0.85, 0.0))
    assert 0.0 < float(pred.cd[0]) < 0.2  # NACA 0012 template: CFD Cd 0.0503


@pytest.mark.slow
def test_training_is_deterministic(tmp_path):
    """Two trainings from the shipped config (a few epochs) give bit-identical weights."""
    cfg = with_changes(load_train_config(CONFIG), epochs=3, device="cpu")
    a, b = (load_checkpoint(train(cfg, tmp_path / d, progress=False)) for d in "ab")
    nets = lambda ck: [m["net"] for m in ck["members"]] if ck["network"] == "ensemble" else [ck["net"]]  # noqa: E731
    assert all(torch.equal(x[k], y[k]) for x, y in zip(nets(a), nets(b)) for k in x)


def test_shipped_surrogate_cd_gradient_matches_finite_differences():
    """d Cd / d vertices of the shipped surrogate (the ensemble, symmetrised; in double precision) on the
    NACA 0012 template surface, against central differences."""
    import numpy as np

    from aero_opt.mesh.templates import build_template

    sur = build_surrogate("gcnn", device="cpu")
    sur.net.double()
    t = build_template("coarse")
    s = torch.tensor(t.vertices[t.surface], dtype=torch.float64)
    cond = FlowConditions(0.85, 0.0)
    x = s.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(sur.predict(x, cond).cd.sum(), x)
    rng = np.random.default_rng(2)
    for i, j in zip(rng.integers(0, len(s), 6), rng.integers(0, 2, 6)):
        e = torch.zeros_like(s)
        e[i, j] = 1e-7  # near the leading edge (vertex 66) a step of 1e-5 is still 11 % off: the curvature inputs
        fd = (sur.predict(s + e, cond).cd - sur.predict(s - e, cond).cd) / 2e-7
        assert float(g[i, j]) == pytest.approx(float(fd), rel=1e-4, abs=1e-7)


# Scored on a test split fixed by shape family: the 20 c pretraining, then its fine-tunes on the 100 c store
# (families are hashed by name, so all hold out the same ones).
FAMILY_SPLIT = [("surrogates/gcnn/configs/r20-family.yaml", DEFAULT_CHECKPOINT.parent / "r20-family.pt"),
                ("surrogates/gcnn/configs/coarse-family.yaml", DEFAULT_CHECKPOINT.parent / "coarse-family.pt"),
                ("surrogates/gcnn/configs/coarse-grown.yaml", DEFAULT_CHECKPOINT.parent / "coarse-grown.pt"),
                ("surrogates/gcnn/configs/coarse-226.yaml", DEFAULT_CHECKPOINT.parent / "coarse-226.pt")]


def test_family_split_checkpoints_match_their_configs_and_no_weight_trained_on_a_test_family():
    """Each family-split checkpoint was trained by its config on the first ``max_samples`` settled samples of
    its store; each fine-tune's test families are none that it, or the weights it started from,
    trained or chose settings on, and it moved no held-out sample to training."""
    from surrogates.gcnn.training import families_seen_by_init, family

    loaded = [_checkpoint_and_config(config, checkpoint) for config, checkpoint in FAMILY_SPLIT]
    for ck, members, stored in loaded:
        for have, cfg in zip(stored, members):
            assert config_differences(have, cfg, ignore=("device", "threads")) == []
        assert saw_first_n(ck, members[0].data, members[0].max_samples, members[0].oscillating)
    for ck, members, _ in loaded[1:]:  # the fine-tunes
        fine = members[0]
        d = ck["data"]
        test = {family(k) for k in d["holdout_keys"]}
        assert len(test) >= 5 and d.get("moved_seen_by_init", 0) == 0
        assert not test & families_seen_by_init(fine, validation=True)
        assert not test & {family(k) for k in [*d["train_keys"], *d.get("validation_keys", [])]}
