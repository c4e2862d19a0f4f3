"""Every shipped study loads and validates; bad studies fail in one line with exit code 2 and leave no
output; a short study runs end to end and resumes after an interruption."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from aero_opt.cli.main import main
from aero_opt.errors import ConfigError
from aero_opt.study.schema import load_study, parse_study
from tests.surrogates.helpers import tiny_gcnn

# Hidden files are a running benchmark's temporary copies (benchmarks/sbo.py), not shipped studies.
STUDIES = sorted(p for p in Path("studies").glob("*.yaml") if not p.name.startswith(("sbo", ".")))
SBO_STUDIES = sorted(Path("studies").glob("sbo*.yaml"))


@pytest.fixture(scope="module")
def gcnn_checkpoint(tmp_path_factory):
    return tiny_gcnn(tmp_path_factory.mktemp("gcnn"))


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_shipped_study_validates(path):
    cfg = load_study(path)
    assert cfg.name == path.stem
    assert cfg.out.startswith("runs/studies/")


@pytest.mark.parametrize("path", SBO_STUDIES, ids=lambda p: p.stem)
def test_sbo_study_validates(path):
    from aero_opt.sbo.loop import load_sbo

    cfg = load_sbo(path)
    assert cfg.rounds >= 1 and cfg.initial and cfg.name == path.stem


def test_adam_and_mma_differ_by_one_setting_line():
    a = yaml.safe_load(Path("studies/naca0012-bounding.yaml").read_text())
    b = yaml.safe_load(Path("studies/naca0012-bounding-mma.yaml").read_text())
    diff = sorted(k for k in a if a[k] != b.get(k))
    assert diff == ["name", "optimizer", "out"]
    assert a["optimizer"]["algorithm"] == "adam" and b["optimizer"]["algorithm"] == "LD_MMA"


def _study(tmp_path, ck, **changes) -> dict:
    raw = yaml.safe_load(Path("studies/naca0012-bounding-latent.yaml").read_text())
    raw.update(out=str(tmp_path / "out"), verify="none", surrogate={"name": "gcnn", "options": {"checkpoint": str(ck)}})
    raw.pop("starts", None)  # one start; tests/study/test_starts.py covers the multi-start
    raw["optimizer"] = {**raw["optimizer"], "max_iter": 30}
    raw.update(changes)
    return raw


@pytest.mark.parametrize("change,message", [
    ({"optimiser": {"algorithm": "adam"}}, "unknown key(s) ['optimiser']"),
    ({"constraints": [{"name": "aera"}]}, "unknown constraint 'aera'; choose one of: area, bounding"),
    ({"optimizer": {"algorithm": "LD_NEWTON"}}, "unknown optimizer 'LD_NEWTON'; choose one of: LD_CCSAQ, LD_LBFGS, LD_MMA, LD_SLSQP, adam"),
    ({"optimizer": {"max_iter": -3}}, "expected a positive integer for optimizer.max_iter (got -3)"),
    ({"surrogate": {"name": "gcnn", "options": {"checkpoint": "missing.pt"}}}, "missing.pt: no such file"),
    ({"initial": "nothere.dat"}, "nothere.dat"),
    ({"representation": {"model": "wide"}}, "representation.model: wide: neither a shipped model (broad, default, no-reg) nor a file"),
    ({"surrogate": "openfoam"}, "not differentiable"),
    ({"constraints": [{"name": "area", "weight": "heavy"}]}, "constraints[0].weight: expected a non-negative number"),
])  # fmt: skip
def test_bad_study_is_one_line_exit_2_and_no_output(tmp_path, capsys, gcnn_checkpoint, change, message):
    raw = _study(tmp_path, gcnn_checkpoint, **change)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(raw))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.partial").exists()


def test_short_study_runs_and_writes_every_output(tmp_path, gcnn_checkpoint):
    from aero_opt.study.runner import run_study

    cfg = parse_study(_study(tmp_path, gcnn_checkpoint), "test")
    out = run_study(cfg, progress=False)
    for name in ("optimized.dat", "initial.dat", "history.csv", "shapes.png", "cd_history.png", "cp.png",
                 "mesh_zoom.png", "summary.json", "summary.md", "mesh/mesh.vtu", "mesh/constant/polyMesh/points"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    assert s["iterations"] == 30 and "bounding" in s["constraints"]
    assert not (tmp_path / "out.partial").exists()
    with pytest.raises(ConfigError, match="already exists"):
        run_study(cfg, progress=False)


def test_study_with_bump_modes_optimises_code_and_bumps_from_the_true_outline(tmp_path, gcnn_checkpoint):
    from aero_opt.study.runner import run_study

    raw = _study(tmp_path, gcnn_checkpoint, starts={"doe": "bumps", "samples": 2, "height": 0.02, "centres": [0.6, 0.9]})
    raw["representation"] = {**raw["representation"], "bumps": {"count": 5}}
    out = run_study(parse_study(raw, "test"), progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["bump_modes"] == {"count": 5, "centres": [0.05, 0.95], "width": 3.0, "scale": 0.02}
    assert s["constraints"]["bounding"]["holds"] and s["outline_protrusion"] < 2e-4
    z = np.load(out / "latent_optimized.npy")
    assert z.shape == (256 + 10,)
    assert "plus 10 Hicks-Henne bump modes" in (out / "summary.md").read_text()


def test_bounding_contain_puts_the_whole_initial_outline_inside_the_optimum(tmp_path, gcnn_checkpoint):
    from aero_opt.study.runner import run_study

    raw = _study(tmp_path, gcnn_checkpoint, constraints=[{"name": "bounding", "weight": 1e6, "params": {"contain": True}}])
    out = run_study(parse_study(raw, "test"), progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["outline_protrusion"] == 0.0 and s["constraints"]["bounding"]["holds"]
    assert 0.0 <= s["repair_max_move"] < 1e-3
    surface = np.load(out / "surface_optimized.npy")
    from aero_opt.study.optimise import dense_outline
    from aero_opt.mesh.loops import protrusion

    assert float(protrusion(dense_outline("naca:0012"), surface).max()) == 0.0  # what the CFD mesh is built on


def test_interrupted_study_resumes_to_the_same_result(tmp_path, gcnn_checkpoint, monkeypatch):
    from aero_opt.optimize.problem import DesignProblem
    from aero_opt.study.runner import run_study

    ref = run_study(parse_study(_study(tmp_path / "a", gcnn_checkpoint), "test"), progress=False)
    cfg = parse_study(_study(tmp_path / "b", gcnn_checkpoint), "test")
    real, calls = DesignProblem.evaluate, {"n": 0}

    def flaky(self, z):
        calls["n"] += 1
        if calls["n"] == 28:
            raise KeyboardInterrupt
        return real(self, z)

    monkeypatch.setattr(DesignProblem, "evaluate", flaky)
    with pytest.raises(KeyboardInterrupt):
        run_study(cfg, progress=False)
    assert (tmp_path / "b" / "out.partial" / "state.pt").is_file() and not (tmp_path / "b" / "out").exists()
    monkeypatch.setattr(DesignProblem, "evaluate", real)
    raw = _study(tmp_path / "b", gcnn_checkpoint)
    other = parse_study({**raw, "optimizer": {**raw["optimizer"], "lr": 0.001}}, "test")
    with pytest.raises(ConfigError, match="holds an interrupted run of another configuration"):
        run_study(other, progress=False)
    out = run_study(parse_study(raw, "copy/of/test.yaml"), progress=False)  # the same settings read from elsewhere
    np.testing.assert_allclose(np.load(out / "latent_optimized.npy"), np.load(ref / "latent_optimized.npy"), atol=1e-6)


def test_cli_run_prints_each_constraint(tmp_path, capsys, gcnn_checkpoint):
    raw = _study(tmp_path, gcnn_checkpoint, constraints=[{"name": "area", "weight": 1e4}, {"name": "symmetry"}])
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(raw))
    assert main(["run", str(path), "--max-iter", "10"]) == 0
    out = capsys.readouterr().out
    assert "area" in out and "symmetry" in out and ("holds" in out or "VIOLATED" in out)
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["iterations"] == 10


FLAGSHIP = Path("studies/naca0012-bounding.yaml")
FAST_STUDIES = [p for p in STUDIES if "verify: none" in p.read_text() and p.stem != "batch-50"] + [FLAGSHIP]


@pytest.mark.slow
@pytest.mark.parametrize("path", FAST_STUDIES, ids=lambda p: p.stem)
def test_fast_shipped_studies_run_with_few_iterations(path, tmp_path):
    """The shipped studies without CFD verification, on the shipped checkpoints, 5 iterations each; the
    flagship too, without its OpenFOAM runs (its shipped surrogate, design space and starts as make run uses them)."""
    from aero_opt.study.runner import run_study

    raw = yaml.safe_load(path.read_text())
    if path == FLAGSHIP:
        raw["verify"] = "none"
    raw["optimizer"] = {**raw.get("optimizer", {}), "max_iter": 5}
    raw["out"] = str(tmp_path / "out")
    out = run_study(parse_study(raw, str(path)), progress=False)
    s = json.loads((out / "summary.json").read_text())
    starts = {r["start"]: r["iterations"] for r in s.get("starts", [])}
    assert starts.get("initial", s["iterations"]) == 5 and np.isfinite(s["cd_optimized"])
    if path == FLAGSHIP:  # the SBO loop's incumbent is taken as it is (starts.region 0)
        assert starts["from1"] == 0
    assert (out / "optimized.dat").is_file() and (out / "mesh" / "mesh.vtu").is_file()


@pytest.mark.slow
def test_study_verified_by_openfoam_runs_both_cases_side_by_side(tmp_path, gcnn_checkpoint, openfoam, monkeypatch):
    """verify: openfoam runs the real solver on the initial and the optimised mesh, two at once."""
    import threading
    import time

    from aero_opt.study import verify
    from aero_opt.study.runner import run_study

    real, active, peak = verify.verify_run, {"n": 0}, {"n": 0}
    lock = threading.Lock()

    def counted(*args, **kwargs):
        with lock:
            active["n"] += 1
            peak["n"] = max(peak["n"], active["n"])
        time.sleep(0.5)  # both submitted before either finishes
        try:
            return real(*args, **kwargs)
        finally:
            with lock:
                active["n"] -= 1

    monkeypatch.setattr(verify, "verify_run", counted)
    controls = {"max_iter": 1500, "min_iter": 1500, "window": 500, "cd_tol": 1e-12, "cd_abs_tol": 0.0}  # never settles
    # Unconstrained, so the 10 steps do move the shape: a bounded start may keep the initial code, and
    # merge-samples stores one CFD case once.
    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "controls": controls, "workers": 2},
                 constraints=[])  # fmt: skip
    raw["optimizer"]["max_iter"] = 10
    out = run_study(parse_study(raw, "test"), progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert peak["n"] == 2
    for k in ("initial", "optimized"):
        c = s["cfd"][k]
        assert c["status"] == "max_iter" and c["iterations"] == 1500, c
        assert 0.01 < s[f"cd_cfd_{k}"] < 0.2
    assert (out / "cfd-initial.json").is_file() and (out / "cfd-optimized.json").is_file()
    assert "Cd (OpenFOAM)" in (out / "summary.md").read_text()

    # Both runs become CFD samples of a dataset (Algorithm 1's new data), surface in mesh order.
    from aero_opt.cfd.store import SampleStore, latent_hash
    from aero_opt.mesh.model import load_mesh

    db = tmp_path / "data.sqlite"
    assert main(["merge-samples", str(out), "--db", str(db)]) == 0
    assert main(["merge-samples", str(out), "--db", str(db)]) == 0  # nothing twice
    with SampleStore(db, readonly=True) as store:
        got = {smp.spec.rsplit("-", 1)[0]: smp for smp in store.samples(status=None)}
    assert sorted(got) == ["naca:0012@naca0012-bounding-latent-initial", "naca:0012@naca0012-bounding-latent-optimized"]
    opt = got["naca:0012@naca0012-bounding-latent-optimized"]
    # content-addressed name: a hash of the design surface the run meshed
    assert opt.spec.endswith("-" + latent_hash(np.load(out / "surface_optimized.npy").ravel()))
    mesh = load_mesh(out / "mesh" / "mesh.npz")
    np.testing.assert_allclose(opt.surface, mesh.vertices[mesh.surface], atol=1e-6)
    assert opt.cd == pytest.approx(s["cd_cfd_optimized"]) and opt.cp.shape == (len(mesh.surface),)
    assert opt.conditions == {"mach": 0.85, "alpha": 0.0} and opt.template == "coarse"


@pytest.mark.slow
def test_verify_on_another_template_remeshes_the_outline_and_starts_from_the_mapped_solution(tmp_path, gcnn_checkpoint,
                                                                                            openfoam, monkeypatch):  # fmt: skip
    """verify.templates: both shapes also on `default` (its own surface distribution), each run started from the
    `coarse` run's final fields mapped onto it; the summary reports both templates' Cd. With verify.store and
    add_runs the runs on both templates are kept in the store, and a study run again reads all four from it."""
    from aero_opt.cfd import runner as cfd_runner
    from aero_opt.mesh.loops import distance_to_loop
    from aero_opt.mesh.templates import build_template
    from aero_opt.study.runner import run_study

    real, starts = cfd_runner.run_cfd, []

    def spy(mesh, *args, **kwargs):
        starts.append((mesh.n_cells, kwargs.get("initial_fields") is not None))
        return real(mesh, *args, **kwargs)

    monkeypatch.setattr(cfd_runner, "run_cfd", spy)
    controls = {"max_iter": 300, "min_iter": 100, "window": 100, "cd_tol": 0.5}
    store = tmp_path / "runs.sqlite"
    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "controls": controls, "templates": ["default"],
                                                    "store": str(store), "add_runs": True}, constraints=[])  # fmt: skip
    raw["optimizer"]["max_iter"] = 10
    out = run_study(parse_study(raw, "test"), progress=False)
    s = json.loads((out / "summary.json").read_text())
    fine = build_template("default")
    assert sorted(starts)[-2:] == [(fine.n_cells, True), (fine.n_cells, True)]  # both fine runs from mapped fields
    for k in ("initial", "optimized"):
        c = s["cfd_templates"]["default"]
        assert c[k]["status"] == "converged" and 0.01 < c[f"cd_{k}"] < 0.2
        assert (out / f"cfd-{k}@default.json").is_file() and (out / f"cfd-{k}.fields.npz").is_file()
    assert "Cd (OpenFOAM, template `default`)" in (out / "summary.md").read_text()
    # the fine mesh's surface lies on the coarse design's outline
    from aero_opt.representation.outline import remesh

    surface = np.load(out / "surface_optimized.npy")
    m = remesh(surface, fine)
    assert len(m.surface) == len(fine.surface) != len(surface)
    assert float(np.max(distance_to_loop(m.vertices[m.surface], surface))) < 2e-4

    from aero_opt.cfd.store import SampleStore

    with SampleStore(store, readonly=True) as st:
        assert sorted(x.template for x in st.samples(status=None)) == ["coarse", "coarse", "default", "default"]
    starts.clear()
    again = json.loads((run_study(parse_study(raw, "test"), force=True, progress=False) / "summary.json").read_text())
    assert starts == []  # every run read from the store
    assert again["cfd_templates"]["default"]["cd_optimized"] == s["cfd_templates"]["default"]["cd_optimized"]
    assert again["cd_cfd_initial"] == s["cd_cfd_initial"]
    assert (out / "summary.md").read_text().count(f"(read from {store})") == 4  # the report says so, run by run


@pytest.mark.parametrize("templates,message", [
    (["nope"], "verify.templates: expected template names of"), (["coarse"], "templates other than the study's own"),
    ("default", "verify.templates: expected a list of template names"),
])  # fmt: skip
def test_verify_templates_errors(tmp_path, gcnn_checkpoint, templates, message):
    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "templates": templates})
    with pytest.raises(ConfigError, match=message):
        parse_study(raw, "test")
    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "templates": ["default"]},
                 initial=["naca:0012", "naca:2412"])  # fmt: skip
    with pytest.raises(ConfigError, match="verify.templates: expected set only in a single-airfoil study"):
        parse_study(raw, "test")


def test_verify_workers_must_be_a_positive_integer(tmp_path, gcnn_checkpoint):
    raw = _study(tmp_path, gcnn_checkpoint, verify={"solver": "openfoam", "workers": 0})
    with pytest.raises(ConfigError, match=r"verify.workers: expected a positive integer"):
        parse_study(raw, "test")
    assert parse_study(_study(tmp_path, gcnn_checkpoint), "test").verify.workers == 2


def test_only_a_verified_study_gives_samples(tmp_path, gcnn_checkpoint):
    from aero_opt.samples.from_study import study_samples
    from aero_opt.study.runner import run_study

    out = run_study(parse_study(_study(tmp_path, gcnn_checkpoint), "test"), progress=False)
    with pytest.raises(ConfigError, match="not verified with OpenFOAM"):
        study_samples(out)
    with pytest.raises(ConfigError, match="not a finished study folder"):
        study_samples(tmp_path)


def test_a_negative_surrogate_drag_is_flagged(tmp_path, capsys, gcnn_checkpoint, monkeypatch):
    import dataclasses

    import aero_opt.optimize as optimize

    real = optimize.minimize
    monkeypatch.setattr(optimize, "minimize", lambda *a, **k: dataclasses.replace(real(*a, **k), cd=-0.002))
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_study(tmp_path, gcnn_checkpoint)))
    assert main(["run", str(path), "--max-iter", "5"]) == 0
    assert "warning: the surrogate predicts Cd = -0.00200 <= 0" in capsys.readouterr().out
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(s["warnings"]) == 1 and "extrapolates" in s["warnings"][0]
    assert "**Warning:**" in (tmp_path / "out" / "summary.md").read_text()
