"""Checkpoints load as plain data only: a file carrying a pickled callable is refused before it runs."""

import os

import numpy as np
import pytest
import torch

from aero_opt.checkpoint import load_checkpoint
from aero_opt.cli.main import main
from aero_opt.errors import CheckpointError
from aero_opt.optimize.result import OptimizationResult, OptimizationStatus


class _Payload:
    """Unpickling this calls ``os.system``: what a crafted checkpoint would do."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _crafted(tmp_path):
    marker = tmp_path / "pwned"
    path = tmp_path / "crafted.pt"
    torch.save({"net": {"w": torch.zeros(2)}, "x": _Payload(marker)}, path)
    return path, marker


def test_pickled_callable_is_refused_and_never_runs(tmp_path):
    path, marker = _crafted(tmp_path)
    with pytest.raises(CheckpointError, match=r"crafted\.pt: refused to load: it holds objects other than"):
        load_checkpoint(path)
    assert not marker.exists()


def test_cli_refuses_a_crafted_surrogate_checkpoint_with_one_line(tmp_path, capsys):
    path, marker = _crafted(tmp_path)
    rc = main(["predict", "naca:0012", "--checkpoint", str(path), "--out", str(tmp_path / "p")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "refused to load" in err[0]
    assert not marker.exists()


def test_truncated_and_missing_files(tmp_path):
    good = tmp_path / "good.pt"
    torch.save({"a": torch.ones(3)}, good)
    bad = tmp_path / "bad.pt"
    bad.write_bytes(good.read_bytes()[:40])
    with pytest.raises(CheckpointError, match="not a readable torch checkpoint"):
        load_checkpoint(bad)
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        load_checkpoint(tmp_path / "none.pt")


def test_what_the_project_saves_round_trips(tmp_path):
    r = OptimizationResult(OptimizationStatus.CONVERGED, "adam", 3, np.zeros(4, np.float32), 0.1, 0.1, 0.0,
                           {"c": {"holds": True, "max_value": np.float64(-1e-3)}}, snapshots={0: np.zeros((5, 2))})
    opt = torch.optim.Adam([torch.zeros(3, requires_grad=True)])
    torch.save({"r": r, "optim": opt.state_dict(), "rng": torch.get_rng_state()}, tmp_path / "s.pt")
    back = load_checkpoint(tmp_path / "s.pt")
    assert back["r"].status is OptimizationStatus.CONVERGED and back["r"].constraints["c"]["holds"]
    assert np.array_equal(back["r"].snapshots[0], np.zeros((5, 2)))
