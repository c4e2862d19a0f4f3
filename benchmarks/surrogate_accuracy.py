"""Accuracy of the shipped GCNN surrogate on its test split, and of each ensemble member (the spread over seeds).

Command: `.venv/bin/python benchmarks/surrogate_accuracy.py [--model M --data DB --out DIR]` (writes
`benchmarks/results/surrogate_accuracy/` by default)

The test split is the checkpoint's ``holdout_keys``: with ``split: family`` whole shape families (a
design-of-experiments or optimised variant with its parent) that no model saw or was chosen on. The
validation split (``validation_keys``), on which settings are compared, is reported beside it in
``validation/``. Each member of the shipped ensemble is scored alone from the same checkpoint, so the
seeds' spread comes with the ensemble's figure. Needs only shipped files.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from aero_opt.checkpoint import load_checkpoint  # noqa: E402
from surrogates.gcnn.report import accuracy_report  # noqa: E402

COMMAND = ".venv/bin/python benchmarks/surrogate_accuracy.py"


def member_checkpoints(model: Path, folder: Path) -> list[Path]:
    """``folder/ensemble/model.pt`` (a copy of ``model``) and, for an ensemble, one single-network checkpoint
    per member, ``folder/member-<i> (seed <s>)/model.pt``, with the ensemble's data record."""
    ck = load_checkpoint(model)
    (folder / "ensemble").mkdir(parents=True)
    paths = [folder / "ensemble" / "model.pt"]
    shutil.copyfile(model, paths[0])
    for i, m in enumerate(ck.get("members", [])):
        sub = folder / f"member-{i} (seed {m['config'].get('seed', 0)})"
        sub.mkdir()
        single = {k: ck[k] for k in ("format", "conditions", "template", "n_vertices", "data")}
        single.update(network=m["network"], arch=m["arch"], net=m["net"], config=m["config"])
        torch.save(single, sub / "model.pt")
        paths.append(sub / "model.pt")
    return paths


def _relative(path: str) -> str:
    """``path`` relative to the repository when it lies inside it."""
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(ROOT / "surrogates/gcnn/weights/default.pt"))
    ap.add_argument("--data", default="data/cfd-dataset-r20.sqlite")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/surrogate_accuracy"))
    ap.add_argument("--baseline", action="append", default=[],
                    help="another model scored on the same samples, e.g. the checkpoint --model was tuned from "
                         "(repeatable; it must not have trained on them)")  # fmt: skip
    args = ap.parse_args()
    model = Path(args.model)
    ck = load_checkpoint(model)
    cfg = ck["config"]["ensemble"][0] if "ensemble" in ck["config"] else ck["config"]
    d = ck["data"]
    split = cfg.get("split", "key")
    extra = [(k, v) for k, v in (("model", args.model), ("data", args.data), ("out", args.out))
             if v != ap.get_default(k)] + [("baseline", b) for b in args.baseline]  # fmt: skip
    command = " ".join([COMMAND, *(f"--{k} {_relative(v)}" for k, v in extra)])
    moved = d.get("moved_seen_by_init", 0)
    shipped = model.resolve().is_relative_to(ROOT / "surrogates" / "gcnn" / "weights")
    which = "the shipped surrogate" if shipped else "the surrogate"
    preamble = (f"Command: `{command}`. Model `{model.relative_to(ROOT) if model.is_relative_to(ROOT) else model}` "
                f"({ck['network']}; {d['n_train']} training samples, split `{split}`: "
                f"{len(d['holdout_keys'])} test, {len(d.get('validation_keys', []))} validation"
                + (f"; {moved} held-out samples of families its initial weights had seen train instead" if moved else "")
                + f"). Rows below the floor: {which}, then each of its members alone (same checkpoint)"
                + (", then the baselines" if args.baseline else "") + ".")
    with tempfile.TemporaryDirectory() as tmp:
        paths = member_checkpoints(model, Path(tmp))
        for b in map(Path, args.baseline):
            if not b.is_file():
                ap.error(f"--baseline {b}: no such model file")
            sub = Path(tmp) / f"baseline {b.name}"
            sub.mkdir()
            shutil.copyfile(b, sub / "model.pt")
            paths.append(sub / "model.pt")
        out = Path(args.out)
        print(accuracy_report(paths, args.data, out, split="holdout", preamble=preamble))
        if len(d.get("validation_keys", [])) >= 2:  # one sample scores nothing
            print(accuracy_report(paths, args.data, out / "validation", split="validation", preamble=preamble))


if __name__ == "__main__":
    main()
