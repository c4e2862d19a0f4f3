"""Network, auto-decoder interface, encoding and training on tiny settings."""

import numpy as np
import pytest
import torch

from aero_opt.airfoils import naca, resample
from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError, GeometryError
from aero_opt.representation import AutoDecoder, EncodeSettings, MeshRepresentation, TrainConfig, train
from aero_opt.representation.network import AutoDecoderNet

TINY = dict(template="tri-coarse", latent_dim=8, hidden=8, layers=4, n_train=10, n_test=2, n_points=100,
            epochs=1, batch_size=5, threads=1)  # fmt: skip


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("train")
    model = train(TrainConfig(**TINY), out, progress=False)
    return out, model


def test_training_writes_checkpoints_and_resumes(trained):
    out, model = trained
    assert model.exists() and (out / "latest.pt").exists() and (out / "config.yaml").exists()
    assert len((out / "history.jsonl").read_text().splitlines()) == 1
    with pytest.raises(ConfigError, match="another config"):
        train(TrainConfig(**{**TINY, "hidden": 16}), out, progress=False)


def test_snapshot_of_a_training_in_progress_is_the_finished_model(trained, tmp_path):
    from aero_opt.representation.training import snapshot

    out, model = trained
    path, epoch = snapshot(TrainConfig(**TINY), out, tmp_path / "snap.pt")
    assert epoch == 1
    done, snap = AutoDecoder.load(model, device="cpu"), AutoDecoder.load(path, device="cpu")
    z = torch.zeros(1, TINY["latent_dim"])
    with torch.no_grad():
        assert torch.equal(done.decode(z, post="none"), snap.decode(z, post="none"))
    assert load_checkpoint(path)["train_names"] == load_checkpoint(model)["train_names"]
    with pytest.raises(ConfigError, match="another config than the one given"):
        snapshot(TrainConfig(**{**TINY, "hidden": 16}), out, tmp_path / "x.pt")
    with pytest.raises(ConfigError, match="no training checkpoint"):
        snapshot(TrainConfig(**TINY), tmp_path / "empty", tmp_path / "x.pt")
    assert not (tmp_path / "x.pt").exists()


def test_resume_continues_epochs(tmp_path):
    cfg = TrainConfig(**TINY)
    train(cfg, tmp_path, progress=False)
    train(TrainConfig(**{**TINY, "epochs": 2}), tmp_path, progress=False)  # extends the same run
    lines = (tmp_path / "history.jsonl").read_text().splitlines()
    assert [eval(l.replace("true", "True").replace("false", "False"))["epoch"] for l in lines] == [1, 2]  # noqa: E741


def test_cosine_lr_factor_and_resume_with_schedule(tmp_path, monkeypatch):
    from aero_opt.representation.training import _lr_factor

    cfg = TrainConfig(**{**TINY, "lr_final_ratio": 0.1})
    assert _lr_factor(cfg, 0, 100) == pytest.approx(1.0) and _lr_factor(cfg, 99, 100) == pytest.approx(0.1)
    assert _lr_factor(cfg, 50, 101) == pytest.approx(0.55)
    assert _lr_factor(TrainConfig(**TINY), 99, 100) == 1.0
    # The schedule is a function of the step: an interrupted run resumes onto the same weights.
    a, b = _uninterrupted_and_resumed(TrainConfig(**{**TINY, "epochs": 2, "lr_final_ratio": 0.1}), tmp_path, monkeypatch)
    assert all(torch.equal(a["net"][k], b["net"][k]) for k in a["net"])


def _uninterrupted_and_resumed(cfg: TrainConfig, tmp_path, monkeypatch) -> tuple[dict, dict]:
    """The model of ``cfg`` trained straight through (``tmp_path/a``) and that of a run stopped after its
    first ``latest.pt`` and resumed (``tmp_path/b``)."""
    import aero_opt.representation.training as training

    train(cfg, tmp_path / "a", progress=False)
    real_save = training._save

    def save_then_stop(path, obj):
        real_save(path, obj)
        if path.name == "latest.pt":
            raise KeyboardInterrupt

    monkeypatch.setattr(training, "_save", save_then_stop)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "b", progress=False)
    monkeypatch.setattr(training, "_save", real_save)
    train(cfg, tmp_path / "b", progress=False)
    return load_checkpoint(tmp_path / "a" / "model.pt"), load_checkpoint(tmp_path / "b" / "model.pt")


@pytest.mark.parametrize("name", ["adam", "sparse_adam"])
def test_code_optimizers_move_the_batch_codes_and_only_sparse_adam_leaves_the_others(name):
    """A step on batch B after a step on batch A: under ``sparse_adam`` only B's codes move; under the
    paper's dense ``adam`` A's codes move too (on their momentum, without a gradient)."""
    from aero_opt.representation.training import make_optimizers

    cfg = TrainConfig(**{**TINY, "code_optimizer": name, "lr_codes": 0.1})
    torch.manual_seed(0)
    net = torch.nn.Linear(cfg.latent_dim, 2)
    codes = torch.nn.Embedding(10, cfg.latent_dim, sparse=name == "sparse_adam")
    optimizers = make_optimizers(cfg, net, codes)
    for batch in ([0, 1, 2, 3, 4], [5, 6, 7, 8, 9]):
        before = codes.weight.detach().clone()
        loss = net(codes(torch.tensor(batch))).pow(2).sum()
        for o in optimizers:
            o.zero_grad()
        loss.backward()
        for o in optimizers:
            o.step()
    moved = (codes.weight.detach() - before).abs().amax(1) > 0
    assert moved[5:].all()  # the batch's codes
    assert bool(moved[:5].any()) == (name == "adam")  # the previous batch's
    assert (codes.weight.detach() - before)[5:].abs().max() <= cfg.lr_codes * 1.001 or name == "adam"


def test_sparse_adam_training_resumes_onto_the_same_weights(tmp_path, monkeypatch):
    two = TrainConfig(**{**TINY, "epochs": 2, "code_optimizer": "sparse_adam", "lr_codes": 0.05, "lr_final_ratio": 0.1})
    a, b = _uninterrupted_and_resumed(two, tmp_path, monkeypatch)
    assert torch.equal(a["codes"], b["codes"]) and all(torch.equal(a["net"][k], b["net"][k]) for k in a["net"])
    with pytest.raises(ConfigError, match="unknown code_optimizer 'sgd'; expected one of adam, sparse_adam"):
        TrainConfig.from_dict({"code_optimizer": "sgd"}, "t.yaml")


def test_encode_lr_schedule_reaches_a_lower_loss(trained):
    _, path = trained
    model = AutoDecoder.load(path, device="cpu")
    pts = resample(naca("2412", 201), 101).coords[:-1]
    const = model.encode(pts, EncodeSettings(steps=60, lr=0.05, post="none"))
    decayed = model.encode(pts, EncodeSettings(steps=60, lr=0.05, lr_final=1e-3, post="none"))
    assert np.isfinite(decayed.loss) and decayed.loss <= const.loss * 1.05


def test_config_validation(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("epochs: 20\nlearning_rate: 0.1\n")
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['learning_rate'\]"):
        TrainConfig.from_yaml(p)
    p.write_text("epochs: -3\n")
    with pytest.raises(ConfigError, match="positive integer for epochs"):
        TrainConfig.from_yaml(p)
    from pathlib import Path

    shipped = Path(__file__).parents[2] / "aero_opt" / "representation" / "configs" / "default.yaml"
    assert TrainConfig.from_yaml(shipped).template == "default"


def test_network_masks_frozen_vertices(templates):
    mesh = templates["coarse"]
    net = AutoDecoderNet(8, 8, 4)
    torch.nn.init.normal_(net.out.weight)
    ad = AutoDecoder(mesh, net)
    assert isinstance(ad, MeshRepresentation)
    v = ad.decode(torch.randn(3, 8))
    assert v.shape == (3, mesh.n_vertices, 2)
    fixed = ~torch.tensor(mesh.movable)
    assert torch.allclose(v[:, fixed], torch.tensor(mesh.vertices, dtype=torch.float32)[fixed])
    # The surface subgraph gives exactly the full-graph surface.
    z = torch.randn(2, 8)
    full = ad.decode(z)[:, torch.as_tensor(mesh.surface)]
    assert torch.allclose(ad.surface(z), full, atol=1e-5)
    assert torch.allclose(MeshRepresentation.surface(ad, z), full)  # the interface's path, from decode


@pytest.mark.parametrize("options", [{"z_every_layer": True}, {"fourier": 3}, {"z_every_layer": True, "fourier": 3}])
def test_network_options_keep_the_mask_the_subgraph_and_the_checkpoint(templates, options, tmp_path):
    from aero_opt.representation.network import fourier_features

    x = torch.tensor([[0.25, -0.5]])
    f = fourier_features(x, 2)  # x, then sin(pi x), sin(2 pi x) per coordinate, then the cosines
    expect = [0.25, -0.5, np.sin(np.pi / 4), np.sin(np.pi / 2), np.sin(-np.pi / 2), np.sin(-np.pi),
              np.cos(np.pi / 4), np.cos(np.pi / 2), np.cos(-np.pi / 2), np.cos(-np.pi)]  # fmt: skip
    assert torch.allclose(f[0], torch.tensor(expect, dtype=torch.float32), atol=1e-6)
    mesh = templates["coarse"]
    torch.manual_seed(0)
    net = AutoDecoderNet(8, 8, 4, **options)
    torch.nn.init.normal_(net.out.weight)
    ad = AutoDecoder(mesh, net)
    z = torch.randn(2, 8)
    v = ad.decode(z)
    fixed = ~torch.tensor(mesh.movable)
    assert torch.allclose(v[:, fixed], torch.tensor(mesh.vertices, dtype=torch.float32)[fixed])
    assert torch.allclose(ad.surface(z), v[:, torch.as_tensor(mesh.surface)], atol=1e-5)
    cfg = TrainConfig(**{**TINY, **options, "epochs": 1})
    path = train(cfg, tmp_path, progress=False)
    assert {k: v for k, v in load_checkpoint(path)["arch"].items() if k in options} == options
    loaded = AutoDecoder.load(path, device="cpu")
    assert loaded.net.z_every_layer == options.get("z_every_layer", False) and loaded.net.fourier == options.get("fourier", 0)


def test_decode_gradient_matches_finite_differences(templates):
    torch.manual_seed(0)
    net = AutoDecoderNet(4, 8, 4).double()
    torch.nn.init.normal_(net.out.weight, std=0.1)
    ad = AutoDecoder(templates["tri-coarse"], net.float())
    ad.net.double()
    ad._surf.coords = ad._surf.coords.double()
    ad._surf.adj = ad._surf.adj.double()
    z = torch.randn(4, dtype=torch.float64, requires_grad=True)
    f = lambda zz: ad.surface(zz).pow(2).sum()  # noqa: E731
    (g,) = torch.autograd.grad(f(z), z)
    h = 1e-6
    for d in range(4):
        e = torch.zeros(4, dtype=torch.float64)
        e[d] = h
        fd = (f(z + e) - f(z - e)).item() / (2 * h)
        assert g[d].item() == pytest.approx(fd, rel=1e-5, abs=1e-9)


def test_encode_on_trained_model_and_other_template(trained, templates):
    _, model = trained
    ad = AutoDecoder.load(model, device="cpu")
    pts = resample(naca("2412", 201), 100).coords[:-1]
    enc = ad.encode(pts, EncodeSettings(steps=15, init="nearest", post="exact"))
    assert enc.z.shape == (8,) and enc.mesh.n_vertices == ad.template.n_vertices
    assert np.array_equal(enc.mesh.cell_vertices, ad.template.cell_vertices)
    other = AutoDecoder.load(model, template="hybrid", device="cpu")  # paper Eq. 19
    enc2 = other.encode(pts, EncodeSettings(steps=5, post="none"))
    assert enc2.mesh.n_vertices == templates["hybrid"].n_vertices
    with pytest.raises(GeometryError, match="at least 10"):
        ad.encode(pts[:5])
    bad = pts.copy()
    bad[3, 0] = np.nan
    with pytest.raises(GeometryError, match="NaN"):
        ad.encode(bad)
    with pytest.raises(GeometryError, match="unit-chord"):
        ad.encode(pts * 10)


def test_load_rejects_bad_files(tmp_path):
    (tmp_path / "m.pt").write_bytes(b"garbage")
    with pytest.raises(ConfigError, match="m.pt"):
        AutoDecoder.load(tmp_path / "m.pt")
    with pytest.raises(ConfigError, match="no such checkpoint"):
        AutoDecoder.load(tmp_path / "none.pt")


def test_explore_plots(trained, tmp_path):
    from aero_opt.cli.main import main

    _, model = trained
    assert main(["explore", "--model", str(model), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "interpolation.png").stat().st_size > 0
    assert (tmp_path / "principal_directions.png").stat().st_size > 0
    assert main(["explore", "--model", str(model), "--first", "99", "--out", str(tmp_path)]) == 2


def test_encode_cli_writes_all_files(trained, tmp_path):
    import json

    from aero_opt.cli.main import main

    _, model = trained
    out = tmp_path / "enc"
    assert main(["encode", "naca:2412", "--points", "50", "--model", str(model), "--steps", "10", "--post", "exact",
                 "--out", str(out)]) == 0  # fmt: skip
    for name in ("mesh.npz", "mesh.vtu", "mesh.su2", "mesh.msh", "surface.dat", "latent.npy", "quality.json",
                 "mesh.png", "constant/polyMesh/faces"):  # fmt: skip
        assert (out / name).exists(), name
    assert np.load(out / "latent.npy").shape == (8,)
    assert set(json.loads((out / "quality.json").read_text())) >= {"E1", "Q4"}
    assert main(["encode", "naca:2412", "--model", str(tmp_path / "none.pt"), "--out", str(out)]) == 2


def test_broad_training_set_holds_uiuc_and_perturbed_shapes_but_no_test_airfoil(tmp_path):
    from aero_opt.airfoils.dataset import UIUC_TEST_AIRFOILS

    model = train(TrainConfig(**{**TINY, "uiuc": 6, "perturbed": 8}), tmp_path, progress=False)
    ck = load_checkpoint(model)
    names = ck["train_names"]
    assert len(names) == 10 + 6 + 8 and ck["codes"].shape == (24, 8)
    assert sum(n.startswith("uiuc:") and "~" not in n for n in names) == 6
    assert sum("~v" in n for n in names) == 8 and sum(n.startswith("naca:0012~") for n in names) == 2
    assert not {n.split("~")[0].removeprefix("uiuc:") for n in names} & set(UIUC_TEST_AIRFOILS)
    with pytest.raises(ConfigError, match="uiuc"):
        TrainConfig.from_dict({"uiuc": -3})


def test_random_variants_are_smooth_valid_outlines():
    import numpy as np

    from aero_opt.airfoils.naca import naca
    from aero_opt.airfoils.perturb import random_variant, scaled_thickness

    f = naca("0012", n_points=401)
    rng = np.random.default_rng(0)
    for _ in range(40):
        v = random_variant(f, rng)
        assert v.coords.shape == f.coords.shape and np.all(np.isfinite(v.coords))
        np.testing.assert_allclose(v.coords[:, 0], f.coords[:, 0])  # ordinates move, stations stay
        assert np.max(np.abs(v.coords[:, 1] - f.coords[:, 1])) < 0.05
    t = scaled_thickness(f, 1.25)
    assert np.max(t.coords[:, 1]) == pytest.approx(1.25 * np.max(f.coords[:, 1]), rel=1e-3)


def test_nearest_code_screen_picks_the_exhaustive_argmin():
    """The vertex-only screen keeps the code that the exact distance loss (Eq. 5) ranks first."""
    from aero_opt.representation.autodecoder import NEAREST_SHORTLIST
    from aero_opt.representation.losses import distance_loss

    gen = torch.Generator().manual_seed(0)
    base = torch.as_tensor(resample(naca("0012", 201), 121).coords[:-1], dtype=torch.float32)  # (120, 2)
    # 400 "training surfaces": NACA 0012 thickened/cambered by random smooth modes
    x = base[:, 0]
    modes = torch.stack([torch.sin(torch.pi * k * x) * x * (1 - x) for k in (1, 2, 3)], -1)  # (120, 3)
    amp = 0.1 * torch.randn(400, 3, generator=gen)
    surfaces = base.expand(400, -1, -1).clone()
    surfaces[..., 1] += amp @ modes.T
    assert len(surfaces) > NEAREST_SHORTLIST
    for k in range(5):
        targets = surfaces[37 * k + 3][torch.randperm(120, generator=gen)[:90]] + 1e-3 * torch.randn(90, 2, generator=gen)
        targets = targets[None]
        exact = distance_loss(surfaces, targets.expand(400, -1, -1))
        assert AutoDecoder.nearest_code_index(surfaces, targets) == int(torch.argmin(exact))


def test_validation_airfoils_are_left_out_of_the_broad_set_and_never_test_airfoils(monkeypatch):
    from aero_opt.airfoils import uiuc as uiuc_db
    from aero_opt.airfoils.dataset import UIUC_TEST_AIRFOILS, broad_set, uiuc_validation_airfoils

    val = uiuc_validation_airfoils(40)
    assert len(set(val)) == 40 and not set(val) & set(UIUC_TEST_AIRFOILS)
    assert uiuc_validation_airfoils(10) == val[:10]  # a smaller hold-out is the start of a larger one
    # A small database (10 test airfoils, 20 others, 5 of them drawn for validation) keeps the broad set quick.
    small = sorted(UIUC_TEST_AIRFOILS[:10] + tuple(sorted(set(uiuc_db.names()) - set(UIUC_TEST_AIRFOILS))[:20]))
    monkeypatch.setattr(uiuc_db, "names", lambda: small)
    held = uiuc_validation_airfoils(5)
    names = {n.removeprefix("uiuc:") for n in broad_set([], uiuc=-1, perturbed=0, n_points=50, validation=5).names}
    assert len(held) == 5 and names == set(small) - set(UIUC_TEST_AIRFOILS) - set(held)
    assert TrainConfig.from_dict({"uiuc_validation": 0}).uiuc_validation == 0
