"""Multi-start studies (``starts`` in the study YAML): validation, the best feasible start wins, resume."""

from __future__ import annotations

import json

import numpy as np
import yaml
import pytest

from aero_opt.errors import ConfigError
from aero_opt.study.schema import parse_study
from aero_opt.study.starts import StartsSpec, load_start_file, parse_starts
from tests.study.test_studies import _study, gcnn_checkpoint  # noqa: F401 - the module's fixture


def test_no_starts_key_means_one_start():
    assert parse_starts(None, "s: starts") is None
    assert parse_starts({}, "s: starts") == StartsSpec()


@pytest.mark.parametrize("raw,message", [
    ([1, 2], "s: starts: expected a mapping"),
    ({"sample": 3}, "s: starts: unknown key(s) ['sample']"),
    ({"doe": "sobol"}, "s: starts.doe: unknown kind 'sobol'; choose one of: latent, bumps"),
    ({"samples": 0}, "s: starts.samples: expected a positive integer (got 0)"),
    ({"height": 0.5}, "s: starts.height: expected a bump height in (0, 0.1] chords (got 0.5)"),
    ({"centres": [0.9, 0.5]}, "s: starts.centres: expected [lo, hi] with 0 < lo < hi < 1"),
    ({"radius": -1}, "s: starts.radius: expected a positive number (got -1)"),
])  # fmt: skip
def test_bad_starts_are_explained(raw, message):
    with pytest.raises(ConfigError) as err:
        parse_starts(raw, "s: starts")
    assert message in str(err.value)


def test_multi_start_study_keeps_the_best_feasible_start_and_resumes(tmp_path, gcnn_checkpoint, monkeypatch):  # noqa: F811
    import aero_opt.optimize as optimize
    from aero_opt.study.runner import run_study

    raw = _study(tmp_path / "a", gcnn_checkpoint, starts={"doe": "latent", "samples": 2, "radius": 0.2})
    raw["optimizer"]["max_iter"] = 10
    cfg = parse_study(raw, "test")
    out = run_study(cfg, progress=False)
    s = json.loads((out / "summary.json").read_text())
    rows = s["starts"]
    assert [r["start"] for r in rows][0] == "initial" and 2 <= len(rows) <= 3
    feasible = [r for r in rows if r["feasible"]]
    assert feasible, rows
    best = min(feasible, key=lambda r: r["objective"])
    assert s["start"] == best["start"] and s["cd_optimized"] == pytest.approx(best["cd"])
    assert "## Starts" in (out / "summary.md").read_text() and (out / "starts.png").is_file()

    # Interrupted after the first start: the rerun optimises only the starts not yet finished.
    cfg_b = parse_study({**raw, "out": str(tmp_path / "b" / "out")}, "test")
    real, calls = optimize.minimize, {"n": 0}

    def flaky(*a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(optimize, "minimize", flaky)
    with pytest.raises(KeyboardInterrupt):
        run_study(cfg_b, progress=False)
    assert (tmp_path / "b" / "out.partial" / "starts" / "initial.pt").is_file()
    calls["n"] = 10
    out_b = run_study(cfg_b, progress=False)
    assert calls["n"] == 10 + len(rows) - 1
    s_b = json.loads((out_b / "summary.json").read_text())
    assert s_b["start"] == s["start"] and s_b["cd_optimized"] == pytest.approx(s["cd_optimized"], rel=1e-6)


@pytest.mark.slow
def test_bump_starts_contain_the_initial_airfoil(tmp_path, gcnn_checkpoint):  # noqa: F811
    from aero_opt.study.runner import run_study

    raw = _study(tmp_path, gcnn_checkpoint, starts={"doe": "bumps", "samples": 2, "height": 0.02})
    raw["optimizer"]["max_iter"] = 5
    s = json.loads((run_study(parse_study(raw, "test"), progress=False) / "summary.json").read_text())
    assert len(s["starts"]) >= 2
    assert s["feasible"] and s["constraints"]["bounding"]["holds"]


def test_bad_start_files_are_explained(tmp_path):
    wrong = tmp_path / "z.txt"
    wrong.write_text("1 2 3")
    ints = tmp_path / "ints.npy"
    np.save(ints, np.arange(4))
    cube = tmp_path / "cube.npy"
    np.save(cube, np.zeros((2, 2, 2)))
    for raw, message in [
        ({"from": str(wrong)}, "s: starts.from: expected the path of an .npy file of design vectors"),
        ({"from": str(tmp_path / "none.npy")}, "none.npy: no such file"),
        ({"from": str(ints)}, "expected finite design vectors of shape (d,) or (k, d) (got int64 (4,))"),
        ({"from": str(cube)}, "(got float64 (2, 2, 2))"),
    ]:
        with pytest.raises(ConfigError) as err:
            parse_starts(raw, "s: starts")
        assert message in str(err.value)
    ok = tmp_path / "z.npy"
    np.save(ok, np.zeros(5))
    assert parse_starts({"from": str(ok)}, "s") == StartsSpec(doe=None, path=str(ok))  # no design of experiments
    assert parse_starts({"from": str(ok), "doe": "latent"}, "s").doe == "latent"
    with pytest.raises(ConfigError, match=r"z.npy: design vectors of length 5, but this study takes 4 or 6"):
        load_start_file(str(ok), "s: starts.from", (4, 6))
    assert parse_starts({"from": str(ok), "region": 0.001}, "s").region == 0.001
    with pytest.raises(ConfigError, match=r"s.region: expected a radius in \[0, 0.1\] chords .* \(got 0.001 without from\)"):
        parse_starts({"region": 0.001}, "s")
    with pytest.raises(ConfigError, match=r"s.region: expected a radius in \[0, 0.1\] chords .* \(got -1\)"):
        parse_starts({"from": str(ok), "region": -1}, "s")
    assert parse_starts({"from": str(ok), "initial": False}, "s").initial is False
    with pytest.raises(ConfigError, match=r"s.initial: expected true or false, false only with 'from' \(a study needs a start; got False without from\)"):
        parse_starts({"initial": False}, "s")
    with pytest.raises(ConfigError, match=r"s.initial: expected true or false.*got 'no'\)"):
        parse_starts({"from": str(ok), "initial": "no"}, "s")


def test_a_study_continues_from_a_saved_design(tmp_path, gcnn_checkpoint):  # noqa: F811
    """``starts: {from: FILE}``: the saved design is one of the starts (named from1) and wins when it is the best;
    the initial airfoil is still a start."""
    from aero_opt.study.runner import run_study

    raw = _study(tmp_path / "a", gcnn_checkpoint)
    raw["optimizer"]["max_iter"] = 10
    first = json.loads((run_study(parse_study(raw, "test"), progress=False) / "summary.json").read_text())
    z = np.load(tmp_path / "a" / "out" / "latent_optimized.npy")
    np.save(tmp_path / "z.npy", z)
    raw_b = {**raw, "out": str(tmp_path / "b" / "out"), "starts": {"from": str(tmp_path / "z.npy")}}
    s = json.loads((run_study(parse_study(raw_b, "test"), progress=False) / "summary.json").read_text())
    assert [r["start"] for r in s["starts"]] == ["initial", "from1"]
    assert s["starts"][1]["cd"] <= first["cd_optimized"] + 1e-6  # 10 more steps from the first run's optimum
    assert "the design vectors of" in (tmp_path / "b" / "out" / "summary.md").read_text()

    # region: the saved design is optimised without leaving 1e-4 c of its own surface
    raw_c = {**raw_b, "out": str(tmp_path / "c" / "out"), "starts": {"from": str(tmp_path / "z.npy"), "region": 1e-4}}
    c = json.loads((run_study(parse_study(raw_c, "test"), progress=False) / "summary.json").read_text())
    from_row = c["starts"][1]
    assert from_row["start"] == "from1" and from_row["max_violation"] <= 2e-4
    assert "each optimised within 0.0001 c of its own surface" in (tmp_path / "c" / "out" / "summary.md").read_text()

    # region 0: the saved design is kept as it is (evaluated, not optimised: 0 iterations, the same Cd)
    raw_d = {**raw_b, "out": str(tmp_path / "d" / "out"), "starts": {"from": str(tmp_path / "z.npy"), "region": 0}}
    d = json.loads((run_study(parse_study(raw_d, "test"), progress=False) / "summary.json").read_text())
    kept = d["starts"][1]
    assert kept["start"] == "from1" and kept["iterations"] == 0
    assert kept["cd"] == pytest.approx(first["cd_optimized"], rel=1e-5)
    np.testing.assert_allclose(np.load(tmp_path / "d" / "out" / "latent_optimized.npy"), z, atol=1e-6)
    assert "each taken as it is" in (tmp_path / "d" / "out" / "summary.md").read_text()

    # initial: false: the saved design is the only start, so it is the optimum whatever the initial gives
    raw_e = {**raw_b, "out": str(tmp_path / "e" / "out"), "starts": {**raw_d["starts"], "initial": False}}
    e = json.loads((run_study(parse_study(raw_e, "test"), progress=False) / "summary.json").read_text())
    assert [r["start"] for r in e["starts"]] == ["from1"] and e["start"] == "from1"
    np.testing.assert_allclose(np.load(tmp_path / "e" / "out" / "latent_optimized.npy"), z, atol=1e-6)
    assert "the initial airfoil" not in (tmp_path / "e" / "out" / "summary.md").read_text().split("starts (")[1].split(")")[0]
    from aero_opt.study.report import _starts_origin

    with_doe = StartsSpec(doe="bumps", path="z.npy", region=0.0, initial=False)
    assert _starts_origin(with_doe) == ("a bumps design of experiments around the initial airfoil (start1, ...), "
                                        "the design vectors of `z.npy` (from1, ..., each taken as it is)")


def test_a_design_of_fewer_bump_sets_starts_a_stacked_study(tmp_path, gcnn_checkpoint):  # noqa: F811
    """A design saved by a study with one bump set starts a study that stacks a second set on it: taken
    as it is, it is the same surface (the added coefficients 0), so the surrogate gives the same Cd."""
    from aero_opt.study.runner import run_study

    one = {"count": 2, "centres": [0.3, 0.8], "scale": 0.01}
    raw = _study(tmp_path / "a", gcnn_checkpoint, representation={"model": "default", "template": "coarse", "bumps": one})
    raw["optimizer"]["max_iter"] = 5
    first = json.loads((run_study(parse_study(raw, "test"), progress=False) / "summary.json").read_text())
    z = np.load(tmp_path / "a" / "out" / "latent_optimized.npy")
    assert z.shape[-1] == 256 + 4
    np.save(tmp_path / "z.npy", z)
    stacked = {**raw["representation"], "bumps": [one, {"count": 1, "centres": [0.95, 0.95], "scale": 0.01}]}
    raw_b = {**raw, "out": str(tmp_path / "b" / "out"), "representation": stacked,
             "starts": {"from": str(tmp_path / "z.npy"), "region": 0, "initial": False}}  # fmt: skip
    s = json.loads((run_study(parse_study(raw_b, "test"), progress=False) / "summary.json").read_text())
    zb = np.load(tmp_path / "b" / "out" / "latent_optimized.npy").reshape(-1)
    assert zb.shape == (256 + 6,) and np.all(zb[-2:] == 0)
    np.testing.assert_allclose(zb[:-2], z.reshape(-1), atol=1e-6)
    assert s["cd_optimized"] == pytest.approx(first["cd_optimized"], rel=1e-5)
    assert "2 per side, centres 0.3-0.8 x/c, width 3, 0.01 c per unit; 1 per side, centres 0.95-0.95" in \
        (tmp_path / "b" / "out" / "summary.md").read_text()


def test_a_run_begun_before_starts_initial_existed_resumes(tmp_path):
    """The ``.partial`` folder's stamp leaves ``starts.initial`` out at its default (true), so a run stamped
    before the key existed resumes; ``initial: false`` is a different configuration."""
    from aero_opt.study.runner import settings_stamp

    raw = yaml.safe_load(open("studies/batch-bounding.yaml").read())
    before = json.loads(settings_stamp(parse_study(raw, "s.yaml")))
    assert "initial" not in before["starts"] and before["starts"]["doe"] == "bumps"
    np.save(tmp_path / "z.npy", np.zeros(256 + 20, dtype=np.float32))
    raw["starts"] = {**raw["starts"], "from": str(tmp_path / "z.npy"), "initial": False}
    assert json.loads(settings_stamp(parse_study(raw, "s.yaml")))["starts"]["initial"] is False


def test_the_best_start_whose_mesh_fails_the_checks_is_passed_over():
    """pick_start: the feasible start with the lowest objective wins unless its CFD mesh fails the mesh
    checks (as two bounding-batch optima did in checkMesh); then the next valid one does. With no valid
    mesh the best feasible start is kept; with none feasible the least violating one."""
    from aero_opt.study.optimise import pick_start
    from aero_opt.study.report import _feasible

    def rows():
        return [{"start": "initial", "objective": 0.03, "feasible": True, "max_violation": 0.0},
                {"start": "start1", "objective": 0.01, "feasible": True, "max_violation": 0.0},
                {"start": "start2", "objective": 0.005, "feasible": False, "max_violation": 0.1},
                {"start": "start3", "objective": 0.02, "feasible": True, "max_violation": 0.0}]  # fmt: skip

    r = rows()
    checked = []
    assert pick_start(r, lambda i: checked.append(i) or i != 1) == 3
    assert checked == [1, 3] and r[1]["mesh_ok"] is False and r[3]["mesh_ok"] is True and "mesh_ok" not in r[0]
    assert [_feasible(x) for x in r] == ["yes", "no (mesh fails checkMesh)", "no", "yes"]
    assert pick_start(rows(), lambda i: True) == 1
    assert pick_start(rows(), lambda i: False) == 1
    none = [{**x, "feasible": False, "max_violation": v} for x, v in zip(rows(), (0.3, 0.2, 0.1, 0.05))]
    assert pick_start(none, lambda i: True) == 3


def test_the_mesh_checked_for_a_start_is_built_on_the_repaired_surface():
    """repaired_surface: with the mesh on the outline (baseline outline), bounding's contain pushes a surface
    that dips inside the initial outline back out onto it (what the CFD mesh and the start's mesh check
    use); a constraint without a repair, or the decoded baseline, leaves it as it is."""
    from types import SimpleNamespace

    from aero_opt.airfoils.naca import naca
    from aero_opt.mesh.loops import protrusion
    from aero_opt.optimize.problem import ConstraintTerm
    from aero_opt.study.optimise import dense_outline, repaired_surface
    from constraints import build_constraint

    outline = dense_outline("naca:0012")
    surface = naca("0012", n_points=81).coords[:-1] * np.array([1.0, 0.97])  # 3 % thinner: inside the outline
    assert protrusion(outline, surface).max() > 1e-3
    contain = [ConstraintTerm(build_constraint("bounding", contain=True))]
    ctx = SimpleNamespace(cfg=SimpleNamespace(baseline="outline"), terms=contain)
    fixed = repaired_surface(ctx, surface, outline)
    assert protrusion(outline, fixed).max() <= 1e-6
    loose = SimpleNamespace(cfg=SimpleNamespace(baseline="outline"), terms=[ConstraintTerm(build_constraint("bounding"))])
    assert repaired_surface(loose, surface, outline) is surface
    decoded = SimpleNamespace(cfg=SimpleNamespace(baseline="latent"), terms=contain)
    assert repaired_surface(decoded, surface, outline) is surface


def test_an_optimisation_kept_in_the_run_store_is_verified_elsewhere_without_optimising_again(tmp_path, gcnn_checkpoint, monkeypatch):  # noqa: F811
    import dataclasses

    import aero_opt.optimize as optimize
    from aero_opt.cfd.store import SampleStore
    from aero_opt.study import optimise
    from aero_opt.study.context import prepare

    raw = _study(tmp_path, gcnn_checkpoint)
    raw["optimizer"]["max_iter"] = 5
    cfg = parse_study(raw, "test")
    store = tmp_path / "runs.sqlite"
    cfg = dataclasses.replace(cfg, verify=dataclasses.replace(cfg.verify, store=str(store), add_runs=True))
    ctx = prepare(cfg)
    spec = cfg.initial[0]
    a = optimise.optimise_design(ctx, spec, tmp_path / "a", progress=False)
    with SampleStore(store, readonly=True) as s:
        assert s.design(optimise.design_name(ctx, spec))["result"]["iterations"] == a["row"]["iterations"]

    # Another machine: a fresh folder, the store only. Its optimiser would not give these bits again.
    monkeypatch.setattr(optimize, "minimize", lambda *a, **k: pytest.fail("optimised again"))
    b = optimise.optimise_design(ctx, spec, tmp_path / "b", progress=False)
    np.testing.assert_array_equal(a["s1"], b["s1"])
    assert b["row"]["cd_optimized"] == a["row"]["cd_optimized"] and b["row"]["iterations"] == a["row"]["iterations"]
    assert (tmp_path / "b" / "history.csv").read_text() == (tmp_path / "a" / "history.csv").read_text()

    # Other settings name another design: it is optimised, not taken from the store.
    other = prepare(dataclasses.replace(cfg, seed=cfg.seed + 1))
    assert optimise.design_name(other, spec) != optimise.design_name(ctx, spec)
    with pytest.raises(pytest.fail.Exception, match="optimised again"):
        optimise.optimise_design(other, spec, tmp_path / "c", progress=False)


def test_a_revised_constraint_enters_the_stamp_so_runs_of_its_former_definition_do_not_resume():
    """``bounding`` is at revision 2 (each vertex on its own side): its studies' stamps name it, so neither
    an interrupted run nor a kept optimum of the former definition is taken; unrevised ones add nothing."""
    from aero_opt.constraint import constraint_class
    from aero_opt.study.runner import settings_stamp

    raw = yaml.safe_load(open("studies/batch-bounding.yaml").read())
    assert constraint_class("bounding").revision == 2
    assert json.loads(settings_stamp(parse_study(raw, "s.yaml")))["constraint_revisions"] == {"bounding": 2}
    raw["constraints"] = [{"name": "area", "weight": 1e3}]
    assert "constraint_revisions" not in json.loads(settings_stamp(parse_study(raw, "s.yaml")))
