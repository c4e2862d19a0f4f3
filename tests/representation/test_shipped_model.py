"""The shipped auto-decoder: issue 3's acceptance run (encode the Clark Y, real checkMesh says Mesh OK)."""

import json

import numpy as np
import pytest

from aero_opt.checkpoint import load_checkpoint
from aero_opt.cli.main import main
from aero_opt.representation.registry import DEFAULT_MODEL
from aero_opt.mesh.checkmesh import run_checkmesh

pytestmark = pytest.mark.skipif(not DEFAULT_MODEL.exists(), reason="no shipped weights in this checkout")


def test_shipped_weights_come_with_their_config():

    ck = load_checkpoint(DEFAULT_MODEL, map_location="cpu")
    assert ck["template"] == "default" and ck["config"]["epochs"] == 20
    assert ck["codes"].shape == (1000, 256) and ck["code_surfaces"].shape[0] == 1000
    # The weights were trained from the shipped config (aero-opt train CONFIG reproduces them).
    import dataclasses
    from pathlib import Path

    from aero_opt.representation import TrainConfig

    shipped = Path(__file__).parents[2] / "aero_opt" / "representation" / "configs" / "default.yaml"
    want = dataclasses.asdict(TrainConfig.from_yaml(shipped))
    # Keys added since the weights were trained default to what that training did (uiuc 0, perturbed 0).
    have = {**dataclasses.asdict(TrainConfig()), **ck["config"]}
    assert {k: v for k, v in have.items() if k != "device"} == {k: v for k, v in want.items() if k != "device"}
    assert have["uiuc"] == 0 and have["perturbed"] == 0


@pytest.mark.slow
def test_encode_clarky_gives_a_checkmesh_ok_mesh(openfoam, tmp_path):
    out = tmp_path / "d"
    assert main(["encode", "uiuc:clarky", "--points", "100", "--out", str(out)]) == 0
    report = run_checkmesh(out)
    assert report.mesh_ok, report.text[-1500:]
    q = json.loads((out / "quality.json").read_text())
    assert q["E1"] == q["E2"] == q["E3"] == q["E4"] == 0
    # The decoded surface follows the Clark Y: every vertex within 5e-3 c of the targets' outline.
    from aero_opt.airfoils import load_airfoil, resample

    dense = resample(load_airfoil("uiuc:clarky"), 4001).coords
    surf = np.loadtxt(out / "surface.dat", skiprows=1)
    d = np.min(np.linalg.norm(surf[:, None] - dense[None], axis=2), axis=1)
    assert d.max() < 5e-3


def test_encode_of_a_million_point_cloud_stays_under_2_gb(tmp_path):
    """A scan-sized cloud is subsampled (said in one warning line) and encodes in bounded memory."""
    import subprocess
    import sys

    t = np.random.default_rng(1).uniform(0.0, 2 * np.pi, 1_000_000)
    np.savetxt(tmp_path / "scan.xyz", np.c_[0.5 + 0.5 * np.cos(t), 0.06 * np.sin(t)], fmt="%.7f")
    run = ("import resource, sys; from aero_opt.cli.main import main; rc = main(sys.argv[1:]); "
           "print('PEAK_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr); sys.exit(rc)")
    cmd = [sys.executable, "-c", run, "encode", str(tmp_path / "scan.xyz"), "--steps", "20", "--out", str(tmp_path / "enc")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    peak_gb = int(proc.stderr.rsplit("PEAK_KB", 1)[1].split()[0]) / 1024**2
    assert "1,000,000 points subsampled to 4,096" in proc.stderr
    assert (tmp_path / "enc" / "latent.npy").is_file()
    assert peak_gb < 2.0, f"peak resident memory {peak_gb:.2f} GB"


def test_the_farfield_does_not_change_a_decoded_vertex():
    """`coarse` (farfield 100 c) holds `coarse-r20` as its inner block: the shipped decoder gives the
    same vertices there, bit for bit, and leaves the outer block where the template has it."""
    import torch

    from aero_opt.representation import load_representation

    far = load_representation(None, template="coarse", device="cpu")
    near = load_representation(None, template="coarse-r20", device="cpu")
    z = far.codes[3]
    with torch.no_grad():
        for post in ("none", "exact"):
            a, b = far.decode(z, post=post), near.decode(z, post=post)
            n = len(b)
            assert torch.equal(a[:n], b)
            assert torch.equal(a[n:], torch.tensor(far.template.vertices[n:], dtype=a.dtype))
        assert torch.equal(far.surface(z), near.surface(z))


def test_shipped_models_resolve_by_name_and_other_names_are_one_clear_error(tmp_path):
    from aero_opt.errors import ConfigError
    from aero_opt.representation.registry import DEFAULT_MODEL, WEIGHTS, resolve_model, shipped_models

    assert "default" in shipped_models()
    assert resolve_model(None) == resolve_model("default") == DEFAULT_MODEL
    assert all(resolve_model(name) == WEIGHTS / f"{name}.pt" for name in shipped_models())
    own = tmp_path / "mine.pt"
    own.write_bytes(b"")
    assert resolve_model(str(own)) == own
    with pytest.raises(ConfigError, match=r"--model: wide: neither a shipped model \(broad, default, no-reg\) nor a file"):
        resolve_model("wide", "--model")
