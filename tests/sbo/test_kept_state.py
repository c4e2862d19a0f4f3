"""benchmarks/sbo.py keeps an SBO loop's resume state beside its results and seeds a fresh loop folder from it."""

from __future__ import annotations

import importlib.util
import json
import sqlite3

import numpy as np

from tests.paths import ROOT


def _bench():
    spec = importlib.util.spec_from_file_location("bench_sbo", ROOT / "benchmarks" / "sbo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _loop_folder(out):
    (out / "initial" / "naca-0012").mkdir(parents=True)
    np.save(out / "initial" / "naca-0012" / "latent_initial.npy", np.arange(4.0))
    (out / "doe").mkdir()
    np.savez(out / "doe" / "naca-0012-bumps.npz", z=np.zeros((2, 4)))
    for k in (1, 2):
        (out / f"round-{k}" / "surrogate" / "member-0").mkdir(parents=True)
        np.savez(out / f"round-{k}" / "candidates.npz", z=np.full((2, 4), k))
        (out / f"round-{k}" / "surrogate" / "model.pt").write_bytes(b"round %d" % k)
        (out / f"round-{k}" / "surrogate" / "member-0" / "latest.pt").write_bytes(b"x" * 1000)
    (out / "dataset.fields").mkdir()
    np.savez(out / "dataset.fields" / "abc.npz", p=np.ones(3))
    with sqlite3.connect(out / "dataset.sqlite") as db:
        db.execute("create table t (a)")
        db.execute("insert into t values (7)")
    (out / "state.json").write_text(json.dumps({"done": ["copy-dataset", "initial", "train-1", "round-1", "train-2", "round-2"]}))


def test_state_is_kept_and_restored_into_an_empty_folder(tmp_path):
    bench = _bench()
    out, kept, fresh = tmp_path / "loop", tmp_path / "kept", tmp_path / "fresh"
    _loop_folder(out)
    bench.save_state(out, kept)
    names = sorted(str(p.relative_to(kept)) for p in kept.rglob("*") if p.is_file())
    assert names == ["dataset.fields/abc.npz", "dataset.sqlite", "doe/naca-0012-bumps.npz",
                     "initial/naca-0012/latent_initial.npy", "round-1/candidates.npz", "round-2/candidates.npz",
                     "round-2/surrogate/model.pt", "state.json"]  # fmt: skip
    # The last surrogate kept beside the state (what a study's checkpoint names) instead of inside it.
    bench.save_state(out, kept, tmp_path / "surrogate.pt")
    assert not (kept / "round-2" / "surrogate" / "model.pt").exists()
    assert (tmp_path / "surrogate.pt").read_bytes() == b"round 2"
    again = tmp_path / "again"
    assert bench.restore_state(kept, again, tmp_path / "base.sqlite", tmp_path / "surrogate.pt")
    assert (again / "round-2" / "surrogate" / "model.pt").read_bytes() == b"round 2"
    bench.save_state(out, kept)
    (tmp_path / "base.warmstart.npz").write_bytes(b"warm")
    assert bench.restore_state(kept, fresh, tmp_path / "base.sqlite")
    assert (fresh / "dataset.warmstart.npz").read_bytes() == b"warm"
    assert (fresh / "round-2" / "surrogate" / "model.pt").read_bytes() == b"round 2"
    with sqlite3.connect(fresh / "dataset.sqlite") as db:
        assert db.execute("select a from t").fetchall() == [(7,)]
    assert not bench.restore_state(kept, fresh, tmp_path / "base.sqlite")  # a folder with a state is left alone
