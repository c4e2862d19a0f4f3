"""A verified batch study is a pipeline: the next airfoil is optimised while the CFD runs of the last one
go on, and an interrupted batch resumes without optimising a finished stage again. The CFD runs are
stand-ins (the real solver is covered in test_studies.py), so the test checks the scheduling only."""

from __future__ import annotations

import dataclasses
import json
import threading

import numpy as np
import pytest

from aero_opt.cfd.result import CFDResult, CFDStatus
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write_text
from aero_opt.study.schema import parse_study
from tests.study.test_studies import _study
from tests.surrogates.helpers import tiny_gcnn

pytestmark = pytest.mark.slow  # two real encodings


@pytest.fixture(scope="module")
def gcnn_checkpoint(tmp_path_factory):
    return tiny_gcnn(tmp_path_factory.mktemp("gcnn"))


def test_batch_pipelines_cfd_and_resumes_after_a_crash(tmp_path, gcnn_checkpoint, monkeypatch):
    import aero_opt.openfoam_env
    import aero_opt.optimize
    from aero_opt.study import optimise, runner, verify

    monkeypatch.setattr(aero_opt.openfoam_env, "openfoam_available", lambda: True)
    raw = _study(tmp_path, gcnn_checkpoint, initial=["naca:0012", "naca:2412"], constraints=[],
                 verify={"solver": "openfoam", "workers": 2})  # fmt: skip
    raw["optimizer"]["max_iter"] = 5
    cfg = parse_study(raw, "test")
    second_started, log, fail = threading.Event(), [], {"on": "naca-2412/cfd-optimized"}
    real_optimised = optimise.optimise_design

    def optimised(ctx, spec, folder, progress):
        if spec == "naca:2412":
            second_started.set()
        log.append(("optimise", spec))
        return real_optimised(ctx, spec, folder, progress)

    def fake_verify(ctx, mesh, path, z=None, spec="", **options):  # keep_fields etc.: unused by the fake
        if path.is_file():
            return CFDResult.from_json(path.read_text())
        name = f"{path.parent.name}/{path.stem}"
        if name.startswith("naca-0012"):  # holds the first airfoil's runs until the second is being optimised
            log.append(("overlap", name, second_started.wait(timeout=120)))
        if name == fail["on"]:
            raise RuntimeError("solver machine lost")
        n = len(mesh.surface)
        r = CFDResult(status=CFDStatus.CONVERGED, case="euler", conditions={"mach": 0.85, "alpha": 0.0},
                      cd=0.05 if "initial" in name else 0.04, cl=0.0, iterations=100, wall_time=1.0,
                      reason="Cd settled", cp=np.zeros(n), p_surface=np.zeros(n))  # fmt: skip
        atomic_write_text(path, r.to_json() + "\n")
        return r

    monkeypatch.setattr(optimise, "optimise_design", optimised)
    monkeypatch.setattr(verify, "verify_run", fake_verify)
    with pytest.raises(RuntimeError, match="solver machine lost"):
        runner.run_study(cfg, progress=False)
    work = tmp_path / "out.partial"
    assert sorted(e for e in log if e[0] == "overlap") == [("overlap", "naca-0012/cfd-initial", True),
                                                            ("overlap", "naca-0012/cfd-optimized", True)]  # fmt: skip
    assert (work / "naca-0012" / "summary.json").is_file()  # finished as soon as its runs were
    assert not (work / "naca-0012" / "optimized.json").exists()
    staged = work / "naca-2412"
    assert (staged / "optimized.json").is_file() and not (staged / "summary.json").exists()
    assert (staged / "cfd-initial.json").is_file() and not (staged / "cfd-optimized.json").exists()

    # Resume: no airfoil is optimised again; only the missing run is done.
    calls = []
    real_minimize = aero_opt.optimize.minimize
    monkeypatch.setattr(aero_opt.optimize, "minimize", lambda *a, **k: calls.append(1) or real_minimize(*a, **k))
    fail["on"] = None
    out = runner.run_study(cfg, progress=False)
    assert calls == []
    rows = json.loads((out / "summary.json").read_text())["rows"]
    assert [r["spec"] for r in rows] == ["naca:0012", "naca:2412"]
    assert all(r["cd_cfd_initial"] == 0.05 and r["cd_cfd_optimized"] == 0.04 for r in rows)
    assert (out / "batch.png").is_file() and "naca:2412" in (out / "summary.md").read_text()
    assert not list(out.glob("*/optimized.json")) and not list(out.glob("*/optimized.npz"))
    for name in ("naca-0012", "naca-2412"):
        assert (out / name / "cp.png").is_file() and "Cd (OpenFOAM)" in (out / name / "summary.md").read_text()


def test_verify_store_keeps_each_run_and_a_rerun_reuses_them(tmp_path, gcnn_checkpoint, monkeypatch):
    """With ``verify.store`` and ``add_runs: true`` every finished CFD run is added to that sample store at once, and a batch
    run again from scratch (its run folder lost) reads the runs of the same cases from it instead of
    running the solver again; the rows are the same."""
    import aero_opt.openfoam_env
    from aero_opt.cfd.store import SampleStore
    from aero_opt.errors import ConfigError
    from aero_opt.samples.openfoam import OpenFOAMEvaluator
    from aero_opt.study import runner

    monkeypatch.setattr(aero_opt.openfoam_env, "openfoam_available", lambda: True)
    store = tmp_path / "kept.sqlite"
    raw = _study(tmp_path, gcnn_checkpoint, initial=["naca:0012", "naca:2412"], constraints=[],
                 verify={"solver": "openfoam", "workers": 2, "store": str(store), "add_runs": True})  # fmt: skip
    raw["optimizer"]["max_iter"] = 5
    cfg = parse_study(raw, "test")
    calls, ready = [], []

    def fake_run(self, mesh, conditions, **options):  # initial_fields, return_fields: unused by the fake
        calls.append(1)
        try:  # the store is made before the first run, so no worker can find it half-made by another
            with SampleStore(store, readonly=True):
                ready.append(True)
        except ConfigError:
            ready.append(False)
        n = len(mesh.surface)
        return CFDResult(status=CFDStatus.CONVERGED, case="euler", conditions={"mach": 0.85, "alpha": 0.0},
                         cd=0.01 * len(calls), cl=0.1, iterations=100, wall_time=1.0,
                         reason="Cd settled", openfoam="v1912", cp=np.linspace(-1, 1, n), p_surface=np.ones(n))  # fmt: skip

    monkeypatch.setattr(OpenFOAMEvaluator, "predict_mesh", fake_run)
    out = runner.run_study(cfg, progress=False)
    assert len(calls) == 4 and ready == [True] * 4
    first = json.loads((out / "summary.json").read_text())["rows"]
    with SampleStore(store, readonly=True) as st:
        kept = st.samples(status=None)
    assert len(kept) == 4 and {s.source for s in kept} == {"study-naca0012-bounding-latent"}
    assert sorted(s.spec.split("@")[0] for s in kept) == ["naca:0012", "naca:0012", "naca:2412", "naca:2412"]
    assert all(len(s.surface) == len(s.cp) > 0 and len(s.latent) == 256 for s in kept)

    calls.clear()
    out = runner.run_study(cfg, force=True, progress=False)  # the run folders are gone; the store is not
    assert calls == []
    again = json.loads((out / "summary.json").read_text())["rows"]
    for a, b in zip(first, again):
        assert (a["cd_cfd_initial"], a["cd_cfd_optimized"]) == (b["cd_cfd_initial"], b["cd_cfd_optimized"])
    reused = json.loads((out / "naca-2412" / "cfd-optimized.json").read_text())
    assert "reused from" in reused["log_tail"] and str(store) in reused["case_dir"]
    with SampleStore(store, readonly=True) as st:
        assert len(st.samples(status=None)) == 4  # nothing stored twice

    # A run stored as a wall-time failure (a loaded machine, not the case) is run again and takes its place.
    slow = next(s for s in kept if s.spec.startswith("naca:2412") and "optimized" in s.key)
    with SampleStore(store) as st:
        st.put(dataclasses.replace(slow, status="failed", cd=None, reason="wall-time limit of 3600 s reached at iteration 9"))
    calls.clear()
    out = runner.run_study(cfg, force=True, progress=False)
    assert len(calls) == 1
    rows = {r["spec"]: r for r in json.loads((out / "summary.json").read_text())["rows"]}
    assert rows["naca:2412"]["cd_cfd_optimized"] == 0.01
    with SampleStore(store, readonly=True) as st:
        assert len(st.samples(status=None)) == 4
        assert st.samples(status=None, key=slow.key)[0].status == "converged"


def test_verify_store_must_be_a_sqlite_path(tmp_path, gcnn_checkpoint):
    from aero_opt.errors import ConfigError

    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "store": "runs/kept.db"})
    with pytest.raises(ConfigError, match=r"verify\.store.*\.sqlite"):
        parse_study(raw, "test")


def test_verify_store_is_read_only_unless_the_study_says_add_runs(tmp_path, gcnn_checkpoint, monkeypatch):
    """A shipped study never writes into a tracked store by default: the runs go to the run folder only."""
    import aero_opt.openfoam_env
    from aero_opt.samples.openfoam import OpenFOAMEvaluator
    from aero_opt.study import runner

    monkeypatch.setattr(aero_opt.openfoam_env, "openfoam_available", lambda: True)
    store = tmp_path / "tracked.sqlite"
    raw = _study(tmp_path, gcnn_checkpoint, initial=["naca:0012"], constraints=[],
                 verify={"solver": "openfoam", "workers": 1, "store": str(store)})  # fmt: skip
    raw["optimizer"]["max_iter"] = 3
    cfg = parse_study(raw, "test")

    def fake_run(self, mesh, conditions, **options):  # initial_fields, return_fields: unused by the fake
        n = len(mesh.surface)
        return CFDResult(status=CFDStatus.CONVERGED, case="euler", conditions={"mach": 0.85, "alpha": 0.0}, cd=0.02,
                         cl=0.0, iterations=10, wall_time=1.0, reason="Cd settled", cp=np.zeros(n), p_surface=np.ones(n))  # fmt: skip

    monkeypatch.setattr(OpenFOAMEvaluator, "predict_mesh", fake_run)
    out = runner.run_study(cfg, progress=False)
    assert not store.exists()
    assert json.loads((out / "summary.json").read_text())["cd_cfd_optimized"] == 0.02
    raw["verify"] = {"solver": "openfoam", "add_runs": True}
    with pytest.raises(ConfigError, match=r"verify\.add_runs: expected set only together with verify\.store"):
        parse_study(raw, "test")
