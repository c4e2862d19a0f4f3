"""Helpers of the benchmark scripts: the temporary copy of a shipped YAML, the constraint studies' geometry."""

from __future__ import annotations

import importlib.util
import json
import sys

import numpy as np
import pytest
import yaml

from aero_opt.errors import ConfigError
from aero_opt.study.schema import load_study
from tests.paths import ROOT


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(name, mod)  # a dataclass in the script looks its module up there
    spec.loader.exec_module(mod)
    return mod


def test_the_copy_is_validated_used_and_removed():
    """benchmarks/temporary_yaml.py: the changed copy of a shipped YAML exists only while a benchmark runs it."""
    temporary_yaml = _script("temporary_yaml").temporary_yaml
    before = set((ROOT / "studies").glob(".bench-*.yaml"))
    raw = yaml.safe_load((ROOT / "studies" / "naca0012-bounding.yaml").read_text())
    raw["verify"] = {**raw["verify"], "templates": ["default"]}
    with temporary_yaml(raw, load_study) as path:
        assert path.startswith("studies/.bench-") and load_study(ROOT / path).verify.templates == ("default",)
    raw["optimizer"]["max_iter"] = -1
    with pytest.raises(ConfigError, match="optimizer.max_iter"):
        with temporary_yaml(raw, load_study):
            pass  # never reached: the copy fails its check first
    assert set((ROOT / "studies").glob(".bench-*.yaml")) == before  # both copies gone


def test_constraint_study_geometry_known_answers():
    """NACA 0012 against itself: ratios 1, symmetric; NACA 0015 (scaled thickness): 1.25 in both ratios."""
    from aero_opt.airfoils.naca import naca

    geometry = _script("constraint_studies").geometry
    n12, n15 = naca("0012", 201).coords, naca("0015", 201).coords
    g = geometry(n12, n12)
    assert g["thickness_ratio"] == pytest.approx(1.0) and g["area_ratio"] == pytest.approx(1.0)
    assert g["asymmetry"] < 1e-9
    g = geometry(n15, n12)
    assert g["thickness_ratio"] == pytest.approx(1.25, rel=1e-3) and g["area_ratio"] == pytest.approx(1.25, rel=1e-3)
    cambered = geometry(naca("2412", 201).coords, n12)
    assert cambered["asymmetry"] > 0.01  # 2 % camber: the sides differ by up to twice the camber line


def test_encode_settings_choose_the_fewest_steps_within_the_tolerance():
    """benchmarks/encode_settings.py: the cheapest setting whose error is within 5 % of the best."""
    mod = _script("encode_settings")
    rows = [{"steps": 100, "median_s": 2.0, "mean_max_err": 1.20e-3}, {"steps": 200, "median_s": 4.0, "mean_max_err": 1.04e-3},
            {"steps": 400, "median_s": 8.0, "mean_max_err": 1.00e-3}, {"steps": 200, "median_s": 3.5, "mean_max_err": 1.05e-3}]  # fmt: skip
    assert mod.choose(rows, 0.05) == rows[3]  # 100 steps is 20 % off; of the two 200-step rows, the faster
    assert mod.choose(rows, 0.01)["steps"] == 400
    assert mod.settings_grid("200,100", "0.03,0.01") == [(100, 0.01), (100, 0.03), (200, 0.01), (200, 0.03)]


def _history(name: str, cd: "np.ndarray", stride: int = 10, **extra) -> dict:
    """A reference run's kept history as benchmarks/cfd_cost.py stores it (Cd every ``stride`` iterations)."""
    n = len(cd) * stride
    return {"name": name, "stride": stride, "Cd": list(cd), "Cl": [0.0] * len(cd), "iterations": n, "wall_s": n / 100,
            "cells": 1, "Cl_final": 0.0, "clock": [[0, 0.0], [n, n / 100]], **extra}  # fmt: skip


def test_cfd_cost_runs_the_formerly_capped_shapes_early():
    run_order = _script("cfd_cost").run_order
    shapes = [{"key": k, "status_r20": s} for k, s in (("a", "converged"), ("b", "converged"), ("c", "converged"),
                                                        ("x", "max_iter"), ("y", "max_iter"))]  # fmt: skip
    assert [s["key"] for s in run_order(shapes)] == ["a", "x", "b", "y", "c"]


def test_cfd_cost_claims_a_shape_for_one_live_process(tmp_path, monkeypatch):
    """Two benchmark processes side by side never run the same shape; a claim left by a dead process is taken."""
    import os
    import subprocess
    import sys

    mod = _script("cfd_cost")
    monkeypatch.setattr(mod, "RUNS", tmp_path)
    assert mod.claim("a") and mod.claim("a")  # this process holds it
    path = mod._path("b").with_suffix(".claim")
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        path.write_text(str(other.pid))
        assert not mod.claim("b")  # held by a live process
    finally:
        other.kill()
        other.wait()
    assert mod.claim("b")  # that process is gone: the claim is stale
    assert path.read_text() == str(os.getpid())
    mod.release("b")
    assert not path.exists()


def test_procedures_replay_both_rules_on_the_same_runs(tmp_path, monkeypatch):
    """A run that settles at 20,000 iterations and never narrows further: the former rule (band only) stops
    it at its first full window with the last value, the shipped one reports the window's mean; both read
    their wall times from the same clock (100 iterations a second)."""
    import numpy as np

    cfd_cost = _script("cfd_cost")
    monkeypatch.setattr(cfd_cost, "OUT", tmp_path / "cfd_cost")
    it = np.arange(10, 100_001, 10)
    cd = 0.05 + 0.004 * np.exp(-it / 2500) + 1e-5 * np.sin(2 * np.pi * it / 700)
    summary = cfd_cost.write_procedures([_history("naca0012-template", cd)], ["--shapes", "1"])
    assert summary["runs"] == 1 and summary["capped_old"] == summary["capped_new"] == 0
    row = __import__("json").loads((tmp_path / "cfd_cost.json").read_text())["runs"][0]
    assert row["half"] == "choice" and row["reference_Cd"] == pytest.approx(0.05, rel=1e-4)
    for tag in ("old", "new"):
        assert row[f"{tag}_wall_s"] == pytest.approx(row[f"{tag}_iterations"] / 100, abs=0.1)
        assert abs(row[f"{tag}_err_%"]) < 0.5
    assert (tmp_path / "cfd_cost.md").read_text().count("| naca0012-template |") == 1


def test_procedures_add_the_nearest_sample_start_beside_the_replays(tmp_path, monkeypatch):
    """A ``--nearest`` run of 12,000 iterations beside the same reference: its measured wall time, its wall
    time at the reference's pace (the reference clock at 12,000 iterations), its error and verdict."""
    import numpy as np

    cfd_cost = _script("cfd_cost")
    monkeypatch.setattr(cfd_cost, "OUT", tmp_path / "cfd_cost")
    it = np.arange(10, 100_001, 10)
    cd = 0.05 + 0.004 * np.exp(-it / 2500) + 1e-5 * np.sin(2 * np.pi * it / 700)
    near = {"name": "naca0012-template", "iterations": 12_000, "status": "converged", "wall_s": 240.0,
            "Cd": 0.05 * 1.001, "start": "naca:0015", "start_rms_c": 2e-3}  # fmt: skip
    summary = cfd_cost.write_procedures([_history("naca0012-template", cd)], ["--nearest"], {"naca0012-template": near})
    row = __import__("json").loads((tmp_path / "cfd_cost.json").read_text())["runs"][0]
    assert row["seq_wall_at_ref_pace_s"] == pytest.approx(120.0) and row["seq_wall_s"] == 240.0
    assert row["seq_err_%"] == pytest.approx(0.1, abs=0.01) and row["seq_verdict"] == "converged"
    assert summary["seq_runs"] == 1 and summary["within_target_seq"] == 1 and summary["capped_seq"] == 0
    assert summary["median_wall_ratio_seq_at_ref_pace"] == pytest.approx(120.0 / row["old_wall_s"], rel=1e-2)
    text = (tmp_path / "cfd_cost.md").read_text()
    assert "nearest-sample start" in text and "| naca:0015 |" in text


def test_sequencing_half_template_is_a_quarter_of_coarse():
    from aero_opt.mesh.templates import build_template

    half, coarse = _script("sequencing").half_template(), build_template("coarse")
    assert len(half.surface) == len(coarse.surface) // 2 and 0.2 < half.n_cells / coarse.n_cells < 0.3
    assert np.abs(half.vertices[:, :2]).max() == pytest.approx(np.abs(coarse.vertices[:, :2]).max(), rel=0.02)


def test_cfd_descent_moves_mirrored_bump_pairs_that_thicken_both_sides():
    """benchmarks/cfd_descent.py: one unit direction per bump pair of every stacked set, the latent code
    fixed; on a symmetric outline the pair's surface move is mirror-symmetric and thickens both sides."""
    from types import SimpleNamespace

    from aero_opt.airfoils.naca import naca
    from aero_opt.representation.surface_modes import bump_basis, parse_bumps

    directions = _script("cfd_descent").symmetric_directions
    stack = parse_bumps([{"count": 3, "centres": [0.2, 0.8]}, {"count": 2, "centres": [0.96, 0.99], "scale": 0.01}], "b")
    design = SimpleNamespace(latent_dim=4, n_modes=stack.n_modes)
    dirs, names = directions(design, stack.sets)
    assert len(dirs) == 5 and names[0] == "set 1 x=0.200" and names[4] == "set 2 x=0.990"
    for d in dirs:
        assert d.shape == (4 + 10,) and np.linalg.norm(d) == pytest.approx(1.0) and not d[:4].any()
    assert dirs[1][4 + 1] > 0 > dirs[1][4 + 3 + 1] and dirs[4][4 + 6 + 1] > 0 > dirs[4][4 + 6 + 2 + 1]
    upper = naca("0012", n_points=101).coords[:51][::-1]  # trailing edge to leading edge
    outline = np.concatenate([upper, upper[-2:0:-1] * [1.0, -1.0]])  # then the mirrored lower side back
    basis = bump_basis(outline, 50, stack)  # (modes, S, 2)
    for d in dirs:
        move = np.tensordot(d[4:], basis, axes=1)[:, 1]  # (S,) y moves
        up, low = move[1:50], move[51:][::-1]  # the same x stations, trailing edge first
        assert np.allclose(up, -low) and up.max() > 0 and (up >= 0).all()


def test_cfd_descent_central_where_slack_and_projected_where_blocked():
    """benchmarks/cfd_descent.py: a slack pair's derivative is the central difference over the two measured
    moves, a blocked pair's the forward one; the step thins only slack pairs and thickens a blocked pair only
    where that lowers Cd; a failed run's pair does not move."""
    m = _script("cfd_descent")
    assert m.pair_gradient(0.02, (0.024, 0.002), (0.018, 0.001)) == pytest.approx(0.006 / 0.003)
    assert m.pair_gradient(0.02, (0.024, 0.002), None) == pytest.approx(2.0)
    c = m.projected_components([2.0, 2.0, -1.0, -1.0, np.nan], [True, False, True, False, True])
    assert c.tolist() == [-2.0, 0.0, 1.0, 1.0, 0.0]


def test_cfd_descent_pair_verdicts():
    """A pair whose every move raises Cd beyond half the incumbent's band is a minimum along it; a move below
    it is a descent; anything else stays within the band (a failed inward run is left out)."""
    v = _script("cfd_descent").pair_verdict
    assert v(0.02, 0.0006, {"cd": 0.025, "cd_inwards": 0.03}) == "minimum"
    assert v(0.02, 0.0006, {"cd": 0.025, "cd_inwards": 0.019}) == "descent"
    assert v(0.02, 0.0006, {"cd": 0.0203, "cd_inwards": 0.0198}) == "within band"
    assert v(0.02, 0.0006, {"cd": 0.025, "cd_inwards": float("nan")}) == "minimum"


def test_reference_spread_is_the_range_of_the_last_four_window_means():
    """A run that settles has no spread; one whose last four 9,000-iteration windows sit 0.10, 0.11, 0.09 and
    0.10 count above a level has a spread of 0.02 count (the windows' extremes). The target is 0.5 % of the
    reference or 0.5 count, whichever is larger."""
    import numpy as np

    stop_rules = _script("stop_rules")
    flat = _history("flat", np.full(10_000, 0.05))
    assert stop_rules.reference_spread(flat) == pytest.approx(0.0, abs=1e-12)
    offsets = np.repeat([0.0, 1.0, 1.1, 0.9, 1.0], 900) * 1e-5  # the last four windows of 900 kept values each
    stepped = _history("stepped", 1e-4 + offsets)
    assert stop_rules.reference_spread(stepped) == pytest.approx(0.2e-5, rel=1e-6)
    assert stop_rules.target(1e-4) == pytest.approx(0.5e-4) and stop_rules.target(0.05) == pytest.approx(2.5e-4)
    assert stop_rules.reference_spread(_history("short", np.full(100, 0.05))) == 0.0


def test_surrogate_at_designs_scores_the_stored_optima_and_marks_what_trained_on_them():
    """benchmarks/surrogate_at_designs.py on the shipped bounding-batch store: only settled runs of the study's
    optimised shapes count; the fine-tuned GCNN trained on the first round's, the shipped one on none of them."""
    mod = _script("surrogate_at_designs")
    store = ROOT / "data" / "batch-bounding.sqlite"
    samples = mod.design_samples(store, "batch-bounding")
    assert samples and all("@batch-bounding-optimized-" in s.key and s.status in mod.SETTLED for s in samples)
    assert not any("round2" in s.key for s in samples)
    shipped, tuned = mod.errors("default", samples), mod.errors(str(ROOT / "surrogates/gcnn/weights/coarse.pt"), samples)
    assert shipped["trained_on"] == 0 and tuned["trained_on"] == len(samples)
    for e in (shipped, tuned):
        err = 1e4 * (np.array(e["pred"]) - np.array([s.cd for s in samples]))
        assert e["err_counts"] == pytest.approx(list(err)) and e["mae_counts"] == pytest.approx(np.mean(np.abs(err)))


def _batch_row(spec: str, initial: float, optimum: float, status: str = "converged", protrusion: float = 0.0) -> dict:
    return {"spec": spec, "cd_cfd_initial": initial, "cd_cfd_optimized": optimum, "cd_optimized": optimum,
            "feasible": True, "outline_protrusion": protrusion, "cfd": {"optimized": {"status": status}}}  # fmt: skip


def test_batch_rounds_incumbent_is_the_best_valid_round_and_waits_for_every_round():
    """benchmarks/batch_rounds.py: the incumbent keeps the lower valid optimum of the rounds; an optimum that
    leaves its outline or whose run did not settle never counts; the incumbent's median waits for all rounds."""
    mod = _script("batch_rounds")
    r1 = [_batch_row("a", 0.1, 0.06), _batch_row("b", 0.2, 0.1), _batch_row("c", 0.1, 0.09)]
    r2 = [_batch_row("a", 0.1, 0.05), _batch_row("b", 0.2, 0.05, protrusion=2e-4), _batch_row("c", 0.1, 0.01, status="max_iter")]
    e = mod.combine([r1, r2])
    assert [x["best_round"] for x in e] == [2, 1, 1]
    assert [x["best_change"] for x in e] == pytest.approx([-0.5, -0.5, -0.1])
    med = mod.medians(e, 2)
    assert med["round 1"] == (pytest.approx(-0.4), 3) and med["round 2"] == (pytest.approx(-0.5), 1)
    assert med["incumbent"] == (pytest.approx(-0.5), 3)
    assert mod.medians(mod.combine([r1, r2[:2]]), 2)["incumbent"][0] is None  # round 2 has not finished "c"
    with pytest.raises(ValueError, match="b: round 2's initial Cd"):
        mod.combine([r1, [_batch_row("b", 0.3, 0.1)]])


def test_containing_reach_designs_contain_naca0012_and_close_at_the_trailing_edge(tmp_path):
    """benchmarks/containing_reach.py: every envelope design is feasible for ADODG case 1 by construction."""
    from aero_opt.airfoils.naca import thickness

    mod = _script("containing_reach")
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, 801)))
    for name, params in mod.DESIGNS.items():
        t = mod.half_thickness(x, *params)
        assert np.all(t >= thickness(x, 0.12) - 1e-12), name
        assert abs(t[-1]) < 1e-9 and abs(t[0]) < 1e-5, name
        assert np.abs(np.diff(t)).max() < 2e-3, name  # continuous (801 points: no step)
        x1, x2, h, _ = params
        assert t[x < x1 - 0.05] == pytest.approx(thickness(x[x < x1 - 0.05], 0.12), abs=1e-3)  # NACA ahead of x1
        assert float(np.interp(x2, x, t)) >= h  # the envelope's height at x2
    mod.write_design("r0", mod.DESIGNS["r0"], tmp_path / "r0.dat")
    pts = np.loadtxt(tmp_path / "r0.dat", skiprows=1)
    assert pts.shape == (241, 2) and pts[0, 0] == pytest.approx(1.0) and pts[120, 0] == pytest.approx(0.0)
    assert mod.containment_violation(pts) <= 1e-12  # the written outline itself contains NACA 0012
    naca = thickness(x, 0.12)
    for name, variant in mod.FLAGSHIP_VARIANTS.items():
        t = mod.flagship_half_thickness(x, variant)
        assert np.all(t >= naca) and t[0] == 0.0, name
    mean, nole = (mod.flagship_half_thickness(x, mod.FLAGSHIP_VARIANTS[k]) for k in ("f-mean", "f-nole"))
    assert np.array_equal(nole[x <= 0.15], naca[x <= 0.15]) and np.allclose(nole[x >= 0.25], mean[x >= 0.25], atol=1e-15)
    assert mean[np.searchsorted(x, 0.01)] > naca[np.searchsorted(x, 0.01)] + 0.003  # the optimum's blunter nose
    cycle = {"status": "oscillating", "reason": "limit cycle: Cd 0.01738 +- 6.17e-04 over the last 9000 iterations"}
    assert mod._band(cycle) == pytest.approx(6.17e-4)  # a record made before run_one stored its band
    assert mod._band({**cycle, "cd_band": 1.3e-3}) == pytest.approx(6.5e-4)  # the stored range wins
    capped = {"status": "max_iter", "reason": "iteration cap reached (capped); Cd range over the last 9000 iterations "
                                              "1.88e-04 (mean 0.0185)"}  # fmt: skip
    assert mod._band(capped) == pytest.approx(0.94e-4)
    assert mod._band({"status": "converged", "cd_band": 2e-4, "reason": "Cd settled: mean of the last 9000 iterations"}) is None
    fine = np.sort(np.concatenate([mod.DESIGN_X, 0.5 * (mod.DESIGN_X[1:] + mod.DESIGN_X[:-1])]))
    at_nodes = np.isin(fine, mod.DESIGN_X)
    for name in ("f-le125-s05", "f-le125-s05-a11"):  # smoothed designs are the same wherever they are evaluated
        variant = mod.FLAGSHIP_VARIANTS[name]
        assert np.array_equal(mod.flagship_half_thickness(fine, variant)[at_nodes],
                              mod.flagship_half_thickness(mod.DESIGN_X, variant)), name


def test_containing_bumps_run_one_keeps_the_band_and_reads_a_kept_run_back(tmp_path, monkeypatch):
    """benchmarks/containing_bumps.py: a run's record holds its Cd band (the range over the stop rule's last
    window), which containing_reach halves; a second call reads the record instead of running again."""
    from aero_opt.cfd.result import CFDResult, CFDStatus

    mod = _script("containing_bumps")
    calls = []

    def fake(name, spec, init, controls=None):
        calls.append(name)
        r = CFDResult(CFDStatus.OSCILLATING, "euler", {}, cd=0.0174, cl=1e-4, cd_band=1.24e-3, iterations=41_000,
                      reason="limit cycle: Cd 0.01740 +- 6.20e-04 over the last 9000 iterations")  # fmt: skip
        return r, np.zeros((4, 2))

    monkeypatch.setattr(mod, "simulate", fake)
    rec = mod.run_one("d", "naca:0012", tmp_path, None)
    assert rec["cd_band"] == pytest.approx(1.24e-3) and json.loads((tmp_path / "d.json").read_text()) == rec
    assert _script("containing_reach")._band(rec) == pytest.approx(6.2e-4)
    assert mod.run_one("d", "naca:0012", tmp_path, None) == rec and calls == ["d"]


def test_make_run_checks_the_flagship_targets_on_its_summary():
    mr = _script("make_run")
    summary = {"cd_cfd_initial": 0.0486, "cd_cfd_optimized": 0.0144, "cl_cfd_initial": 1.8e-4, "outline_protrusion": 0.0,
               "cfd": {"optimized": {"status": "oscillating", "cd_band": 1.2e-4}},
               "constraints": {"bounding": {"holds": True}}}  # fmt: skip
    rows = {r["target"].split(" (")[0]: r for r in mr.checks(summary, study_seconds=700)}
    assert all(r["met"] for r in rows.values())
    assert rows["OpenFOAM Cd cut on `coarse`"]["measured"].startswith("70.4 % (0.04860 -> 0.01440, oscillating, +-6.0e-05)")
    worse = {**summary, "cd_cfd_optimized": 0.0150, "cl_cfd_initial": -0.0076, "outline_protrusion": 3e-4,
             "constraints": {"bounding": {"holds": False}}}  # fmt: skip
    assert [r["met"] for r in mr.checks(worse, study_seconds=901)] == [False] * 5
    text = mr.markdown({"flags": "", "commit": "abc", "make_seconds": 900, "study_seconds": 840, "install_seconds": 60,
                        "checks": mr.checks(worse, 901)})  # fmt: skip
    assert text.startswith("# `make run` from a fresh clone\n\nCommand: `.venv/bin/python benchmarks/make_run.py`")
    assert text.count("| **no** |") == 5 and "| initial NACA 0012 \\|Cl\\| |" in text


def test_cfd_dataset_scores_stored_cp_against_stored_cd_by_basis():
    """A unit-chord flat-bottomed box with Cp 1 on its front face and 0 elsewhere integrates to Cd = height:
    a sample whose stored Cd is that is 0 counts off, one 2 counts off is 2; the basis comes from the reason."""
    import numpy as np

    from aero_opt.cfd.store import Sample

    box = np.array([[1.0, 0.0], [1.0, 0.1], [0.0, 0.1], [0.0, 0.0]])  # counter-clockwise; front face x = 0
    cp = np.array([0.0, 0.0, 1.0, 1.0])
    rows = [Sample(key=k, spec=k, source="t", status=st, conditions={"alpha": 0.0}, template="coarse", cd=cd,
                   surface=box, cp=cp, reason=reason)
            for k, st, cd, reason in (("a", "converged", 0.1, "Cd settled"), ("b", "oscillating", 0.1002, "limit cycle; Cp: mean"),
                                      ("c", "max_iter", 0.5, "capped"))]  # fmt: skip
    out = _script("cfd_dataset").cp_consistency(rows)
    assert out == {"converged / last iteration": {"n": 1, "median_abs_count": 0.0},
                   "oscillating / window mean": {"n": 1, "median_abs_count": 2.0}}
