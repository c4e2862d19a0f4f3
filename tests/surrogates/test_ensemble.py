"""Ensembles of pressure networks: config parsing, member-by-member training, the mean prediction."""

from __future__ import annotations

import dataclasses

import pytest
import torch
import yaml

from aero_opt.checkpoint import load_checkpoint
from aero_opt.cli.main import main
from aero_opt.errors import ConfigError
from aero_opt.surrogate.base import FlowConditions
from surrogates.gcnn.ensemble import EnsembleTrainConfig, MemberMean, assemble, load_train_config, train, with_changes
from surrogates.gcnn.surrogate import GCNNSurrogate
from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate
from tests.surrogates.helpers import ellipse_loop, synthetic_store

SHARED = {"hidden": 8, "blocks": 2, "layers_per_block": 2, "epochs": 3, "batch_size": 4, "holdout": 0.25,
          "device": "cpu", "threads": 1, "checkpoint_every": 2}  # fmt: skip


def _write(tmp_path, db, **extra):
    path = tmp_path / "ens.yaml"
    path.write_text(yaml.safe_dump({"data": str(db), **SHARED, **extra}))
    return path


def test_config_members_override_the_shared_settings(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    cfg = load_train_config(_write(tmp_path, db, ensemble=[{}, {"curvature": True, "seed": 3}, None]))
    assert isinstance(cfg, EnsembleTrainConfig) and len(cfg.members) == 3
    a, b, c = cfg.members
    assert a == c and not a.curvature and b.curvature and b.seed == 3 and b.hidden == a.hidden == 8
    assert isinstance(load_train_config(_write(tmp_path, db)), SurrogateTrainConfig)
    assert all(m.epochs == 7 and m.data == "x.sqlite" for m in with_changes(cfg, epochs=7, data="x.sqlite").members)


@pytest.mark.parametrize(("ensemble", "match"), [
    ([], "non-empty list"), ("curv", "non-empty list"), ([{}, 3], r"ensemble\[1\]: expected a mapping"),
    ([{"max_samples": 10}], r"\['max_samples'\] must be shared"), ([{"hiden": 4}], r"ensemble\[0\]: unknown key"),
])  # fmt: skip
def test_config_errors_name_the_entry(tmp_path, ensemble, match):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    with pytest.raises(ConfigError, match=match):
        load_train_config(_write(tmp_path, db, ensemble=ensemble))


def test_members_train_one_by_one_and_the_surrogate_predicts_their_mean(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    cfg = load_train_config(_write(tmp_path, db, ensemble=[{}, {"curvature": True}]))
    out = tmp_path / "ens"
    assert train(cfg, out, progress=False, member=1) is None and not (out / "model.pt").exists()
    model = train(cfg, out, progress=False, member=0)
    assert model == out / "model.pt"
    # a member trained alone is the same network as that member of the ensemble
    alone = train_surrogate(cfg.members[1], tmp_path / "alone", progress=False)
    ens = GCNNSurrogate(model, device="cpu")
    parts = [GCNNSurrogate(out / f"member-{i}" / "model.pt", device="cpu") for i in range(2)]
    assert isinstance(ens.net, MemberMean) and ens.network == "ensemble of 2 (gcnn, gcnn)"
    s = torch.tensor(ellipse_loop(64, 0.11, 0.02), dtype=torch.float32, requires_grad=True)
    cond = FlowConditions(mach=0.85, alpha=0.0)
    pred = ens.predict(s, cond)
    preds = [p.predict(s, cond) for p in parts]
    torch.testing.assert_close(pred.cp, 0.5 * (preds[0].cp + preds[1].cp))
    torch.testing.assert_close(pred.cd, 0.5 * (preds[0].cd + preds[1].cd))
    torch.testing.assert_close(GCNNSurrogate(alone, device="cpu").predict(s, cond).cd, preds[1].cd)
    (g,) = torch.autograd.grad(pred.cd.sum(), s)
    assert g.shape == s.shape and torch.isfinite(g).all() and g.abs().sum() > 0
    ck = load_checkpoint(model)
    assert ck["data"] == load_checkpoint(out / "member-0" / "model.pt")["data"]
    assert [m["config"]["curvature"] for m in ck["members"]] == [False, True]


def test_assemble_rejects_members_trained_on_other_samples(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    base = SurrogateTrainConfig.from_dict({"data": str(db), **SHARED})
    a = train_surrogate(base, tmp_path / "a", progress=False)
    b = train_surrogate(dataclasses.replace(base, max_samples=8), tmp_path / "b", progress=False)
    with pytest.raises(ConfigError, match="trained on other samples"):
        assemble([a, b], tmp_path / "ens.pt")
    assert not (tmp_path / "ens.pt").exists()


def test_cli_member_option(tmp_path, capsys):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    ens = _write(tmp_path, db, ensemble=[{}, {"seed": 1}])
    assert main(["train-surrogate", str(ens), "--out", str(tmp_path / "o"), "--member", "2"]) == 2
    assert "members 0-1" in capsys.readouterr().err
    assert main(["train-surrogate", str(ens), "--out", str(tmp_path / "o"), "--jobs", "0"]) == 2
    assert "--jobs 0" in capsys.readouterr().err and not (tmp_path / "o").exists()
    single = tmp_path / "single.yaml"
    single.write_text(yaml.safe_dump({"data": str(db), **SHARED}))
    assert main(["train-surrogate", str(single), "--out", str(tmp_path / "s"), "--member", "0"]) == 2
    assert main(["train-surrogate", str(ens), "--out", str(tmp_path / "o"), "--member", "0"]) == 0
    assert "member 0 done" in capsys.readouterr().out
    assert main(["train-surrogate", str(ens), "--out", str(tmp_path / "o"), "--epochs", "3"]) == 0
    assert (tmp_path / "o" / "model.pt").is_file()


def test_members_trained_in_parallel_processes_equal_the_sequential_ones(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    cfg = load_train_config(_write(tmp_path, db, ensemble=[{}, {"seed": 1}]))
    seq = load_checkpoint(train(cfg, tmp_path / "seq", progress=False))
    par = load_checkpoint(train(cfg, tmp_path / "par", progress=False, jobs=2))
    for a, b in zip(seq["members"], par["members"]):
        assert all(torch.equal(a["net"][k], b["net"][k]) for k in a["net"])
    assert not all(torch.equal(x, y) for x, y in zip(seq["members"][0]["net"].values(), seq["members"][1]["net"].values()))
    with pytest.raises(ConfigError, match="--jobs 0"):
        train(cfg, tmp_path / "bad", progress=False, jobs=0)


def test_fine_tuning_starts_each_member_from_its_own_weights(tmp_path):
    """``init``: a fine-tuned ensemble's member i starts from member i; 0 epochs of change keep it equal."""
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    first = train(load_train_config(_write(tmp_path, db, ensemble=[{}, {"seed": 1}])), tmp_path / "a", progress=False)
    tuned = train(load_train_config(_write(tmp_path, db, init=str(first), lr=1e-12, lr_final=0.0, ensemble=[{}, {"seed": 1}])),
                  tmp_path / "b", progress=False)  # fmt: skip
    a, b = load_checkpoint(first), load_checkpoint(tuned)
    assert [m["config"]["init_member"] for m in b["members"]] == [0, 1]
    for ma, mb in zip(a["members"], b["members"]):  # a learning rate of 1e-12: the start is the result
        for k, v in ma["net"].items():
            if v.is_floating_point() and "running" not in k:
                torch.testing.assert_close(mb["net"][k], v, rtol=0, atol=1e-6)
    s = torch.tensor(ellipse_loop(64, 0.11, 0.02), dtype=torch.float32)
    cond = FlowConditions(mach=0.85, alpha=0.0)
    members = GCNNSurrogate(tuned, device="cpu").predict_members(s, cond)
    assert len(members) == 2 and not torch.equal(members[0].cd, members[1].cd)
    torch.testing.assert_close(0.5 * (members[0].cd + members[1].cd), GCNNSurrogate(tuned, device="cpu").predict(s, cond).cd)


def test_fine_tuning_from_another_architecture_is_an_error(tmp_path):
    db = synthetic_store(tmp_path / "d.sqlite", n=12)
    first = train_surrogate(load_train_config(_write(tmp_path, db)), tmp_path / "a", progress=False)
    with pytest.raises(ConfigError, match=r"init: a gcnn with .*'hidden': 8.* but the config builds a gcnn with .*'hidden': 16"):
        train_surrogate(load_train_config(_write(tmp_path, db, init=str(first), hidden=16)), tmp_path / "b", progress=False)
    with pytest.raises(ConfigError, match=r"init: 'nope.pt': no such surrogate checkpoint"):
        load_train_config(_write(tmp_path, db, init="nope.pt"))
