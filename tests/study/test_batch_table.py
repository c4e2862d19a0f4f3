"""The batch study's table: a run stopped by the iteration cap is marked, and the totals give the median
Cd change and how many airfoils OpenFOAM confirms as improved (paper Fig. 18 in numbers)."""

from __future__ import annotations

from aero_opt.study.report import batch_markdown as _batch_markdown
from aero_opt.study.schema import parse_study


def _row(spec, s0, s1, c0, c1, status1="converged"):
    return {"spec": spec, "cd_initial": s0, "cd_optimized": s1, "cd_cfd_initial": c0, "cd_cfd_optimized": c1,
            "feasible": True, "seconds": 1.0, "surrogate_checkpoint": "x",
            "cfd": {"initial": {"status": "converged"}, "optimized": {"status": status1}}}  # fmt: skip


def test_batch_table_marks_capped_runs_and_gives_medians():
    cfg = parse_study({"name": "b", "initial": ["naca:0012", "naca:2412"], "out": "o"}, source="t")
    rows = [_row("naca:0012", 0.05, 0.04, 0.050, 0.045), _row("naca:2412", 0.06, 0.03, 0.060, 0.066, "max_iter"),
            _row("naca:4412", 0.10, 0.09, 0.100, 0.080)]  # fmt: skip
    text = _batch_markdown(cfg, rows)
    assert "| 0.06600 * |" in text and "| 0.04500 |" in text
    assert "Median Cd change, surrogate: -20.0 % over 3 airfoils." in text
    assert "Median Cd change, OpenFOAM: -10.0 % over 3 airfoils; OpenFOAM confirms a lower Cd for 2 of 3." in text
    assert "`*` 1 CFD run(s) reached the iteration cap" in text


def test_batch_table_without_cfd_has_no_cfd_totals():
    cfg = parse_study({"name": "b", "initial": ["naca:0012", "naca:2412"], "out": "o"}, source="t")
    rows = [_row("naca:0012", 0.05, 0.04, None, None)]
    rows[0].pop("cfd")
    text = _batch_markdown(cfg, rows)
    assert "Median Cd change, surrogate: -20.0 %" in text and "OpenFOAM" not in text.split("\n\n")[-1]


def test_batch_table_gives_containment_and_the_median_over_settled_runs():
    cfg = parse_study({"name": "b", "initial": ["naca:0012", "naca:2412"], "out": "o"}, source="t")
    rows = [_row("naca:0012", 0.05, 0.04, 0.050, 0.045), _row("naca:2412", 0.06, 0.03, 0.060, 0.066, "max_iter"),
            _row("naca:4412", 0.10, 0.09, 0.100, 0.080), _row("naca:6412", 0.10, 0.09, 0.100, None, "failed")]  # fmt: skip
    for r, out in zip(rows, (0.0, 5e-5, 3e-4, 0.0)):
        r["outline_protrusion"] = out
    text = _batch_markdown(cfg, rows)
    assert "| yes | 0 | 1.0 |" in text and "| yes | 3.0e-04 | 1.0 |" in text
    # the capped naca:2412 (+10 %) drops out: the median of -10 % and -20 %
    assert "over the 2 airfoils whose two runs both settled (converged or a limit cycle): -15.0 %." in text
    assert "No OpenFOAM Cd for 1 airfoil(s) (a run failed): naca:6412." in text
    assert "3 of 4 optima contain their initial outline within 1e-04 c" in text


def test_report_so_far_tables_the_finished_airfoils_of_an_interrupted_batch(tmp_path, capsys):
    import json

    import pytest

    from aero_opt.cli.main import main
    from aero_opt.errors import ConfigError
    from aero_opt.study.context import slug
    from aero_opt.study.runner import report_so_far
    from aero_opt.study.schema import settings_stamp

    out = tmp_path / "b"
    raw = {"name": "b", "initial": ["naca:0012", "naca:2412", "naca:4412"], "out": str(out), "verify": {"solver": "none"}}
    cfg = parse_study(raw, source="t")
    with pytest.raises(ConfigError, match="no interrupted run"):
        report_so_far(cfg)
    work = tmp_path / "b.partial"
    work.mkdir()
    (work / "study.json").write_text(settings_stamp(cfg))
    for row in (_row("naca:0012", 0.05, 0.04, 0.050, 0.045), _row("naca:4412", 0.10, 0.09, 0.100, 0.080)):
        (work / slug(row["spec"])).mkdir()
        (work / slug(row["spec"]) / "summary.json").write_text(json.dumps(row))
    assert report_so_far(cfg) == work
    text = (work / "summary.md").read_text()
    assert text.startswith("# b: 2 of 3 airfoils finished\n\nNot run yet: naca:2412 (rerunning the study resumes it).")
    assert "Median Cd change, OpenFOAM: -15.0 % over 2 airfoils" in text and (work / "batch.png").is_file()
    assert json.loads((work / "summary.json").read_text())["finished"] == 2 and not out.exists()
    (work / "study.json").write_text(settings_stamp(parse_study({**raw, "seed": 5}, source="t")))
    with pytest.raises(ConfigError, match="another configuration"):
        report_so_far(cfg)
    study = tmp_path / "b.yaml"
    study.write_text(json.dumps({**raw, "seed": 5}))
    assert main(["run", str(study), "--so-far"]) == 0 and "b.partial/summary.md" in capsys.readouterr().out
    study.write_text(json.dumps({**raw, "initial": "naca:0012"}))
    assert main(["run", str(study), "--so-far"]) == 2 and "needs a batch" in capsys.readouterr().err
