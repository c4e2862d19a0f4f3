"""The report stage: an airfoil's ``cp.png``, ``summary.md`` and ``summary.json`` from its optimisation and
CFD runs, and a batch's table."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aero_opt.io_utils import atomic_write_text
from aero_opt.study.context import StudyContext
from aero_opt.study.schema import StudyConfig, conditions_record

CONTAIN_TOL = 1e-4  # chords: an optimum "contains" an outline that leaves it by no more (ADODG case 1's tolerance)


def finish_airfoil(ctx: StudyContext, folder: Path, stage: dict, runs: tuple | None, others: dict | None = None) -> dict:
    """Add the CFD runs ``(initial, optimised)`` (or none), and those on other templates ``{template: (initial,
    optimised)}``, to the stage record; write ``cp.png``, ``summary.md`` and, last, ``summary.json``. Returns the row."""
    from aero_opt.surrogate.plot import plot_cp_curves

    cfg, row = ctx.cfg, dict(stage["row"])
    row.setdefault("surrogate", cfg.surrogate)
    s0, s1 = stage["s0"], stage["s1"]
    curves = [(f"initial, {cfg.surrogate}", s0, stage["cp0"]), (f"optimised, {cfg.surrogate}", s1, stage["cp1"])]
    if runs is not None:
        r0, r1 = runs
        row["cfd"] = {"initial": r0.summary(), "optimized": r1.summary()}
        row["cd_cfd_initial"] = r0.cd if r0.ok else None
        row["cd_cfd_optimized"] = r1.cd if r1.ok else None
        row["cl_cfd_initial"], row["cl_cfd_optimized"] = (r0.cl if r0.ok else None), (r1.cl if r1.ok else None)
        if r0.ok:
            curves.append(("initial, OpenFOAM", s0, np.asarray(r0.cp)))
        if r1.ok:
            curves.append(("optimised, OpenFOAM", s1, np.asarray(r1.cp)))
    if others:
        row["cfd_templates"] = {t: {"initial": a.summary(), "optimized": b.summary(), "cd_initial": a.cd if a.ok else None,
                                    "cd_optimized": b.cd if b.ok else None} for t, (a, b) in others.items()}  # fmt: skip
    plot_cp_curves(curves, folder / "cp.png", title=f"{cfg.name}: {row['spec']}")
    atomic_write_text(folder / "summary.md", airfoil_markdown(cfg, row, stage["constraint_table"]))
    atomic_write_text(folder / "summary.json", json.dumps(row, indent=2) + "\n")
    for name in ("optimized.json", "optimized.npz"):
        (folder / name).unlink(missing_ok=True)
    return row


def _pct(a, b) -> str:
    return f"{100 * (b - a) / a:+.1f} %" if (a and b is not None) else "n/a"


def _design_space(cfg: StudyConfig) -> str:
    base = f"representation `{cfg.model}` on `{cfg.template}` ({cfg.baseline} baseline" + (", symmetric)" if cfg.symmetric else ")")
    if cfg.bumps is None:
        return base
    each = "; ".join(f"{b.count} per side, centres {b.centres[0]:g}-{b.centres[1]:g} x/c, width {b.width:g}, "
                     f"{b.scale:g} c per unit" for b in cfg.bumps.sets)  # fmt: skip
    return f"{base} plus {cfg.bumps.n_modes} Hicks-Henne bump modes ({each})"


def _feasible(r: dict) -> str:
    """A start's ``feasible`` cell: ``no (mesh fails checkMesh)`` for a feasible optimum whose CFD mesh fails
    the mesh checks."""
    if not r["feasible"]:
        return "no"
    return "no (mesh fails checkMesh)" if r.get("mesh_ok") is False else "yes"


def _reused(c: dict) -> str:
    """`` (read from STORE)`` for a CFD run that ``verify.store`` gave back (its wall time is the stored run's)."""
    from aero_opt.study.verify import REUSED

    tail = c.get("log_tail") or ""
    return f" (read from {tail.removeprefix(REUSED).split(' (sample ')[0]})" if tail.startswith(REUSED) else ""


def _command(cfg: StudyConfig) -> str:
    return f"Command: `aero-opt run {cfg.source}`."


def airfoil_markdown(cfg: StudyConfig, row: dict, constraint_table: str) -> str:
    if row["status"] == "evaluated":  # a saved start kept as it is (starts.region 0) won
        how = f"The optimum is a saved start taken as it is (no {cfg.optimizer.algorithm} steps: starts.region 0)."
    else:
        how = (f"Optimiser {row['algorithm']}: {row['status']} after {row['iterations']} iterations in {row['seconds']:.2f} s "
               f"({row['message']}).")
    lines = [f"# {cfg.name}: {row['spec']}", "", _command(cfg), "",
             f"{how} Surrogate `{cfg.surrogate}` ({row.get('surrogate_checkpoint') or 'no checkpoint'}), "
             f"conditions {conditions_record(cfg.conditions)}, objective `{cfg.objective}`. Design space: {_design_space(cfg)}.", "",
             "| | initial | optimised | change |", "|---|---|---|---|",
             f"| Cd (surrogate) | {row['cd_initial']:.5f} | {row['cd_optimized']:.5f} | {_pct(row['cd_initial'], row['cd_optimized'])} |",
             f"| Cl (surrogate) | {row['cl_initial']:.4f} | {row['cl_optimized']:.4f} | |"]  # fmt: skip
    if cfg.verify.solver == "openfoam":
        c0, c1 = row["cd_cfd_initial"], row["cd_cfd_optimized"]
        f = lambda v: f"{v:.5f}" if v is not None else "failed"  # noqa: E731
        lines.append(f"| Cd (OpenFOAM) | {f(c0)} | {f(c1)} | {_pct(c0, c1)} |")
        for t, c in row.get("cfd_templates", {}).items():
            lines.append(f"| Cd (OpenFOAM, template `{t}`) | {f(c['cd_initial'])} | {f(c['cd_optimized'])} | "
                         f"{_pct(c['cd_initial'], c['cd_optimized'])} |")  # fmt: skip
        for k in ("initial", "optimized"):
            c = row["cfd"][k]
            lines.append(f"\nOpenFOAM {k}: {c['status']} ({c['reason']}), {c['iterations']} iterations, {c['wall_time']:.0f} s"
                         f"{_reused(c)}.")  # fmt: skip
        for t, c in row.get("cfd_templates", {}).items():
            for k in ("initial", "optimized"):
                lines.append(f"\nOpenFOAM {k} on `{t}` (the outline re-meshed, started from the `{cfg.template}` solution): "
                             f"{c[k]['status']} ({c[k]['reason']}), {c[k]['iterations']} iterations, {c[k]['wall_time']:.0f} s"
                             f"{_reused(c[k])}.")  # fmt: skip
    if row.get("outline_protrusion") is not None:
        lines.append(f"\nThe initial airfoil's outline (2,000 points) leaves the optimised shape by at most "
                     f"{row['outline_protrusion']:.1e} c.")  # fmt: skip
    lines += [f"\n**Warning:** {w}." for w in row.get("warnings", [])]
    lines += ["", "## Constraints", "", "```", constraint_table, "```", ""]
    if row.get("starts"):
        lines += ["## Starts", "",
                  f"{len(row['starts'])} starts ({_starts_origin(cfg.starts)}); "
                  f"the best feasible one, **{row['start']}**, is the optimum above (`starts.png`).", "",
                  f"| start | {cfg.objective} (surrogate) | Cd (surrogate) | max constraint value | feasible | s |",
                  "|---|---|---|---|---|---|"]  # fmt: skip
        for r in row["starts"]:
            mark = "**" if r["start"] == row["start"] else ""
            lines.append(f"| {mark}{r['start']}{mark} | {r['objective']:.5f} | {r['cd']:.5f} | {r['max_violation']:.2e} "
                         f"| {_feasible(r)} | {r['seconds']:.1f} |")  # fmt: skip
        lines.append("")
    return "\n".join(lines)


def batch_markdown(cfg: StudyConfig, rows: list[dict], total: int | None = None) -> str:
    """The batch's table and totals; ``total``: the batch's size where ``rows`` are the airfoils finished so far."""
    head = f"# {cfg.name}: {len(rows)} airfoils"
    if total is not None and total != len(rows):
        todo = [s for s in cfg.initial if s not in {r["spec"] for r in rows}]
        head = (f"# {cfg.name}: {len(rows)} of {total} airfoils finished\n\nNot run yet: {', '.join(todo)} "
                f"(rerunning the study resumes it).")  # fmt: skip
    lines = [head, "", _command(cfg), "",
             "| airfoil | Cd init (sur.) | Cd opt (sur.) | change | Cd init (CFD) | Cd opt (CFD) | change | feasible "
             "| outline out (c) | s |",
             "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip

    def cfd(r: dict, which: str) -> str:
        v = r.get(f"cd_cfd_{which}")
        mark = " *" if _capped(r, which) else (" ~" if _status(r, which) == "oscillating" else "")
        return "-" if v is None else f"{v:.5f}{mark}"

    for r in rows:
        lines.append(f"| {r['spec']} | {r['cd_initial']:.5f} | {r['cd_optimized']:.5f} | {_pct(r['cd_initial'], r['cd_optimized'])} "
                     f"| {cfd(r, 'initial')} | {cfd(r, 'optimized')} | {_pct(r.get('cd_cfd_initial'), r.get('cd_cfd_optimized'))} "
                     f"| {'yes' if r['feasible'] else 'no'} | {_protrusion(r)} | {r['seconds']:.1f} |")  # fmt: skip
    lines += ["", *_batch_totals(rows)]
    ids = sorted({str(r.get("surrogate_checkpoint")) for r in rows})
    if len(ids) > 1:  # resumed across a retrain of the shipped surrogate: say which rows used which
        lines += ["", "The rows used more than one surrogate checkpoint:", ""]
        lines += [f"- {i}: {', '.join(r['spec'] for r in rows if str(r.get('surrogate_checkpoint')) == i)}" for i in ids]
    return "\n".join(lines) + "\n"


def _protrusion(row: dict) -> str:
    """How far the initial outline leaves the row's optimum (chords), ``-`` where the study did not measure it."""
    v = row.get("outline_protrusion")
    return "-" if v is None else ("0" if v == 0 else f"{v:.1e}")


def run_settled(row: dict, which: str) -> bool:
    """Whether the row's ``which`` CFD run gave a Cd that stands: converged, or a limit cycle (its mean)."""
    return _status(row, which) in ("converged", "oscillating") and row.get(f"cd_cfd_{which}") is not None


def _status(row: dict, which: str) -> str | None:
    """How the row's ``which`` (initial/optimized) CFD run ended (None without CFD)."""
    return (row.get("cfd") or {}).get(which, {}).get("status")


def _capped(row: dict, which: str) -> bool:
    """Whether the row's ``which`` (initial/optimized) CFD run stopped at the iteration cap."""
    return _status(row, which) == "max_iter"


def _batch_totals(rows: list[dict]) -> list[str]:
    """Median relative Cd change (surrogate and CFD), how many airfoils CFD confirms as improved, and
    a note on runs that hit the iteration cap (their Cd is the last value, marked ``*``) or ended in a
    limit cycle (marked ``~``)."""
    sur = [(r["cd_optimized"] - r["cd_initial"]) / r["cd_initial"] for r in rows]
    both = [r for r in rows if r.get("cd_cfd_initial") and r.get("cd_cfd_optimized") is not None]
    out = [f"Median Cd change, surrogate: {100 * float(np.median(sur)):+.1f} % over {len(rows)} airfoils."]
    if both:
        cfd = [(r["cd_cfd_optimized"] - r["cd_cfd_initial"]) / r["cd_cfd_initial"] for r in both]
        better = sum(c < 0 for c in cfd)
        out.append(f"Median Cd change, OpenFOAM: {100 * float(np.median(cfd)):+.1f} % over {len(both)} airfoils; "
                   f"OpenFOAM confirms a lower Cd for {better} of {len(both)}.")  # fmt: skip
        settled = [r for r in both if run_settled(r, "initial") and run_settled(r, "optimized")]
        if settled and len(settled) < len(both):
            ver = [(r["cd_cfd_optimized"] - r["cd_cfd_initial"]) / r["cd_cfd_initial"] for r in settled]
            out.append(f"Median Cd change, OpenFOAM, over the {len(settled)} airfoils whose two runs both settled "
                       f"(converged or a limit cycle): {100 * float(np.median(ver)):+.1f} %.")  # fmt: skip
    failed = [r["spec"] for r in rows if r.get("cfd") and (r.get("cd_cfd_initial") is None or r.get("cd_cfd_optimized") is None)]
    if failed:
        out.append(f"No OpenFOAM Cd for {len(failed)} airfoil(s) (a run failed): {', '.join(failed)}.")
    measured = [r for r in rows if r.get("outline_protrusion") is not None]
    if measured:
        inside = sum(r["outline_protrusion"] <= CONTAIN_TOL for r in measured)
        out.append(f"{inside} of {len(measured)} optima contain their initial outline within {CONTAIN_TOL:.0e} c "
                   "(`outline out`: how far the outline's 2,000 points leave the optimum).")  # fmt: skip
    capped = sum(_capped(r, w) for r in rows for w in ("initial", "optimized"))
    if capped:
        out.append(f"`*` {capped} CFD run(s) reached the iteration cap without settling; their Cd is the last value.")
    cycles = sum(_status(r, w) == "oscillating" for r in rows for w in ("initial", "optimized"))
    if cycles:
        out.append(f"`~` {cycles} CFD run(s) ended in a limit cycle; their Cd is the mean over the window "
                   "(the band is `cd_band` in summary.json).")  # fmt: skip
    return out


def _starts_origin(st) -> str:
    """Where a multi-start study's starts come from, in words."""
    parts = ["the initial airfoil"] if st.initial else []
    if st.doe is not None:
        parts.append(f"a {st.doe} design of experiments around {'it' if st.initial else 'the initial airfoil'} (start1, ...)")
    if st.path is not None:
        within = (", each taken as it is" if st.region == 0 else
                  f", each optimised within {st.region:g} c of its own surface" if st.region else "")
        parts.append(f"the design vectors of `{st.path}` (from1, ...{within})")
    return ", ".join(parts)
