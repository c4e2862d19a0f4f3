"""Run one OpenFOAM case to a settled Cd and collect the result.

The run is watched from Python: the forceCoeffs history is read while the
solver runs; when Cd has settled over the controls' window the case's
``controlDict`` is switched to ``stopAt writeNow`` (OpenFOAM re-reads it), so
the stop rule is the force history, not a fixed end time. NaN, a solver error,
a mesh that fails checkMesh or the wall-time limit give a ``failed`` result,
never an exception.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Literal

import numpy as np

from aero_opt.cfd.case import write_case
from aero_opt.cfd.conditions import Conditions, SolverControls
from aero_opt.cfd.convergence import assess, band_tolerance
from aero_opt.cfd.foam_files import (
    ForceCoefficientTail,
    openfoam_build,
    read_force_coefficients,
    read_internal_field,
    read_residuals,
    time_dirs,
    write_internal_field,
)
from aero_opt.cfd.result import CFDResult, CFDStatus
from aero_opt.cfd.wall_probes import window_mean
from aero_opt.errors import CFDError
from aero_opt.io_utils import atomic_write_text
from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import extrude
from aero_opt.openfoam_env import openfoam_available, openfoam_env, run_openfoam, with_parent_death_signal

SOLVERS = {"euler": "rhoCentralFoam", "rans": "simpleFoam"}
KeepCase = Literal["always", "on_failure", "never"]
_POLL_S = 2.0


def cd_settled(cd: np.ndarray, controls: SolverControls) -> bool:
    """True when the stop rule (:func:`aero_opt.cfd.convergence.assess`) says converged or oscillating."""
    return assess(cd, controls).settled


def surface_values(mesh: Mesh, cell_values: np.ndarray) -> np.ndarray:
    """Map a cell field to the airfoil surface vertices ``(S,)`` via the wall faces' owner cells.

    With zero-gradient pressure at the wall the owner-cell value is the wall-face
    value; each vertex takes the mean of its two wall faces.
    """
    return wall_face_values_to_vertices(mesh, cell_values[extrude(mesh).side_faces("airfoil")[1]])


def wall_face_values_to_vertices(mesh: Mesh, vals: np.ndarray) -> np.ndarray:
    """Values ``(F,)`` of the wall faces (``extrude(mesh).side_faces("airfoil")`` order) at the surface
    vertices ``(S,)``: each vertex takes the mean of its two wall faces."""
    faces, _ = extrude(mesh).side_faces("airfoil")
    acc = np.zeros(mesh.n_vertices)
    cnt = np.zeros(mesh.n_vertices)
    for col in (0, 1):
        np.add.at(acc, faces[:, col], vals)
        np.add.at(cnt, faces[:, col], 1)
    return acc[mesh.surface] / np.maximum(cnt[mesh.surface], 1)


def _set_stop_now(case: Path) -> None:
    """Switch the running case to ``stopAt writeNow``.

    The file is replaced atomically: the solver re-reads ``controlDict`` when its time stamp changes,
    and a plain rewrite (truncate, then write) let it read an empty file once ("problem while reading
    header for object controlDict ... at line 1"), failing a run that had already settled.
    """
    cd = case / "system" / "controlDict"
    text = re.sub(r"stopAt\s+\w+\s*;", "stopAt          writeNow;", cd.read_text(), count=1)
    atomic_write_text(cd, text)


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def _tail(path: Path, lines: int = 25) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return ""


def run_cfd(mesh: Mesh, conditions: Conditions, controls: SolverControls | None = None,
            case_dir: str | Path | None = None, keep_case: KeepCase = "on_failure",
            check_mesh: bool = True, progress=None, initial_fields: dict[str, np.ndarray] | None = None,
            return_fields: bool = False) -> CFDResult:  # fmt: skip
    """Run the ``conditions.case`` solver on ``mesh``.

    Args:
        mesh: The 2D mesh (template or decoded).
        conditions: :class:`EulerConditions` or :class:`RansConditions`.
        controls: Stop rule and resources (defaults per case).
        case_dir: Folder for the OpenFOAM case (a temporary one when ``None``).
        keep_case: Keep the case folder ``always``, only ``on_failure`` (default) or ``never``.
        check_mesh: Run checkMesh first and fail on a bad mesh.
        progress: Optional callable ``(iterations, cd)`` called while the solver runs.
        initial_fields: Optional warm start: cell fields by name (``U`` ``(C, 3)``, ``p``/``T`` ``(C,)``)
            written as the initial condition, e.g. a converged solution on a mesh of the same topology
            (every mesh decoded from one template shares its cell order).
        return_fields: Read the final cell fields of every initial-condition file into ``result.cell_fields``.

    Returns:
        A :class:`CFDResult`; ``status`` is ``failed`` with ``reason`` and ``log_tail`` on failure.
    """
    if not openfoam_available():
        raise CFDError("OpenFOAM is not installed: run 'apt-get install -y openfoam' (Debian's v1912 package)")
    controls = controls or conditions.default_controls()
    case = Path(case_dir) if case_dir is not None else Path(tempfile.mkdtemp(prefix=f"aero-opt-{conditions.case}-"))
    if case.exists() and any(case.iterdir()):
        shutil.rmtree(case)
    t0 = time.perf_counter()
    result = CFDResult(status=CFDStatus.FAILED, case=conditions.case, conditions=conditions.to_dict(),
                       n_proc=controls.n_proc, case_dir=str(case))  # fmt: skip
    try:
        _run(mesh, conditions, controls, case, result, check_mesh, progress, initial_fields, return_fields)
    except CFDError as exc:
        result.status, result.reason = CFDStatus.FAILED, str(exc)
    result.wall_time = time.perf_counter() - t0
    keep = keep_case == "always" or (keep_case == "on_failure" and not result.ok)
    if not keep:
        shutil.rmtree(case, ignore_errors=True)
        result.case_dir = None
    return result


def _run(mesh: Mesh, conditions: Conditions, controls: SolverControls, case: Path, result: CFDResult,
         check_mesh: bool, progress, initial_fields=None, return_fields=False) -> None:  # fmt: skip
    write_case(mesh, conditions, controls, case)
    for name, values in (initial_fields or {}).items():
        values = np.asarray(values)
        if not (case / "0" / name).is_file():
            raise CFDError(f"initial field '{name}' is not a field of the {conditions.case} case")
        if len(values) != mesh.n_cells:
            raise CFDError(f"initial field '{name}' has {len(values)} values but the mesh has {mesh.n_cells} cells")
        write_internal_field(case / "0" / name, values)
    if check_mesh:
        from aero_opt.mesh.checkmesh import parse_checkmesh

        report = parse_checkmesh(run_openfoam(["checkMesh"], case))
        if not report.mesh_ok:
            result.reason = (f"mesh fails checkMesh ({report.failed_checks} failed checks: E1={report.E1} "
                             f"E2={report.E2} E3={report.E3} E4={report.E4})")  # fmt: skip
            result.log_tail = "\n".join(report.text.splitlines()[-25:])
            return
    solver = SOLVERS[conditions.case]
    cmd = [solver, "-case", str(case)]
    if controls.n_proc > 1:
        run_openfoam(["decomposePar", "-force"], case)
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(controls.n_proc), solver,
               "-parallel", "-case", str(case)]  # fmt: skip
    log_path = case / "log.solver"
    start = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(with_parent_death_signal(cmd), stdout=log, stderr=subprocess.STDOUT, env=openfoam_env(),
                                start_new_session=True)  # fmt: skip
    stopped_by_us = False
    failure = ""
    tail = ForceCoefficientTail(case)
    try:
        while proc.poll() is None:
            time.sleep(_POLL_S)
            hist = tail.read()
            cd = hist.get("Cd", np.zeros(0))
            if progress is not None and len(cd):
                progress(len(cd), float(cd[-1]))
            if len(cd) and not np.all(np.isfinite(cd[-min(len(cd), 50):])):
                failure = f"Cd became NaN/inf at iteration {len(cd)}"
                _kill(proc)
                break
            if time.perf_counter() - start > controls.wall_time:
                failure = f"wall-time limit of {controls.wall_time:g} s reached at iteration {len(cd)}"
                _kill(proc)
                break
            if not stopped_by_us and (stop_verdict := assess(cd, controls)).settled:
                _set_stop_now(case)
                stopped_by_us = True
                stop_at = time.perf_counter()
            if stopped_by_us and time.perf_counter() - stop_at > 120:
                _kill(proc)  # did not pick up writeNow; the last written fields are used
                break
    finally:
        if proc.poll() is None:
            _kill(proc)
    log_text = log_path.read_text(errors="replace")
    result.openfoam = openfoam_build(log_text)
    result.log_tail = _tail(log_path)
    result.residuals = read_residuals(log_text)
    hist = read_force_coefficients(case)
    result.history = {k: v.tolist() for k, v in hist.items()}
    cd = hist.get("Cd", np.zeros(0))
    result.iterations = len(cd)
    if failure:
        result.reason = failure
        return
    crashed = "FOAM FATAL" in log_text or "sigFpe::sigHandler" in log_text or "Floating point exception (core" in log_text
    if proc.returncode not in (0, None) or crashed:
        result.reason = f"{solver} failed (exit code {proc.returncode})"
        return
    if not len(cd) or not np.isfinite(cd[-1]):
        result.reason = f"{solver} produced no finite force coefficients"
        return
    if controls.n_proc > 1:
        run_openfoam(["reconstructPar", "-latestTime"], case)
    times = [t for t in time_dirs(case) if t[0] > 0]
    if not times:
        result.reason = f"{solver} wrote no solution"
        return
    p = read_internal_field(times[-1][1] / "p", mesh.n_cells)
    if return_fields:
        result.cell_fields = {f.name: read_internal_field(times[-1][1] / f.name, mesh.n_cells)
                              for f in sorted((case / "0").iterdir()) if (times[-1][1] / f.name).is_file()}  # fmt: skip
    result.p_surface = surface_values(mesh, p)
    p_inf = getattr(conditions, "p_inf", 0.0)
    result.cp = (result.p_surface - p_inf) / conditions.dynamic_pressure
    cm = hist.get("CmPitch", hist.get("Cm", np.full(len(cd), np.nan)))
    result.cd, result.cl, result.cm = float(cd[-1]), float(hist["Cl"][-1]), float(cm[-1])
    residual_stop = "SIMPLE solution converged" in log_text
    verdict = assess(cd, controls)
    if stopped_by_us and not verdict.settled:
        verdict = stop_verdict  # the few iterations after writeNow do not undo the verdict that stopped it
    w = min(len(cd), controls.window)
    tail = cd[-w:]
    result.cd_band = float(np.ptp(tail))
    if residual_stop:
        result.status, result.reason = CFDStatus.CONVERGED, "residual control met"
    elif verdict.settled:
        # The answer of a settled run is the verdict's: the window's mean, a limit cycle's mean over whole
        # cycles (with the band), or the trend's projected final value; its surface pressure is the
        # window's mean too.
        result.cd, result.cl = float(verdict.cd), float(np.mean(np.asarray(hist["Cl"])[-w:]))
        mean = window_mean(case, len(cd), w, len(extrude(mesh).side_faces("airfoil")[1]))
        if mean is not None:
            result.p_surface = wall_face_values_to_vertices(mesh, mean[0])
            result.cp = (result.p_surface - p_inf) / conditions.dynamic_pressure
            result.cp_basis = f"mean of {mean[1]} samples over the last {w} iterations"
        how = {"window": f"mean of the last {w} iterations", "cycles": f"mean over whole cycles of the last {w} iterations",
               "trend": f"projected from the trend of the last {w} iterations (uncertain by {verdict.drift:.1e})"}[verdict.basis]  # fmt: skip
        if verdict.verdict == "converged":
            result.status, result.reason = CFDStatus.CONVERGED, f"Cd settled: {how}"
        else:
            result.status = CFDStatus.OSCILLATING
            result.reason = (f"limit cycle: Cd {result.cd:.5f} +- {result.cd_band / 2:.2e} over the last {w} "
                             f"iterations, its mean no longer moving ({how})")  # fmt: skip
        if result.cp_basis != "last iteration":
            result.reason += f"; Cp: {result.cp_basis}"
    else:
        result.status = CFDStatus.MAX_ITER
        result.reason = (f"iteration cap reached (capped); Cd range over the last {w} iterations {np.ptp(tail):.2e} "
                         f"(mean {np.mean(tail):.5f}, allowed {band_tolerance(float(np.mean(tail)), controls):.2e})")  # fmt: skip
