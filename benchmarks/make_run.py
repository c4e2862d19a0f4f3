"""The Quickstart's flagship from a fresh clone: ``make run`` in a new clone of this repository, timed, and
the flagship's targets (ADODG case 1) checked on the summary it writes.

Command: `.venv/bin/python benchmarks/make_run.py [--commit REV] [--keep]`

The clone is of the committed tree at ``REV`` (default ``HEAD``): what a user gets, not the working tree.
``make run`` installs what is missing (the virtual environment, OpenFOAM) and runs
``aero-opt run studies/naca0012-bounding.yaml --force`` there; its wall time includes the install. The
targets are the design issue's: OpenFOAM Cd cut >= 70 % on ``coarse``, the initial NACA 0012's |Cl| <= 0.005,
the true NACA 0012 outline inside the optimum (protrusion <= 1e-4 c), the bounding constraint holding, the
study within 15 minutes. Writes ``benchmarks/results/make_run.md`` and ``.json``; ``--keep`` keeps the clone.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from aero_opt.io_utils import atomic_write_text  # noqa: E402
from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)

RESULTS = ROOT / "benchmarks" / "results"
STUDY_OUT = Path("runs/studies/naca0012-bounding")
COMMAND = ".venv/bin/python benchmarks/make_run.py"


def checks(summary: dict, study_seconds: float) -> list[dict]:
    """The flagship's targets on ``summary`` (its ``summary.json``): one row per target, with the measured
    value and whether it is met."""
    cut = 1 - summary["cd_cfd_optimized"] / summary["cd_cfd_initial"]
    opt = summary["cfd"]["optimized"]
    rows = [("OpenFOAM Cd cut on `coarse`", f"{100 * cut:.1f} % ({summary['cd_cfd_initial']:.5f} -> "
             f"{summary['cd_cfd_optimized']:.5f}, {opt['status']}, +-{(opt.get('cd_band') or 0) / 2:.1e})",
             ">= 70 %", cut >= 0.70),
            ("initial NACA 0012 \\|Cl\\|", f"{abs(summary['cl_cfd_initial']):.1e}", "<= 0.005",
             abs(summary["cl_cfd_initial"]) <= 0.005),
            ("true NACA 0012 outside the optimum", f"{summary['outline_protrusion']:.1e} c", "<= 1e-4 c",
             summary["outline_protrusion"] <= 1e-4),
            ("constraints hold", ", ".join(f"{k} {'yes' if v['holds'] else 'no'}" for k, v in summary["constraints"].items()),
             "all", all(v["holds"] for v in summary["constraints"].values())),
            ("study time (`aero-opt run`, after the install)", f"{study_seconds / 60:.1f} min", "<= 15 min",
             study_seconds <= 900)]  # fmt: skip
    return [{"target": t, "measured": m, "required": r, "met": bool(ok)} for t, m, r, ok in rows]


def markdown(record: dict) -> str:
    lines = ["# `make run` from a fresh clone", "", f"Command: `{COMMAND}{record['flags']}`", "",
             f"A new clone of commit `{record['commit']}`; `make run` took {record['make_seconds'] / 60:.1f} min "
             f"in all ({record['install_seconds'] / 60:.1f} min installing, {record['study_seconds'] / 60:.1f} min "
             "the flagship study) on this machine (2 cores; the two OpenFOAM runs go side by side).", "",
             *table_lines(record["checks"], ("target", "measured", "required", "met"),
                          lambda v: ("yes" if v else "**no**") if isinstance(v, bool) else str(v))]  # fmt: skip
    lines += ["", "`+-`: half the Cd range over the run's last 9,000 iterations (a limit cycle's band). `make run` wrote "
              "its summary into the clone's `runs/studies/naca0012-bounding/` (the clone is removed after; `--keep` "
              "keeps it); the same study with both shapes re-meshed on the finer `default` template is "
              "[`studies/naca0012-bounding/summary.md`](studies/naca0012-bounding/summary.md)."]  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", default="HEAD", help="the revision to clone (default HEAD)")
    ap.add_argument("--keep", action="store_true", help="keep the clone (its path is printed)")
    args = ap.parse_args()
    commit = subprocess.run(["git", "rev-parse", args.commit], cwd=ROOT, check=True, capture_output=True,
                            text=True).stdout.strip()  # fmt: skip
    clone = Path(tempfile.mkdtemp(prefix="aero-opt-clone-"))
    try:
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        subprocess.run(["git", "checkout", "-q", commit], cwd=clone, check=True)
        t0 = time.monotonic()
        log = clone / "make-run.log"
        with open(log, "w") as fh:
            proc = subprocess.run(["make", "run"], cwd=clone, stdout=fh, stderr=subprocess.STDOUT)
        make_seconds = time.monotonic() - t0
        if proc.returncode != 0:
            sys.exit(f"make run failed (exit {proc.returncode}); its log: {log}\n" + log.read_text()[-3000:])
        summary = json.loads((clone / STUDY_OUT / "summary.json").read_text())
        study_seconds = (clone / STUDY_OUT / "summary.json").stat().st_mtime - (clone / ".venv/.installed-stamp").stat().st_mtime
        study_seconds = min(study_seconds, make_seconds)
        record = {"commit": commit, "flags": f" --commit {args.commit}" if args.commit != "HEAD" else "",
                  "make_seconds": make_seconds, "study_seconds": study_seconds,
                  "install_seconds": make_seconds - study_seconds, "checks": checks(summary, study_seconds),
                  "cd_cfd_initial": summary["cd_cfd_initial"], "cd_cfd_optimized": summary["cd_cfd_optimized"],
                  "cfd_status": {k: v["status"] for k, v in summary["cfd"].items()}}  # fmt: skip
        atomic_write_text(RESULTS / "make_run.json", json.dumps(record, indent=2) + "\n")
        atomic_write_text(RESULTS / "make_run.md", markdown(record))
        print(markdown(record))
    finally:
        if args.keep:
            print(f"clone kept: {clone}")
        else:
            shutil.rmtree(clone, ignore_errors=True)


if __name__ == "__main__":
    main()
