"""Real OpenFOAM runs: Euler on the coarse template, forced failures, a killed batch, dask."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from aero_opt.cfd.conditions import EulerConditions, RansConditions, SolverControls
from aero_opt.cfd.executor import CFDJob, run_batch
from aero_opt.cfd.result import CFDStatus
from aero_opt.cfd.runner import run_cfd
from aero_opt.cfd.store import SampleStore

pytestmark = pytest.mark.usefixtures("openfoam")

# ADODG case 1 (NACA 0012, Mach 0.85, alpha 0, inviscid): Cd about 0.047 on fine meshes; this project's
# C-meshes give 0.049-0.050 (benchmarks/results/cfd_validation.md). The band allows for the coarse mesh's
# discretisation error and the stop rule.
CD_REF = 0.047
CD_BAND = (0.040, 0.060)
# The dataset's stop rule (aero_opt/samples/configs/default.yaml), on top of Euler's defaults.
SHIPPED_RULE = {"min_iter": 9000, "drift_tol": 0.002, "cycle_after": 40000, "trend_tol": 0.001}


@pytest.mark.slow
def test_euler_from_uniform_flow_settles_in_the_reference_band(templates, tmp_path):
    """The whole run from uniform flow on ``coarse-half`` (3,360 cells; about 19,000 iterations, 140 s on one
    core) under the dataset's rule: a settled verdict, Cd in the band, no lift, stagnation at the nose."""
    mesh = templates["coarse-half"]
    conditions = EulerConditions()
    controls = SolverControls(**{**asdict(conditions.default_controls()), **SHIPPED_RULE})
    r = run_cfd(mesh, conditions, controls, case_dir=tmp_path / "case", keep_case="never")
    assert r.status == CFDStatus.CONVERGED, (r.reason, r.log_tail)
    assert r.iterations < controls.max_iter
    assert CD_BAND[0] < r.cd < CD_BAND[1], r.cd
    assert abs(r.cl) < 5e-3  # symmetric section at alpha 0
    assert r.cp.shape == (len(mesh.surface),)
    # Stagnation at the leading edge: Cp = ((1 + 0.2 M^2)^3.5 - 1) / (0.7 M^2) = 1.19 at Mach 0.85.
    le = int(np.argmin(mesh.surface_points()[:, 0]))
    assert r.cp[le] == pytest.approx(1.19, abs=0.08)
    assert "1912" in r.openfoam
    assert not (tmp_path / "case").exists()


def test_settled_run_reports_the_window_mean_of_the_wall_pressure(templates, tmp_path):
    """A run stopped early in its transient (600 iterations, window 300, a loose band): Cp is the mean of
    the wall pressure sampled every 50 iterations over the window, not the last iteration's. Known answers:
    the last sample is the final field at the wall faces' owner cells exactly, and, the pressure force being
    linear in p, the pressure integral of the mean Cp moves from the last one's by what the forceCoeffs Cd
    moves at the same iterations (to the vertex integral's discretisation)."""
    import torch

    from aero_opt.cfd.foam_files import read_internal_field, time_dirs
    from aero_opt.cfd.runner import wall_face_values_to_vertices
    from aero_opt.cfd.wall_probes import EVERY, read_probes
    from aero_opt.mesh.polymesh import extrude
    from surrogates.forces import pressure_force_coefficients

    mesh, cond = templates["coarse-half"], EulerConditions()
    ctl = SolverControls(max_iter=600, min_iter=600, window=300, cd_tol=0.5, write_interval=600)
    r = run_cfd(mesh, cond, ctl, case_dir=tmp_path / "case", keep_case="always")
    assert r.status == CFDStatus.CONVERGED and r.iterations == 600, (r.reason, r.log_tail)
    assert r.cp_basis == f"mean of {300 // EVERY} samples over the last 300 iterations"
    it, p_wall = read_probes(tmp_path / "case")
    np.testing.assert_array_equal(it, np.arange(EVERY, 601, EVERY))
    owners = extrude(mesh).side_faces("airfoil")[1]
    final = read_internal_field(time_dirs(tmp_path / "case")[-1][1] / "p", mesh.n_cells)[owners]
    np.testing.assert_allclose(p_wall[-1], final, rtol=1e-8)
    surface = torch.tensor(mesh.vertices[mesh.surface])[None]

    def integral(p_faces):
        cp = (wall_face_values_to_vertices(mesh, p_faces) - cond.p_inf) / cond.dynamic_pressure
        return float(pressure_force_coefficients(surface, torch.tensor(cp)[None])[0][0])

    assert integral(p_wall[it > 300].mean(axis=0)) == pytest.approx(float(pressure_force_coefficients(
        surface, torch.tensor(r.cp)[None])[0][0]), rel=1e-9)  # fmt: skip
    cd = np.asarray(r.history["Cd"])
    moved_fc = cd[(it[it > 300] - 1).astype(int)].mean() - cd[-1]
    moved_cp = integral(p_wall[it > 300].mean(axis=0)) - integral(p_wall[-1])
    assert abs(moved_fc) > 2e-4  # the transient still moves Cd over the window
    assert moved_cp == pytest.approx(moved_fc, rel=0.1)


def test_wall_time_limit_is_a_failed_result(templates, tmp_path):
    ctl = SolverControls(max_iter=100_000, min_iter=100, window=100, cd_tol=1e-9, wall_time=2.0)
    r = run_cfd(templates["coarse"], EulerConditions(), ctl, case_dir=tmp_path / "case")
    assert r.status == CFDStatus.FAILED and "wall-time limit" in r.reason
    assert (tmp_path / "case" / "log.solver").exists()  # kept for inspection
    with SampleStore(tmp_path / "s.sqlite") as store:
        store.put_result("timeout", r)
        assert store.result("timeout").status == CFDStatus.FAILED


def test_broken_mesh_is_a_failed_result(templates, tmp_path):
    mesh = templates["tri-coarse"]
    v = mesh.vertices.copy()
    inner = np.flatnonzero(mesh.movable)[10:40]
    v[inner] = v[inner][::-1]  # scramble: folded cells
    r = run_cfd(mesh.with_vertices(v), EulerConditions(), case_dir=tmp_path / "case")
    assert r.status == CFDStatus.FAILED and "checkMesh" in r.reason


def test_rans_short_run(templates, tmp_path):
    ctl = SolverControls(max_iter=60, min_iter=50, window=10, cd_tol=1e-9)
    r = run_cfd(templates["coarse"], RansConditions(alpha=4.0), ctl, case_dir=tmp_path / "c", keep_case="never")
    assert r.status == CFDStatus.MAX_ITER and r.iterations == 60 and np.isfinite(r.cd)
    assert "Cd range over the last 10 iterations" in r.reason  # says how far from settled it was
    assert "Ux" in r.residuals and len(r.residuals["Ux"]) == 60


def _jobs(n):
    return [CFDJob("template:tri-coarse", "euler", {"alpha": 0.1 * k}, {"max_iter": 300, "min_iter": 300,
            "window": 10, "cd_tol": 1e-12}, key=f"job{k:02d}") for k in range(n)]  # fmt: skip


def test_batch_survives_kill_9(tmp_path):
    jobs = tmp_path / "jobs.txt"
    jobs.write_text("".join(f"template:tri-coarse alpha={0.1 * k:.1f} max_iter=300 id=job{k:02d}\n" for k in range(20)))
    db = tmp_path / "cfd.sqlite"
    cmd = [sys.executable, "-m", "aero_opt.cli.main", "cfd-batch", str(jobs), "--case", "euler", "--workers", "2", "--db", str(db)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    n_before = 0
    while time.time() < deadline:
        time.sleep(0.5)
        if db.exists():
            try:
                with sqlite3.connect(db) as con:
                    n_before = con.execute("SELECT COUNT(*) FROM samples").fetchone()[0]
            except sqlite3.OperationalError:
                continue
            if n_before >= 5:
                break
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 5 <= n_before < 20, n_before
    with sqlite3.connect(db) as con:
        before = dict(con.execute("SELECT key, finished_at FROM samples").fetchall())
    assert subprocess.run(cmd, capture_output=True, text=True, timeout=600).returncode == 0
    with sqlite3.connect(db) as con:
        after = dict(con.execute("SELECT key, finished_at FROM samples").fetchall())
        statuses = {s for (s,) in con.execute("SELECT status FROM samples")}
    assert len(after) == 20
    assert all(after[k] == t for k, t in before.items())  # finished results untouched
    assert statuses <= {"converged", "max_iter"}


def test_dask_local_cluster(tmp_path):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client, SampleStore(tmp_path / "d.sqlite") as store:
            counts = run_batch(_jobs(4), store, scheduler=client, progress=False)
            assert counts == {"done": 4, "failed": 0, "skipped": 0}
            assert run_batch(_jobs(4), store, scheduler=client, progress=False)["skipped"] == 4
            assert json.loads(store.result("job01").to_json())["conditions"]["alpha"] == pytest.approx(0.1)


def test_cli_cfd_writes_outputs(tmp_path, capsys):
    from aero_opt.cli.main import main

    out = tmp_path / "run"
    assert main(["cfd", "template:tri-coarse", "--case", "euler", "--max-iter", "300", "--out", str(out)]) == 0
    for name in ("result.json", "forces.csv", "cp.png", "flow.vtu"):
        assert (out / name).stat().st_size > 0, name
    assert not (out / "case").exists()
    res = json.loads((out / "result.json").read_text())
    assert res["status"] == "max_iter" and res["iterations"] == 300 and len(res["cp"]) == 60
    assert "Cd = " in capsys.readouterr().out
    assert main(["cfd", "naca:0012", "--out", str(out)]) == 2


def _descendants(pid: int) -> set[int]:
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = subprocess.run(["ps", "-o", "pid=", "--ppid", str(p)], capture_output=True, text=True).stdout.split()
        for k in map(int, kids):
            if k not in out:
                out.add(k)
                todo.append(k)
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split()[2] != "Z"


def test_killed_batch_leaves_no_solver_running(tmp_path):
    """kill -9 of the batch process (only it, not its group) also ends its workers and their solvers."""
    jobs = tmp_path / "jobs.txt"
    jobs.write_text("".join(f"template:tri-coarse alpha={k}.0 max_iter=200000 min_iter=200000 id=long{k}\n" for k in range(2)))
    cmd = [sys.executable, "-m", "aero_opt.cli.main", "cfd-batch", str(jobs), "--case", "euler", "--workers", "2",
           "--db", str(tmp_path / "cfd.sqlite")]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline, solvers = time.time() + 120, set()
    while time.time() < deadline and not solvers:
        time.sleep(0.5)
        solvers = {p for p in _descendants(proc.pid) if "rhoCentralFoam" in _cmdline(p)}
    assert solvers, "no solver started"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 20
    while time.time() < deadline and any(_alive(p) for p in solvers):
        time.sleep(0.5)
    left = [p for p in solvers if _alive(p)]
    for p in left:
        os.kill(p, signal.SIGKILL)
    assert not left, f"solver processes {left} outlived the killed batch"


def test_cli_cfd_batch_on_a_dask_scheduler_address(tmp_path):
    """`cfd-batch --scheduler tcp://...` runs the list on a dask.distributed scheduler the test starts."""
    from distributed import LocalCluster

    jobs = tmp_path / "jobs.txt"
    jobs.write_text("".join(f"template:tri-coarse alpha={0.2 * k:.1f} max_iter=300 id=sch{k}\n" for k in range(3)))
    db = tmp_path / "s.sqlite"
    cmd = [sys.executable, "-m", "aero_opt.cli.main", "cfd-batch", str(jobs), "--case", "euler", "--db", str(db)]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        proc = subprocess.run([*cmd, "--scheduler", cluster.scheduler_address], capture_output=True, text=True,
                              timeout=600, cwd=tmp_path)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert "3 jobs: 3 done, 0 failed, 0 already in" in proc.stdout
        with SampleStore(db) as store:
            assert json.loads(store.result("sch2").to_json())["conditions"]["alpha"] == pytest.approx(0.4)
        again = subprocess.run([*cmd, "--scheduler", cluster.scheduler_address], capture_output=True, text=True,
                               timeout=300, cwd=tmp_path)  # fmt: skip
        assert "0 done, 0 failed, 3 already in" in again.stdout, again.stderr[-2000:]
    bad = subprocess.run([*cmd, "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True, timeout=300,
                         cwd=tmp_path)  # fmt: skip
    last = bad.stderr.strip().splitlines()[-1]
    assert bad.returncode == 2 and bad.stderr.count("aero-opt: error") == 1, bad.stderr[-2000:]
    assert last.startswith("aero-opt: error: --scheduler tcp://127.0.0.1:9: cannot reach the dask scheduler")
