"""The surrogates' Cd error where the designs go: on the optima of verified studies, against their OpenFOAM runs.

Command: `.venv/bin/python benchmarks/surrogate_at_designs.py` (writes `benchmarks/results/surrogate_at_designs.md`/`.json`)

A holdout of a dataset scores a surrogate on the shapes it was built from; an optimiser takes it where it is
worst. Here each surrogate predicts the Cd of the optimised shapes that studies found (the stored surfaces of
their verification runs, ``SPEC@STUDY-optimized-HASH``) and is compared with OpenFOAM's Cd (a limit cycle at its
mean). A surrogate that trained on a group's runs is marked so in that group's row: its error there is a fit,
not a prediction. The default compares the shipped GCNN with the one fine-tuned on the coarse template's
dataset on the bounding batch's two rounds (the second round's optima were found with the fine-tuned one).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from aero_opt.cfd.store import SampleStore  # noqa: E402
from aero_opt.checkpoint import load_checkpoint  # noqa: E402
from aero_opt.errors import ConfigError  # noqa: E402
from aero_opt.io_utils import atomic_write_text  # noqa: E402
from aero_opt.surrogate.base import FlowConditions  # noqa: E402
from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)
from surrogates.gcnn.surrogate import GCNNSurrogate  # noqa: E402

COMMAND = ".venv/bin/python benchmarks/surrogate_at_designs.py"
SETTLED = ("converged", "oscillating")


def design_samples(store: Path, study: str) -> list:
    """The settled OpenFOAM runs of ``study``'s optimised shapes in ``store`` (keys ``SPEC@STUDY-optimized-...``)."""
    with SampleStore(store, readonly=True) as st:
        return [s for s in st.samples(status=None) if s.status in SETTLED and f"@{study}-optimized-" in s.key]


def errors(model: str, samples: list) -> dict:
    """``model``'s Cd predictions on ``samples`` and their error against the CFD Cd, in counts (1e-4)."""
    sur = GCNNSurrogate(model, device="cpu")  # "default": the shipped checkpoint
    seen = set(load_checkpoint(sur.path, map_location="cpu").get("data", {}).get("train_keys", []))
    surf = torch.as_tensor(np.stack([s.surface for s in samples]), dtype=torch.float32)
    cond = FlowConditions(mach=float(samples[0].conditions["mach"]), alpha=float(samples[0].conditions["alpha"]))
    with torch.no_grad():
        pred = sur.predict(surf, cond).cd.numpy().astype(float)
    err = 1e4 * (pred - np.array([s.cd for s in samples]))
    return {"pred": pred.tolist(), "err_counts": err.tolist(), "mae_counts": float(np.mean(np.abs(err))),
            "median_abs_counts": float(np.median(np.abs(err))), "bias_counts": float(np.mean(err)),
            "trained_on": int(sum(s.key in seen for s in samples))}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default="data/batch-bounding.sqlite")
    ap.add_argument("--studies", nargs="+", default=["batch-bounding", "batch-bounding-round2"])
    ap.add_argument("--models", nargs="+", default=["default", "surrogates/gcnn/weights/coarse.pt"])
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/surrogate_at_designs"))
    args = ap.parse_args()
    if not Path(args.store).is_file():
        raise SystemExit(f"{args.store}: no such sample store")
    groups, per_sample = [], []
    for study in args.studies:
        samples = design_samples(Path(args.store), study)
        if not samples:
            print(f"{args.store}: no settled optimised runs of study {study!r} yet; skipped")
            continue
        for model in args.models:
            try:
                e = errors(model, samples)
            except ConfigError as exc:
                raise SystemExit(str(exc)) from None
            groups.append({"study": study, "model": model, "n": len(samples), **{k: v for k, v in e.items() if k not in ("pred", "err_counts")}})
            for s, p in zip(samples, e["pred"]):
                per_sample.append({"study": study, "airfoil": s.spec, "model": model, "cfd": s.cd, "status": s.status, "pred": p})
    if not groups:
        raise SystemExit("nothing to score")
    rows = [{"optima of": f"`{g['study']}`", "surrogate": f"`{g['model']}`", "n": g["n"],
             "Cd MAE (counts)": f"{g['mae_counts']:.1f}", "median abs. err": f"{g['median_abs_counts']:.1f}",
             "mean err (counts)": f"{g['bias_counts']:+.1f}",
             "trained on them": f"{g['trained_on']} of {g['n']}" if g["trained_on"] else "no"} for g in groups]  # fmt: skip
    airfoils = sorted({(r["study"], r["airfoil"]) for r in per_sample}, key=lambda t: (args.studies.index(t[0]), t[1]))
    detail = []
    for study, spec in airfoils:
        rs = [r for r in per_sample if r["study"] == study and r["airfoil"] == spec]
        row = {"optima of": f"`{study}`", "airfoil": spec, "CFD Cd": f"{rs[0]['cfd']:.5f}" + (" ~" if rs[0]["status"] == "oscillating" else "")}
        row.update({f"`{r['model']}`": f"{r['pred']:.5f}" for r in rs})
        detail.append(row)
    lines = ["# Surrogate Cd error at the designs", "", f"Command: `{COMMAND}`.", "",
             f"Store `{args.store}`: the settled OpenFOAM runs of each study's optimised shapes (`~`: a limit cycle, "
             "at its mean Cd). Errors are predicted minus CFD Cd, in counts (1e-4); a negative mean error predicts "
             "the designs better than they are. `trained on them`: that surrogate trained on those runs (a fit, not "
             "a prediction).", "",
             *table_lines(rows), "", "Per airfoil:", "", *table_lines(detail, missing="-"), ""]  # fmt: skip
    out = Path(args.out)
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines))
    atomic_write_text(out.with_suffix(".json"), json.dumps({"command": COMMAND, "store": args.store, "groups": groups,
                                                            "samples": per_sample}, indent=1))  # fmt: skip
    print(out.with_suffix(".md"))


if __name__ == "__main__":
    main()
