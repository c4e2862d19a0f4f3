"""The trust-region SBO loop end to end on real (short) OpenFOAM runs, killed with SIGKILL mid-loop and resumed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from aero_opt.cfd.store import SampleStore
from aero_opt.errors import ConfigError
from aero_opt.samples.build import DatasetConfig, build_dataset
from aero_opt.sbo.loop import load_sbo, run_sbo

FAST = {"max_iter": 300, "min_iter": 100, "window": 100, "cd_tol": 0.5}
ROOT = Path(__file__).resolve().parents[2]


def _setup(tmp_path: Path) -> Path:
    db = tmp_path / "base.sqlite"
    build_dataset(DatasetConfig(specs=("naca:0012", "naca:2412", "naca:0015", "naca:4412", "naca:0009"),
                                controls=FAST, warm_start=False, points=80), db=db, progress=False)  # fmt: skip
    study = yaml.safe_load(open(ROOT / "studies/naca0012-bounding-latent.yaml"))
    study.pop("starts")
    study.update(optimizer={"algorithm": "adam", "max_iter": 30}, out=str(tmp_path / "unused"), verify="none")
    # design vectors: the latent code + 8 bump coefficients (the NACA-trained model: the quickest to load)
    study["representation"] = {"model": "default", "template": "coarse", "bumps": {"count": 4}}
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(study))
    (tmp_path / "gcnn.yaml").write_text(yaml.safe_dump({"data": "x", "hidden": 8, "blocks": 2, "layers_per_block": 2,
                                                         "epochs": 3, "batch_size": 4, "holdout": 0.0, "device": "cpu",
                                                         "threads": 1, "ensemble": [{}, {"seed": 1}]}))  # fmt: skip
    cfg = {"name": "t", "study": str(tmp_path / "study.yaml"), "dataset": str(db), "surrogate_config": str(tmp_path / "gcnn.yaml"),
           "out": str(tmp_path / "sbo"), "initial": ["naca:0012"], "rounds": 2, "workers": 1, "controls": FAST,
           "strategy": "trust_region", "warm_start": False, "doe_samples": 1, "doe_radius": 0.05,
           "trust_region": {"radius": 0.004, "candidates": 2, "explore": "extrapolate"}}  # fmt: skip
    (tmp_path / "sbo.yaml").write_text(yaml.safe_dump(cfg))
    return tmp_path / "sbo.yaml"


@pytest.mark.slow
@pytest.mark.usefixtures("openfoam")
def test_trust_region_loop_resumes_after_sigkill(tmp_path):
    path = _setup(tmp_path)
    out = tmp_path / "sbo"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "aero_opt.cli.main", "sbo", str(path)], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)  # fmt: skip
    state = out / "state.json"
    deadline = time.monotonic() + 900
    while time.monotonic() < deadline and proc.poll() is None:
        if state.is_file() and "round-1" in json.loads(state.read_text())["done"]:
            break
        time.sleep(0.2)
    assert proc.poll() is None, f"the loop ended before it could be killed: {proc.stderr.read()[-2000:]}"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = json.loads(state.read_text())["done"]
    assert "round-1" in done and "round-2" not in done
    first = (out / "round-1" / "candidates.npz").read_bytes()
    with np.load(out / "round-1" / "candidates.npz") as c:
        assert c["z"].shape == (2, 256 + 8)  # the candidates carry the surface modes
    with SampleStore(out / "dataset.sqlite", readonly=True) as s:
        round1 = {r.key for r in s.samples(status=None, source="sbo-round-1")}
    assert 1 <= len(round1) <= 2  # a candidate equal to a stored shape (e.g. the incumbent) is not run again

    text = run_sbo(load_sbo(path), progress=False)  # resumes: round 1 is not redone
    assert (out / "round-1" / "candidates.npz").read_bytes() == first
    with SampleStore(out / "dataset.sqlite", readonly=True) as s:
        assert {r.key for r in s.samples(status=None, source="sbo-round-1")} == round1
        assert len(s.samples(status=None, source="sbo-round-2")) <= 2  # none when both equal stored shapes
        assert len(s.samples(status=None, source="sbo-initial")) == 1
        doe = s.samples(status="converged", source="sbo-doe")
    first_cd = json.loads(state.read_text())["info"]["doe-incumbent"]["cd"]
    assert first_cd == min([json.loads(state.read_text())["info"]["initial"]["cd"], *[d.cd for d in doe]])
    rounds = json.loads((out / "rounds.json").read_text())
    assert [r["round"] for r in rounds["rows"]] == [1, 2]
    for r in rounds["rows"]:
        opt, second = r["candidates"]
        short = 0.02 * r["radius"] <= opt["displacement"] < 0.9 * r["radius"]  # explore: extrapolate continues it
        assert [opt["kind"], second["kind"]] == ["optimum", "extrapolated" if short else "bound 2"]
        if short:
            assert second["displacement"] == pytest.approx(r["radius"], rel=2e-3) or second["displacement"] > opt["displacement"]
        assert all(c["status"] == "converged" and c["cfd_cd"] > 0 for c in r["candidates"])
        assert all(c["displacement"] <= r["radius"] * (1 + 1e-3) for c in r["candidates"])  # inside the region
        assert r["incumbent_cd"] <= r["incumbent_cd_before"]
        accepted = min(r["candidates"], key=lambda c: c["cfd_cd"]) if r["moved"] else opt  # rho is the accepted step's
        assert r["rho_on"] == accepted["kind"]
        if r["moved"] and not r["predicted_incumbent_cd"] - accepted["predicted_cd"] > 0:
            assert r["next_radius"] == r["radius"]  # a gain the surrogate did not predict keeps the region
    assert rounds["incumbent"]["cd"] <= rounds["initial_cd"]
    assert "| 1 |" in text and "| 2 |" in text and (out / "rounds.png").stat().st_size > 0
    # round 2 fine-tuned round 1's networks
    from aero_opt.checkpoint import load_checkpoint

    ck = load_checkpoint(out / "round-2" / "surrogate" / "model.pt")
    assert all(m["config"]["init"] == str(out / "round-1" / "surrogate" / "model.pt") for m in ck["members"])
    assert [m["config"]["init_member"] for m in ck["members"]] == [0, 1]


def test_trust_region_config_errors(tmp_path):
    cfg = tmp_path / "gcnn.yaml"
    cfg.write_text(yaml.safe_dump({"data": "x", "hidden": 8}))
    base = {"name": "x", "study": str(ROOT / "studies/naca0012-bounding-latent.yaml"), "dataset": str(ROOT / "data/cfd-dataset.sqlite"),
            "surrogate_config": str(cfg), "out": "o", "initial": ["naca:0012"], "strategy": "trust_region"}  # fmt: skip
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "initial": ["naca:0012", "naca:2412"]}))
    with pytest.raises(ConfigError, match="strategy trust_region follows one incumbent"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "trust_region": {"radius": 0}}))
    with pytest.raises(ConfigError, match=r"s.yaml: trust_region: expected a positive number for radius \(got 0\)"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "strategy": "annealing"}))
    with pytest.raises(ConfigError, match="unknown strategy 'annealing'; choose one of: global, trust_region"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "strategy": "global", "trust_region": {}}))
    with pytest.raises(ConfigError, match="trust_region: only used with strategy: trust_region"):
        load_sbo(tmp_path / "s.yaml")
    assert load_sbo(ROOT / "studies/sbo-tr-naca0012-bounding.yaml").trust_region.candidates == 2


class _Shifted:
    """A design surface ``z (2,) -> (S, 2)``: NACA 0012 with every y moved by z[0] and scaled by 1 + z[1]."""

    latent_dim = 2

    def __init__(self):
        from aero_opt.airfoils.naca import naca
        from aero_opt.airfoils.sampling import resample

        self.base = torch.tensor(resample(naca("0012"), 81).coords[:-1], dtype=torch.float64)

    def start(self, z):
        z = torch.as_tensor(z)
        if z.shape[-1] != 2:
            raise ValueError(f"expected a design vector of 2 numbers (got {z.shape[-1]})")
        return z

    def __call__(self, z):
        z = torch.as_tensor(z).to(torch.float64)
        return torch.stack([self.base[:, 0], self.base[:, 1] * (1 + z[1]) + z[0]], dim=1)


def test_loop_start_is_projected_onto_the_studys_constraints(tmp_path):
    from types import SimpleNamespace

    from aero_opt.optimize.problem import ConstraintTerm
    from aero_opt.sbo.trust_loop import _start_code
    from constraints import build_constraint

    design, z0 = _Shifted(), torch.zeros(2)
    sym = [ConstraintTerm(build_constraint("symmetry"), weight=1e3)]
    f = tmp_path / "incumbent_z.npy"
    np.save(f, np.array([0.01, -0.5], dtype=np.float32))  # cambered by 0.01 c: |y+| - |y-| = 0.02 > tol 1e-3
    z = _start_code(SimpleNamespace(start=str(f), source="s.yaml"), design, sym, z0, 1e-4)
    assert z.shape == (2,) and abs(z[0]) < 1e-3 / 2 + 1e-4  # made symmetric within the tolerance...
    assert z[1] == pytest.approx(-0.5, abs=0.05)  # ...keeping most of its thinning, which symmetry does not touch
    cfg = SimpleNamespace(start=str(f), source="s.yaml")
    far = [ConstraintTerm(build_constraint("max_thickness", ratio=2.0), weight=1e3)]  # 200 steps of 5e-3 fall short
    with pytest.raises(ConfigError, match=r"s.yaml: start: .*incumbent_z.npy: the design violates the study's "
                                          r"constraints \(max_thickness\) and 200 penalty steps"):  # fmt: skip
        _start_code(cfg, design, far, z0, 1e-4)
    np.save(f, np.zeros(3, dtype=np.float32))
    with pytest.raises(ConfigError, match=r"s.yaml: start: .*incumbent_z.npy: expected a design vector of 2 numbers"):
        _start_code(cfg, design, sym, z0, 1e-4)


def test_loop_start_and_surrogate_init_are_checked(tmp_path):
    cfg = tmp_path / "gcnn.yaml"
    cfg.write_text(yaml.safe_dump({"data": "x", "hidden": 8}))
    base = {"name": "x", "study": str(ROOT / "studies/naca0012-bounding-latent.yaml"), "dataset": str(ROOT / "data/cfd-dataset.sqlite"),
            "surrogate_config": str(cfg), "out": "o", "initial": ["naca:0012"], "strategy": "trust_region"}  # fmt: skip
    np.save(tmp_path / "z.npy", np.zeros(256, dtype=np.float32))
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "start": str(tmp_path / "z.npy"), "surrogate_init": str(cfg)}))
    with pytest.raises(ConfigError, match=r"s.yaml: surrogate_init: expected an existing .pt file \(got '.*gcnn.yaml'\)"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "start": "nowhere.npy"}))
    with pytest.raises(ConfigError, match=r"start: expected an existing .npy file \(got 'nowhere.npy'\)"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "strategy": "global", "start": str(tmp_path / "z.npy")}))
    with pytest.raises(ConfigError, match="start: only used with strategy: trust_region"):
        load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "start": str(tmp_path / "z.npy")}))
    assert load_sbo(tmp_path / "s.yaml").start == str(tmp_path / "z.npy")
