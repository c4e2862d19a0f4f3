"""Training options for choosing settings without the holdout: a validation split (disjoint from the
holdout, scored during training) and decoupled weight decay."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import torch

from aero_opt.checkpoint import load_checkpoint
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
    d = load_checkpoint(model)["data"]
    train, hold, val = set(d["train_keys"]), set(d["holdout_keys"]), set(d["validation_keys"])
    assert val and hold and train and not (val & hold) and not (val & train) and not (train & hold)
    assert len(train | hold | val) == 24
    # the holdout is the same with or without a validation split: it depends on the key only
    d0 = load_checkpoint(train_surrogate(_cfg(db), tmp_path / "run0", progress=False))["data"]
    assert set(d0["holdout_keys"]) == hold and set(d0["train_keys"]) == train | val
    hist = [json.loads(line) for line in (tmp_path / "run/history.jsonl").read_text().splitlines()]
    scored = [h["epoch"] for h in hist if "val_cd_counts" in h]
    assert scored == [2, 4] and all(h["val_cd_counts"] >= 0 for h in hist if "val_cd_counts" in h)
    assert d0["validation_keys"] == []


def test_weight_decay_changes_the_weights(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    a = load_checkpoint(train_surrogate(_cfg(db), tmp_path / "a", progress=False))["net"]
    b = load_checkpoint(train_surrogate(_cfg(db, weight_decay=0.1), tmp_path / "b", progress=False))["net"]
    assert any(not torch.equal(a[k], b[k]) for k in a)


def test_dilated_convolution_reaches_the_vertices_d_steps_away():
    """Known answer: with W_0 = 0 and W_1 = I, an impulse at vertex 0 lands, halved, on vertices +-d."""
    from surrogates.gcnn.model import LoopGraphConv

    conv = LoopGraphConv(1, 1, dilation=3)
    with torch.no_grad():
        conv.self_lin.weight.zero_()
        conv.self_lin.bias.zero_()
        conv.nb_lin.weight.fill_(1.0)
    h = torch.zeros(1, 10, 1)
    h[0, 0, 0] = 1.0
    out = conv(h)[0, :, 0]
    want = torch.zeros(10)
    want[3] = want[7] = 0.5  # the loop closes: vertex 0 - 3 is vertex 7
    torch.testing.assert_close(out, want)


def test_dilated_gcnn_trains_saves_and_predicts_mirror_equivariantly(tmp_path):
    from surrogates import FlowConditions, build_surrogate
    from surrogates.gcnn.symmetry import mirror_surface
    from tests.surrogates.helpers import ellipse_loop

    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    model = train_surrogate(_cfg(db, dilations=(1, 3)), tmp_path / "run", progress=False)
    ck = load_checkpoint(model)
    assert ck["arch"]["dilations"] == [1, 3]
    assert "dilations" not in load_checkpoint(train_surrogate(_cfg(db), tmp_path / "plain", progress=False))[
        "arch"]  # an undilated arch is what it always was
    assert (tmp_path / "run" / "config.yaml").read_text().count("- 3") == 1
    sur = build_surrogate("gcnn", checkpoint=str(model), device="cpu")
    assert [layer.conv.dilation for layer in sur.net.blocks[0].layers] == [1, 3]
    sur.net.double()
    s = torch.tensor(ellipse_loop(64, thickness=0.12, camber=0.03), dtype=torch.float64)[None]
    a, b = sur.predict(s, FlowConditions(0.85, 0.0)), sur.predict(mirror_surface(s), FlowConditions(0.85, 0.0))
    torch.testing.assert_close(b.cd, a.cd, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("field,value", [("validation", 1.0), ("validation", -0.1), ("weight_decay", -1e-3),
                                         ("dilations", [0]), ("dilations", []), ("dilations", "1")])  # fmt: skip
def test_bad_training_options_are_rejected(field, value):
    raw = {k: v for k, v in dataclasses.asdict(SurrogateTrainConfig()).items()}
    raw[field] = value
    with pytest.raises(ConfigError, match=field):
        SurrogateTrainConfig.from_dict(raw, "cfg.yaml")


def test_curvature_features_on_a_circle_and_under_the_mirror():
    """Known answer: on a regular N-gon of radius r every turning angle is 2 pi / N and the discrete
    curvature 1 / r to O(1/N^2); mirroring (reflect y, reverse the loop) leaves both unchanged."""
    import math

    from surrogates.gcnn.model import surface_features
    from surrogates.gcnn.symmetry import mirror_index, mirror_surface

    n, r = 200, 0.05
    t = torch.linspace(0, 2 * math.pi, n + 1, dtype=torch.float64)[:-1]
    loop = torch.stack([0.5 + r * torch.cos(t), r * torch.sin(t)], -1)[None]
    f = surface_features(loop, curvature=True)
    assert f.shape == (1, n, 8)
    torch.testing.assert_close(f[0, :, 6], torch.full((n,), 2 * math.pi / n, dtype=torch.float64))
    kappa = 10.0 * torch.sinh(f[0, :, 7])
    torch.testing.assert_close(kappa, torch.full((n,), 1 / r, dtype=torch.float64), rtol=1e-3, atol=0)
    torch.testing.assert_close(surface_features(loop)[..., :6], f[..., :6])  # the first 6 are the plain ones
    from tests.surrogates.helpers import ellipse_loop

    s = torch.tensor(ellipse_loop(64, thickness=0.12, camber=0.03), dtype=torch.float64)[None]
    fm = surface_features(mirror_surface(s), curvature=True)[:, mirror_index(64, s.device)]
    torch.testing.assert_close(fm[..., 6:], surface_features(s, curvature=True)[..., 6:])


def test_curvature_features_have_finite_difference_gradients():
    from surrogates.gcnn.model import surface_features
    from tests.surrogates.helpers import ellipse_loop

    s = torch.tensor(ellipse_loop(24, thickness=0.12, camber=0.03), dtype=torch.float64)[None].requires_grad_()
    assert torch.autograd.gradcheck(lambda x: surface_features(x, curvature=True)[..., 6:], (s,))


def test_curvature_gcnn_trains_saves_and_loads(tmp_path):
    from surrogates import FlowConditions, build_surrogate
    from tests.surrogates.helpers import ellipse_loop

    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    model = train_surrogate(_cfg(db, curvature=True), tmp_path / "run", progress=False)
    ck = load_checkpoint(model)
    assert ck["arch"]["curvature"] is True and ck["net"]["blocks.0.layers.0.conv.self_lin.weight"].shape[1] == 8
    sur = build_surrogate("gcnn", checkpoint=str(model), device="cpu")
    s = torch.tensor(ellipse_loop(64, thickness=0.12, camber=0.03), dtype=torch.float32)[None]
    assert torch.isfinite(sur.predict(s, FlowConditions(0.85, 0.0)).cd).all()
    with pytest.raises(ConfigError, match="curvature"):
        SurrogateTrainConfig.from_dict({**dataclasses.asdict(SurrogateTrainConfig()), "curvature": "yes"}, "cfg.yaml")


def test_config_differences_name_the_settings_and_skip_the_ignored():
    from surrogates.gcnn.training import config_differences

    cfg = SurrogateTrainConfig(hidden=64, epochs=900)
    stored = {**dataclasses.asdict(cfg), "hidden": 128, "epochs": 10}
    stored.pop("curvature")  # a checkpoint from before the key existed reads the default
    assert config_differences(stored, cfg, ignore=("epochs",)) == ["hidden: 128 in the checkpoint, 64 in the config"]
    assert config_differences(dataclasses.asdict(cfg), cfg) == []


def test_resume_with_another_config_names_the_setting(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    train_surrogate(_cfg(db), tmp_path / "run", progress=False)
    # more epochs resume; another width does not, and the error says which setting differs
    train_surrogate(_cfg(db, epochs=6), tmp_path / "run", progress=False)
    with pytest.raises(ConfigError, match=r"latest\.pt.*hidden: 8 in the checkpoint, 16 in the config"):
        train_surrogate(_cfg(db, epochs=8, hidden=16), tmp_path / "run", progress=False)


def _keyed(keys):
    from aero_opt.cfd.store import Sample

    return [Sample(key=k, spec=k, source="test", status="converged", conditions={}, template="coarse") for k in keys]


def test_family_split_keeps_variants_with_their_parent():
    from surrogates.gcnn.training import family, split_samples

    keys = [f"naca:{i:04d}" for i in range(40)] + [f"naca:{i:04d}@doe{j}" for i in range(40) for j in range(3)]
    kept, held = split_samples(_keyed(keys), 0.25, split="family")
    held_fams = {family(s.key) for s in held}
    assert family("naca:0012@doe3") == "naca:0012" and family("uiuc:e168@batch-50-initial-f4") == "uiuc:e168"
    assert held_fams and not held_fams & {family(s.key) for s in kept}
    assert len(held) == 4 * len(held_fams)  # each held-out family with its three variants
    # the key split scatters variants: some family is on both sides
    kept_k, held_k = split_samples(_keyed(keys), 0.25, split="key")
    assert {family(s.key) for s in held_k} & {family(s.key) for s in kept_k}


def test_family_split_keeps_a_parent_key_with_conditions_beside_its_variants():
    from surrogates.gcnn.training import family, split_samples

    cond = "|alpha=0,mach=0.85"  # dataset keys end in their flow conditions
    keys = [f"uiuc:a{i}{cond}" for i in range(60)] + [f"uiuc:a{i}@batch-50-optimized-{j}{cond}" for i in range(60) for j in range(2)]
    assert family(f"naca:0012@doe3{cond}") == family(f"naca:0012{cond}") == "naca:0012"
    kept, held = split_samples(_keyed(keys), 0.25, split="family")
    held_fams = {family(s.key) for s in held}
    assert held_fams and not held_fams & {family(s.key) for s in kept} and len(held) == 3 * len(held_fams)
    # version 1 (the shipped default.pt's split) hashed a parent with its conditions, apart from its variants
    assert family(f"naca:0012{cond}", version=1) == f"naca:0012{cond}"
    kept1, held1 = split_samples(_keyed(keys), 0.25, split="family", version=2 - 1)
    assert {family(s.key) for s in held1} & {family(s.key) for s in kept1}


def test_split_version_defaults_and_checkpoints_without_it_read_as_version_1():
    from surrogates.gcnn.training import with_defaults

    assert SurrogateTrainConfig().split_version == 2
    from surrogates.gcnn.ensemble import load_train_config

    assert {m.split_version for m in load_train_config("surrogates/gcnn/configs/default.yaml").members} == {1}
    assert with_defaults({"split": "family"})["split_version"] == 1
    with pytest.raises(ConfigError, match="unknown split_version 3; choose one of: 1, 2"):
        SurrogateTrainConfig.from_dict({"split_version": 3}, "c.yaml")


def test_unknown_split_is_a_config_error_and_old_checkpoints_read_as_key_split():
    from surrogates.gcnn.training import config_differences

    with pytest.raises(ConfigError, match="unknown split 'shape'; choose one of: family, key"):
        SurrogateTrainConfig.from_dict({"split": "shape"}, "c.yaml")
    old = {k: v for k, v in dataclasses.asdict(SurrogateTrainConfig(split="key")).items() if k != "split"}
    assert config_differences(old, SurrogateTrainConfig(split="key")) == []
    assert config_differences(old, SurrogateTrainConfig()) == ["split: 'key' in the checkpoint, 'family' in the config"]


def test_epoch_pool_repeats_the_recent_samples_and_their_mirrored_copies():
    from surrogates.gcnn.training import epoch_pool

    assert torch.equal(epoch_pool(4, [], 3, copies=2), torch.arange(8))
    assert torch.equal(epoch_pool(4, [1, 3], 1, copies=2), torch.arange(8))
    pool = epoch_pool(4, [1, 3], 3, copies=2)
    counts = torch.bincount(pool, minlength=8).tolist()
    assert counts == [1, 3, 1, 3, 1, 3, 1, 3]
    both = torch.bincount(epoch_pool(4, [1, 3], 3, copies=2, low=[0, 1], low_repeat=2), minlength=8).tolist()
    assert both == [2, 4, 1, 3, 2, 4, 1, 3]


def test_low_drag_samples_weigh_more_and_the_option_is_checked(tmp_path):
    from surrogates.gcnn.training import load_training_samples

    with pytest.raises(ConfigError, match="non-negative number for low_drag"):
        SurrogateTrainConfig.from_dict({"low_drag": -0.01}, "c.yaml")
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    cut = float(np.median([s.cd for s in load_training_samples(db)]))
    a = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0), tmp_path / "a", progress=False))["net"]
    b = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0, low_drag=cut, low_drag_repeat=3), tmp_path / "b",
                                        progress=False))["net"]  # fmt: skip
    c = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0, low_drag=cut, low_drag_repeat=1), tmp_path / "c",
                                        progress=False))["net"]  # fmt: skip
    assert any(not torch.equal(a[k], b[k]) for k in a)
    assert all(torch.equal(a[k], c[k]) for k in a)  # repeat 1: the very same epochs as without


def test_batch_norm_recalibration_averages_the_statistics_over_all_samples(tmp_path):
    from surrogates.gcnn.model import PressureGCNN, surface_features
    from surrogates.gcnn.training import recalibrate_batch_norm

    torch.manual_seed(0)
    net = PressureGCNN(hidden=8, blocks=2, layers_per_block=2)
    surface = torch.randn(12, 20, 2) * 0.1 + torch.tensor([0.5, 0.0])
    weights = {k: v.clone() for k, v in net.state_dict().items() if "running" not in k and "num_batches" not in k}
    recalibrate_batch_norm(net, surface, batch_size=64)  # one batch: the statistics of all 12 loops
    first = net.blocks[0].layers[0]
    h = first.conv(surface_features(surface)).reshape(-1, 8)  # (12 * 20, C): batch norm's samples
    assert torch.allclose(first.bn.running_mean, h.mean(0), atol=1e-6)
    assert torch.allclose(first.bn.running_var, h.var(0, unbiased=True), rtol=1e-4)
    assert all(torch.equal(v, net.state_dict()[k]) for k, v in weights.items()) and not net.training
    assert first.bn.momentum == 0.1  # the module's own momentum again

    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    a = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0), tmp_path / "a", progress=False))["net"]
    b = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0, bn_recalibrate=8), tmp_path / "b", progress=False))["net"]
    assert all(torch.equal(a[k], b[k]) for k in a if "running" not in k and "num_batches" not in k)
    assert any(not torch.equal(a[k], b[k]) for k in a if "running_mean" in k)


def test_recent_samples_are_the_last_to_finish_and_change_the_training(tmp_path):
    from aero_opt.cfd.store import SampleStore
    from surrogates.gcnn.training import load_training_samples, recent_indices

    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    train = load_training_samples(db)
    with SampleStore(db, readonly=True) as st:  # the last three training samples to finish (not the failed run)
        last = [k for k in st.finished_keys() if k in {s.key for s in train}][-3:]
    assert sorted(train[i].key for i in recent_indices(db, train, 3)) == sorted(last)
    assert recent_indices(db, train, 0) == []
    a = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0), tmp_path / "a", progress=False))["net"]
    b = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0, recent=3, recent_repeat=4), tmp_path / "b",
                                        progress=False))["net"]  # fmt: skip
    c = load_checkpoint(train_surrogate(_cfg(db, holdout=0.0, recent=3, recent_repeat=1), tmp_path / "c",
                                        progress=False))["net"]  # fmt: skip
    assert any(not torch.equal(a[k], b[k]) for k in a)
    assert all(torch.equal(a[k], c[k]) for k in a)  # repeat 1: the very same epochs as without


def test_shipped_default_config_reproduces_the_shipped_checkpoints_test_split():
    import torch

    from surrogates.gcnn.ensemble import load_train_config
    from surrogates.gcnn.training import load_training_samples, split_samples

    (cfg, *_) = load_train_config("surrogates/gcnn/configs/default.yaml").members
    ck = torch.load("surrogates/gcnn/weights/default.pt", map_location="cpu", weights_only=False)
    samples = load_training_samples(cfg.data, cfg.max_samples)
    _, test = split_samples(samples, cfg.holdout, split=cfg.split, version=cfg.split_version)
    assert sorted(s.key for s in test) == sorted(ck["data"]["holdout_keys"])


def test_families_the_initial_weights_saw_never_reach_the_test_split(tmp_path):
    import torch

    from surrogates.gcnn.training import family, split_for_training

    cond = "|alpha=0,mach=0.85"
    keys = [f"uiuc:a{i}{cond}" for i in range(80)] + [f"uiuc:a{i}@opt-{i}{cond}" for i in range(80)]
    cfg = SurrogateTrainConfig(holdout=0.25, validation=0.2)
    train, val, test, moved = split_for_training(_keyed(keys), cfg)
    assert moved == 0 and test and val
    t = sorted({family(s.key) for s in test})[:4]
    v = sorted({family(s.key) for s in val})[:2]
    base = tmp_path / "base.pt"  # trained on test family t0 and validation family v1, validated on t2 and v0
    torch.save({"config": {}, "data": {"train_keys": [f"{t[0]}{cond}", f"{v[1]}{cond}"],
                                       "validation_keys": [f"{t[2]}{cond}", f"{v[0]}{cond}"]}}, base)  # fmt: skip
    tuned = tmp_path / "tuned.pt"  # fine-tuned from base on test family t1
    torch.save({"config": {"ensemble": [{"init": str(base)}]}, "data": {"train_keys": [f"{t[1]}@x{cond}"]}}, tuned)
    train2, val2, test2, moved2 = split_for_training(_keyed(keys), dataclasses.replace(cfg, init=str(tuned)))
    test_fams, val_fams = {family(s.key) for s in test2}, {family(s.key) for s in val2}
    assert {t[0], t[1], t[2]}.isdisjoint(test_fams | val_fams) and t[3] in test_fams
    assert v[0] in val_fams and v[1] not in val_fams  # validated on by the weights: still validates; trained on: trains
    assert moved2 == 8  # each family holds a parent and one variant
    assert len(train2) == len(train) + 8 and len(train2) + len(val2) + len(test2) == len(keys)
