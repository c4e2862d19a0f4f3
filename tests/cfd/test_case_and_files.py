"""Case writing, conditions, readers and the stop rule (no OpenFOAM needed)."""

import math

import numpy as np
import pytest

from aero_opt.cfd.case import template_files, write_case
from aero_opt.cfd.conditions import EulerConditions, RansConditions, SolverControls, make_conditions
from aero_opt.cfd.executor import CFDJob, read_job_list
from aero_opt.cfd.foam_files import read_force_coefficients, read_internal_field, read_residuals
from aero_opt.cfd.result import CFDResult, CFDStatus
from aero_opt.cfd.runner import cd_settled, surface_values
from aero_opt.cfd.store import SampleStore
from aero_opt.errors import AeroOptError, CFDError, ConfigError


def test_euler_freestream_known_values():
    c = EulerConditions()
    # Shared OpenFOAM notes: U = 295.14 m/s and rho = 1.161205 kg/m^3 at Mach 0.85, 300 K, 1e5 Pa.
    assert c.u_inf == pytest.approx(295.14, abs=0.01)
    assert c.rho_inf == pytest.approx(1.161205, rel=1e-5)
    s = EulerConditions(alpha=2.0).substitutions()
    assert s["uy"] / s["ux"] == pytest.approx(math.tan(math.radians(2.0)))
    assert s["lift_x"] == pytest.approx(-math.sin(math.radians(2.0)))


def test_conditions_validation():
    with pytest.raises(ConfigError, match="Mach"):
        EulerConditions(mach=-1)
    with pytest.raises(ConfigError, match="unknown CFD case 'lbm'; choose one of: euler, rans"):
        make_conditions("lbm")
    with pytest.raises(ConfigError, match="unknown setting"):
        make_conditions("rans", mach=0.8)
    with pytest.raises(ConfigError, match="controls.max_iter"):
        SolverControls(max_iter=-3, min_iter=1, window=1, cd_tol=0.1)
    assert RansConditions(reynolds=2e5).substitutions()["nu"] == pytest.approx(5e-6)


@pytest.mark.parametrize("case", ["euler", "rans"])
def test_written_case_has_no_placeholders(tmp_path, templates, case):
    cond = make_conditions(case, alpha=4.0)
    write_case(templates["tri-coarse"], cond, cond.default_controls(), tmp_path / case)
    for rel in template_files(case):
        text = (tmp_path / case / rel).read_text()
        assert "@@" not in text, rel
    assert (tmp_path / case / "constant/polyMesh/faces").exists()
    cd = (tmp_path / case / "system/controlDict").read_text()
    assert "forceCoeffs" in cd and f"{math.cos(math.radians(4.0)):.12g}" in cd


def test_stop_rule():
    ctl = SolverControls(max_iter=100, min_iter=20, window=10, cd_tol=0.01)
    settled = np.concatenate([np.linspace(0.1, 0.05, 30), np.full(10, 0.05)])
    assert cd_settled(settled, ctl)
    assert not cd_settled(settled[:15], ctl)  # before min_iter
    wobbly = settled.copy()
    wobbly[-3] = 0.052
    assert not cd_settled(wobbly, ctl)


def test_stop_rule_absolute_floor_for_low_drag():
    # Cd 0.002 wobbling by half a drag count: 25 % relative, so only the absolute floor lets it settle
    low = np.concatenate([np.full(30, 0.003), 0.002 + 0.5e-4 * np.sin(np.arange(10))])
    rel = SolverControls(max_iter=100, min_iter=20, window=10, cd_tol=0.01)
    assert not cd_settled(low, rel)
    assert cd_settled(low, SolverControls(max_iter=100, min_iter=20, window=10, cd_tol=0.01, cd_abs_tol=1e-4))
    assert not cd_settled(low, SolverControls(max_iter=100, min_iter=20, window=10, cd_tol=0.01, cd_abs_tol=1e-5))
    assert EulerConditions.default_controls().cd_abs_tol == 1e-4  # one drag count
    with pytest.raises(ConfigError, match="cd_abs_tol"):
        SolverControls(max_iter=100, min_iter=20, window=10, cd_tol=0.01, cd_abs_tol=-1.0)


def test_read_fields_and_history(tmp_path):
    (tmp_path / "p").write_text("FoamFile{}\ninternalField   nonuniform List<scalar> \n3\n(\n1\n2.5\n-3e-2\n)\n;\n")
    assert np.allclose(read_internal_field(tmp_path / "p", 3), [1, 2.5, -0.03])
    (tmp_path / "U").write_text("internalField   nonuniform List<vector> 2((1 2 0) (3 4 0));\n".replace("2((", "2\n(\n(").replace(") (", ")\n(").replace("0));", "0)\n)\n;"))
    assert np.allclose(read_internal_field(tmp_path / "U", 2), [[1, 2, 0], [3, 4, 0]])
    (tmp_path / "T").write_text("internalField   uniform 300;\n")
    assert np.allclose(read_internal_field(tmp_path / "T", 4), 300)
    with pytest.raises(CFDError, match="cells"):
        read_internal_field(tmp_path / "p", 5)
    d = tmp_path / "postProcessing/forceCoeffs/0"
    d.mkdir(parents=True)
    (d / "coefficient.dat").write_text("# Force coefficients\n# Time\tCd\tCs\tCl\tCmRoll\tCmPitch\n"
                                       "1\t0.1\t0\t0.01\t0\t-0.02\n2\t0.09\t0\t0.011\t0\t-0.021\n3\t0.0")  # fmt: skip
    h = read_force_coefficients(tmp_path)
    assert np.allclose(h["Cd"], [0.1, 0.09]) and np.allclose(h["CmPitch"], [-0.02, -0.021])
    log = "Time = 1\nSolving for Ux, Initial residual = 0.5, x\nSolving for Ux, Initial residual = 0.1, x\nTime = 2\nSolving for Ux, Initial residual = 0.25, x\n"
    assert read_residuals(log) == {"Ux": [0.5, 0.25]}


def test_surface_values_average_adjacent_faces(templates):
    mesh = templates["tri-coarse"]
    cells = np.arange(mesh.n_cells, dtype=float)
    vals = surface_values(mesh, np.ones(mesh.n_cells))
    assert vals.shape == (len(mesh.surface),) and np.allclose(vals, 1.0)
    assert np.all(surface_values(mesh, cells) >= 0)


def test_store_round_trip_and_restart(tmp_path):
    r = CFDResult(status=CFDStatus.CONVERGED, case="euler", conditions={"mach": 0.85}, cd=0.05, cl=0.0, cm=0.0,
                  cp=np.array([0.1, -0.2]))  # fmt: skip
    with SampleStore(tmp_path / "s.sqlite") as s:
        s.put_result("a", r, template="coarse")
    with SampleStore(tmp_path / "s.sqlite") as s:
        assert s.keys() == {"a"}
        back = s.result("a")
        assert back.status == CFDStatus.CONVERGED and back.cd == 0.05 and np.allclose(back.cp, [0.1, -0.2])
        (smp,) = s.samples(status=None)  # the same record as a dataset sample
        assert smp.source == "cfd-batch" and smp.cd == 0.05 and smp.conditions == {"mach": 0.85}
    (tmp_path / "bad.sqlite").write_text("not a database at all" * 100)
    with pytest.raises(AeroOptError, match="bad.sqlite"):
        SampleStore(tmp_path / "bad.sqlite").keys()


def test_a_store_of_the_former_result_format_gains_its_runs(tmp_path):
    """A ``cfd-batch`` store written before the stores were one: its runs become samples, nothing is lost."""
    import sqlite3
    import time

    r = CFDResult(status=CFDStatus.MAX_ITER, case="euler", conditions={"mach": 0.8, "alpha": 1.0}, cd=0.07, cl=0.2,
                  cm=0.0, iterations=300)  # fmt: skip
    path = tmp_path / "old.sqlite"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE results (key TEXT PRIMARY KEY, status TEXT NOT NULL, cd REAL, cl REAL, cm REAL, "
                   "iterations INTEGER, wall_time REAL, finished_at REAL NOT NULL, result_json TEXT NOT NULL)")
        db.execute("INSERT INTO results VALUES (?,?,?,?,?,?,?,?,?)", ("job01", "max_iter", 0.07, 0.2, 0.0, 300, 1.0,
                                                                        time.time(), r.to_json()))  # fmt: skip
    with SampleStore(path) as s:
        assert s.keys() == {"job01"} and s.result("job01").iterations == 300
        assert s.samples(status="max_iter")[0].cl == 0.2
    with SampleStore(path) as s:  # opening again adds nothing twice
        assert len(s.samples(status=None)) == 1


def test_job_list(tmp_path):
    p = tmp_path / "jobs.txt"
    p.write_text("# comment\ntemplate:coarse alpha=1 id=a\ntemplate:coarse alpha=2 max_iter=100\n\n")
    jobs = read_job_list(p, "euler", {"mach": 0.8}, {})
    assert [j.key for j in jobs][0] == "a"
    assert jobs[1].conditions == {"mach": 0.8, "alpha": 2.0} and jobs[1].controls == {"max_iter": 100}
    assert CFDJob("m", "euler", {"alpha": 1}).key == CFDJob("m", "euler", {"alpha": 1}).key
    p.write_text("template:coarse alpha=x\n")
    with pytest.raises(ConfigError, match=r"jobs.txt:1: expected a number for alpha"):
        read_job_list(p, "euler", {}, {})


def test_missing_openfoam_gives_install_hint(monkeypatch, templates):
    from aero_opt.cfd.runner import run_cfd

    monkeypatch.setenv("PATH", "/nonexistent")
    monkeypatch.setenv("WM_PROJECT_DIR", "/nonexistent")
    with pytest.raises(CFDError, match="apt-get install -y openfoam"):
        run_cfd(templates["tri-coarse"], EulerConditions())


def test_latest_fields_skips_partial_time_folders(tmp_path):
    from aero_opt.cfd.foam_files import latest_fields

    assert latest_fields(tmp_path / "missing", ["p"], 3) is None
    for t, names in (("0", ("p", "T")), ("500", ("p", "T")), ("1000", ("p",))):  # 1000: killed while writing
        (tmp_path / t).mkdir()
        for n in names:
            (tmp_path / t / n).write_text(f"internalField   uniform {t}.5;\n")
    t, fields = latest_fields(tmp_path, ["p", "T"], 3)
    assert t == 500 and np.allclose(fields["p"], 500.5) and fields["T"].shape == (3,)
    assert latest_fields(tmp_path, ["U"], 3) is None  # time 0 never counts as a solution


def test_stop_now_replaces_control_dict_atomically(tmp_path):
    # the solver re-reads controlDict while it runs: it must never see the file truncated
    import os

    from aero_opt.cfd.runner import _set_stop_now

    (tmp_path / "system").mkdir()
    cd = tmp_path / "system" / "controlDict"
    cd.write_text("application rhoCentralFoam;\nstopAt          endTime;\nendTime 60000;\n")
    inode = os.stat(cd).st_ino
    _set_stop_now(tmp_path)
    assert "stopAt          writeNow;" in cd.read_text() and "endTime 60000;" in cd.read_text()
    assert os.stat(cd).st_ino != inode  # a new file renamed into place, not the old one rewritten
    assert sorted(p.name for p in (tmp_path / "system").iterdir()) == ["controlDict"]


def test_wall_probes_read_every_start_time_and_average_the_window(tmp_path, templates):
    """The probes file of each start time is read in order; the window's mean takes the samples in
    ``(last - window, last]``; a file that does not hold one probe per wall face is no answer."""
    from aero_opt.cfd.wall_probes import owner_centres, probes_function, read_probes, window_mean
    from aero_opt.mesh.polymesh import extrude

    for start, rows in (("0", [(50, 1.0, 2.0), (100, 3.0, 4.0)]), ("100", [(150, 5.0, 6.0), (200, 7.0, 8.0)])):
        folder = tmp_path / "postProcessing" / "wallProbes" / start
        folder.mkdir(parents=True)
        text = "# Probe 0 (0 0 0.05)\n# Probe 1 (1 0 0.05)\n#       Probe 0 1\n#        Time\n"
        folder.joinpath("p").write_text(text + "".join(f"{t} {a} {b}\n" for t, a, b in rows))
    it, values = read_probes(tmp_path)
    np.testing.assert_array_equal(it, [50, 100, 150, 200])
    mean, n = window_mean(tmp_path, 200, 100, 2)
    np.testing.assert_allclose(mean, [6.0, 7.0])
    assert n == 2 and window_mean(tmp_path, 200, 100, 3) is None and window_mean(tmp_path, 40, 30, 2) is None
    assert read_probes(tmp_path / "nothing")[0].size == 0
    mesh = templates["coarse-half"]
    centres = owner_centres(mesh)
    assert centres.shape == (len(extrude(mesh).side_faces("airfoil")[1]), 3)
    assert probes_function(mesh).count("\n            (") == len(centres)
