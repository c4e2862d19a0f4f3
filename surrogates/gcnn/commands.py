"""The GCNN's CLI commands, added to ``aero-opt`` through the ``aero_opt.commands`` entry-point group:
``train-surrogate`` and ``surrogate-report``."""

from __future__ import annotations

import argparse
from pathlib import Path


def _cmd_train_surrogate(args: argparse.Namespace) -> int:
    from surrogates.gcnn.trainer import GCNNTrainer

    model = GCNNTrainer().train(args.config, args.out, data=args.data, epochs=args.epochs or 0, jobs=args.jobs,
                                member=args.member, device=args.device, network=args.network)  # fmt: skip
    if model is None:
        print(f"member {args.member} done; the ensemble's model.pt is written once every member is "
              f"(train the others with --member, or run again without it)")  # fmt: skip
    else:
        print(f"wrote {model}")
    return 0


def _cmd_surrogate_report(args: argparse.Namespace) -> int:
    from surrogates.gcnn.report import accuracy_report

    path = accuracy_report([Path(m) for m in args.models], args.data, Path(args.out))
    print(f"wrote {path}")
    return 0


def add_parsers(sub) -> None:
    """Add the commands to ``aero-opt``'s subparsers ``sub``."""
    t = sub.add_parser("train-surrogate", help="train the GCNN pressure surrogate (or the MLP baseline) on a CFD dataset")
    t.add_argument("config", help="YAML, e.g. surrogates/gcnn/configs/default.yaml")
    t.add_argument("--out", required=True, help="output folder (checkpoints, history, model.pt)")
    t.add_argument("--data", default=None, help="override the config's dataset")
    t.add_argument("--epochs", type=int, default=None, help="override the config's epochs")
    t.add_argument("--network", choices=("gcnn", "mlp"), default=None)
    t.add_argument("--device", choices=("auto", "cpu", "cuda"), default=None)
    t.add_argument("--member", type=int, default=None,
                   help="ensemble configs: train only this member (0-based), e.g. one per process side by side")
    t.add_argument("--jobs", type=int, default=1,
                   help="ensemble configs: train this many members at once, one process each (default 1)")
    t.set_defaults(func=_cmd_train_surrogate)

    r = sub.add_parser("surrogate-report", help="accuracy of trained surrogates on the held-out CFD samples")
    r.add_argument("models", nargs="+", help="model.pt files (GCNN and baselines)")
    r.add_argument("--data", required=True, help="the CFD dataset")
    r.add_argument("--out", required=True, help="output folder (report .md/.json and Cp plots)")
    r.set_defaults(func=_cmd_surrogate_report)
