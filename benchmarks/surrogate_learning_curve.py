"""GCNN learning curve: held-out Cd error against the number of CFD training samples.

Each model is the shipped GCNN config (``surrogates/gcnn/configs/default.yaml``) with ``max_samples: N``
(the first N converged samples by finish time; 20 % of them held out by key hash). All models are
scored on one common holdout, the held-out samples of the largest N: the hash split keeps each of
those out of every smaller model's training set too. A power law MAE = a * n_train^-b fitted to the
points says how many training samples the 20-count target would take at this rate.

    .venv/bin/python benchmarks/surrogate_learning_curve.py --sizes 43 57 90 109 [--cache runs/learning-curve]

A model missing from ``CACHE/gcnn-N/model.pt`` is trained (``aero-opt train-surrogate``, resumable);
``--reuse N=PATH`` takes an existing checkpoint instead, after checking that its config is the
shipped one and that it saw exactly the first N converged samples.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from aero_opt.checkpoint import load_checkpoint

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
CONFIG = ROOT / "surrogates/gcnn/configs/default.yaml"


def _config_for(n: int) -> dict:
    import yaml

    raw = yaml.safe_load(CONFIG.read_text())
    raw.pop("ensemble", None)  # the curve of one network: the shared settings of an ensemble config
    raw["max_samples"] = n
    return raw


def _same_config(model: Path, n: int) -> bool:

    from surrogates.gcnn.training import SurrogateTrainConfig, config_differences, saw_first_n

    ck = load_checkpoint(model, map_location="cpu")
    want = SurrogateTrainConfig.from_dict(_config_for(n), "learning curve")
    # max_samples itself may read 0 (all) for a model trained when the dataset held exactly n: the keys decide
    diffs = config_differences(ck.get("config", {}), want, ignore=("device", "threads", "checkpoint_every", "data", "max_samples"))
    return not diffs and saw_first_n(ck, ROOT / want.data, n)


def ensure_model(n: int, cache: Path, reuse: dict[int, Path]) -> Path:
    import yaml

    model = cache / f"gcnn-{n}" / "model.pt"
    if model.is_file():
        return model
    model.parent.mkdir(parents=True, exist_ok=True)
    if n in reuse:
        if not _same_config(reuse[n], n):
            raise SystemExit(f"{reuse[n]}: not {CONFIG.name} trained on the first {n} converged samples")
        shutil.copyfile(reuse[n], model)
        return model
    cfg = cache / f"gcnn-{n}.yaml"
    cfg.write_text(yaml.safe_dump(_config_for(n)))
    subprocess.run([str(ROOT / ".venv/bin/aero-opt"), "train-surrogate", str(cfg), "--out", str(model.parent)], check=True)
    return model


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=int, default=[43, 57, 90, 109])
    ap.add_argument("--cache", default="runs/learning-curve")
    ap.add_argument("--reuse", nargs="*", default=[], help="N=PATH: an existing checkpoint for size N")
    ap.add_argument("--data", default="data/cfd-dataset-r20.sqlite")
    ap.add_argument("--out", default="benchmarks/results/surrogate_learning_curve")
    ap.add_argument("--target", type=float, default=20.0, help="Cd MAE target in drag counts")
    args = ap.parse_args()


    from aero_opt.cfd.store import SampleStore
    from surrogates.gcnn.report import _metrics, evaluate_model

    reuse = {int(k): Path(v) for k, v in (r.split("=", 1) for r in args.reuse)}
    sizes = sorted(set(args.sizes))
    models = {n: ensure_model(n, ROOT / args.cache, reuse) for n in sizes}
    ck = load_checkpoint(models[sizes[-1]], map_location="cpu")
    holdout = set(ck["data"]["holdout_keys"])
    with SampleStore(ROOT / args.data, readonly=True) as store:
        samples = [s for s in store.samples(status="converged") if s.key in holdout]
    cd, cl, cp = np.array([s.cd for s in samples]), np.array([s.cl for s in samples]), np.stack([s.cp for s in samples])
    rows = []
    for n in sizes:
        c = load_checkpoint(models[n], map_location="cpu")["data"]
        assert not holdout & set(c["train_keys"]), f"gcnn-{n} trained on a common holdout sample"
        r = evaluate_model(models[n], samples)
        m = _metrics(r["cd"], r["cl"], r["cp"], cd, cl, cp)
        rows.append({"max_samples": n, "n_train": len(c["train_keys"]), "cd_mae_counts": m["cd_mae_counts"],
                     "cd_max_err_counts": m["cd_max_err_counts"], "cd_r2": m["cd_r2"], "cl_mae": m["cl_mae"]})  # fmt: skip
    x, y = np.log([r["n_train"] for r in rows]), np.log([r["cd_mae_counts"] for r in rows])
    b, a = np.polyfit(x, y, 1)  # log MAE = a + b log n
    need = float(np.exp((np.log(args.target) - a) / b)) if b < 0 else float("nan")
    lines = ["# GCNN learning curve (held-out Cd error vs training samples)", "",
             f"Command: `.venv/bin/python benchmarks/surrogate_learning_curve.py {' '.join(sys.argv[1:])}` (a reused "
             "checkpoint was checked to be this config trained on exactly the first N samples; without `--reuse` "
             "each model is trained)", "",
             f"Every model: `{CONFIG.relative_to(ROOT)}` with `max_samples: N`. Common holdout: the {len(samples)} held-out "
             f"samples of N = {sizes[-1]} (Cd {cd.min():.4f}-{cd.max():.4f}); none is in any model's training set.", "",
             "| max_samples | training samples | Cd MAE (counts) | Cd max err (counts) | Cd R^2 | Cl MAE |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        lines.append(f"| {r['max_samples']} | {r['n_train']} | {r['cd_mae_counts']:.1f} | {r['cd_max_err_counts']:.1f} | "
                     f"{r['cd_r2']:.3f} | {r['cl_mae']:.4f} |")  # fmt: skip
    lines += ["", f"Power-law fit: MAE = {np.exp(a):.0f} * n_train^{b:.2f} drag counts. At this rate the {args.target:g}-count "
              f"target needs about {need:.0f} training samples ({need / 0.8:.0f} converged samples with the 20 % holdout). "
              "A fit to a few points of one seed: a rough guide, not a promise.", ""]  # fmt: skip
    out = ROOT / args.out
    out.parent.mkdir(parents=True, exist_ok=True)
    Path(f"{out}.md").write_text("\n".join(lines))
    Path(f"{out}.json").write_text(json.dumps({"rows": rows, "fit": {"a": float(np.exp(a)), "b": float(b)},
                                               "target_counts": args.target, "n_train_needed": need,
                                               "n_holdout": len(samples)}, indent=2) + "\n")  # fmt: skip
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
