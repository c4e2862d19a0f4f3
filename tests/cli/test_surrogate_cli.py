"""The surrogate commands: train-surrogate, predict, surrogate-report; errors exit 2 with one line."""

from __future__ import annotations

import json

import pytest
import yaml

from aero_opt.cli.main import main
from tests.paths import ROOT
from tests.surrogates.helpers import synthetic_store


def test_train_surrogate_predict_and_report(tmp_path, capsys):
    db = synthetic_store(tmp_path / "d.sqlite", n=10)
    cfg = tmp_path / "g.yaml"
    cfg.write_text(yaml.safe_dump({"data": str(db), "hidden": 8, "blocks": 2, "layers_per_block": 2, "epochs": 4,
                                   "batch_size": 4, "holdout": 0.3, "device": "cpu", "threads": 1}))  # fmt: skip
    assert main(["train-surrogate", str(cfg), "--out", str(tmp_path / "g")]) == 0
    assert main(["train-surrogate", str(cfg), "--out", str(tmp_path / "m"), "--network", "mlp"]) == 0
    model = tmp_path / "g" / "model.pt"
    assert model.is_file() and (tmp_path / "g" / "history.jsonl").read_text().count("\n") == 4
    capsys.readouterr()
    out = tmp_path / "pred"
    assert main(["predict", "naca:2412", "--surrogate", "gcnn", "--checkpoint", str(model), "--points", "60",
                 "--device", "cpu", "--out", str(out)]) == 0  # fmt: skip
    res = json.loads((out / "result.json").read_text())
    assert len(res["cp"]) == len(res["surface"]) == 160 and "Cd =" in capsys.readouterr().out
    assert (out / "cp.png").is_file()
    assert main(["predict", "naca:2412", "--surrogate", "neuralfoil", "--reynolds", "1e6", "--mach", "0", "--points", "60",
                 "--out", str(tmp_path / "nf")]) == 0  # fmt: skip
    assert main(["surrogate-report", str(model), str(tmp_path / "m" / "model.pt"), "--data", str(db),
                 "--out", str(tmp_path / "rep")]) == 0  # fmt: skip
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "floor" in text and "| gcnn |" in text.replace("| g | gcnn |", "| gcnn |")
    assert "nearest training shape" in text
    report = json.loads((tmp_path / "rep" / "report.json").read_text())
    bins = report["error_by_distance"]
    assert bins and sum(b["n"] for b in bins) == report["n_samples"]
    assert "| CFD Cd | n |" in text and sum(b["n"] for b in report["error_by_drag"]) == report["n_samples"]
    # the chord regions and the integration floor add up to the mean Cd error of the first model
    gcnn = report["models"][0]["metrics"]
    regions = report["error_by_region"]
    assert [r["region"] for r in regions] == ["0.0-0.1", "0.1-0.5", "0.5-0.9", "0.9-1.0", "floor"]
    assert "| total |" in text and sum(r["bias"] for r in regions) == pytest.approx(gcnn["cd_bias_counts"], abs=0.01)
    for name in ("cd_parity.png", "cp_best.png", "cp_median.png", "cp_worst.png"):
        assert (tmp_path / "rep" / name).is_file()

    # a model that trained on the first model's held-out samples cannot be compared on them
    cfg.write_text(yaml.safe_dump({**yaml.safe_load(cfg.read_text()), "holdout": 0.0}))
    assert main(["train-surrogate", str(cfg), "--out", str(tmp_path / "all")]) == 0
    capsys.readouterr()
    assert main(["surrogate-report", str(model), str(tmp_path / "all" / "model.pt"), "--data", str(db),
                 "--out", str(tmp_path / "rep2")]) == 2  # fmt: skip
    assert "of the held-out samples" in capsys.readouterr().err and not (tmp_path / "rep2").exists()


@pytest.mark.parametrize("argv,message", [
    (["predict", "naca:2412", "--surrogate", "gcn", "--out", "x"], "invalid choice"),
    (["predict", "naca:2412", "--surrogate", "gcnn", "--checkpoint", "missing.pt", "--out", "x"], "no such surrogate checkpoint"),
    (["predict", "naca:2412", "--surrogate", "neuralfoil", "--out", "x"], "Reynolds"),
    (["train-surrogate", "missing.yaml", "--out", "x"], "missing.yaml: no such config file"),
    (["cfd-dataset", "missing.yaml"], "missing.yaml: no such config file"),
])  # fmt: skip
def test_errors_exit_2_in_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err


def test_warm_start_only_needs_an_euler_config_with_warm_start(tmp_path, capsys):
    cfg = yaml.safe_load((ROOT / "aero_opt/samples/configs/default.yaml").read_text())
    cfg.update(warm_start=False, db=str(tmp_path / "d.sqlite"))
    path = tmp_path / "no-warm.yaml"
    path.write_text(yaml.safe_dump(cfg))
    assert main(["cfd-dataset", str(path), "--warm-start-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--warm-start-only needs an Euler config with warm_start: true" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "d.warmstart.npz").exists() and not (tmp_path / "d.sqlite").exists()


def test_report_scores_held_out_limit_cycles_of_a_model_trained_on_them(tmp_path):
    import dataclasses

    from aero_opt.cfd.store import SampleStore
    from surrogates.gcnn.report import accuracy_report
    from surrogates.gcnn.training import SurrogateTrainConfig, train_surrogate

    db = synthetic_store(tmp_path / "d.sqlite", n=16)
    with SampleStore(db) as store:  # a quarter of the runs ended in a limit cycle
        for s in store.samples()[::4]:
            store.put(dataclasses.replace(s, status="oscillating"))
    cfg = SurrogateTrainConfig(data=str(db), hidden=8, blocks=2, layers_per_block=2, epochs=2, batch_size=4,
                               holdout=0.4, split="key", oscillating=True, device="cpu")  # fmt: skip
    model = train_surrogate(cfg, tmp_path / "g", progress=False)
    import torch

    held = torch.load(model, weights_only=False)["data"]["holdout_keys"]
    with SampleStore(db, readonly=True) as store:
        n_osc = sum(s.status == "oscillating" for s in store.samples(status=None) if s.key in held)
    assert n_osc, "the draw should hold out some limit cycle"
    text = accuracy_report([model], db, tmp_path / "rep").read_text()
    assert f"{len(held)} held-out settled ({len(held) - n_osc} converged, {n_osc} limit cycles at their mean Cd)" in text
