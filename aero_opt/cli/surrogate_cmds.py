"""CLI commands of CFD samples and surrogates: ``cfd-dataset``, ``merge-samples``, ``predict``.

A surrogate plug-in adds its own commands (the GCNN's ``train-surrogate`` and ``surrogate-report``) through
the ``aero_opt.commands`` entry-point group."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from aero_opt.errors import ConfigError


def _cmd_cfd_dataset(args: argparse.Namespace) -> int:
    from aero_opt.cfd.store import SampleStore
    from aero_opt.samples.build import DatasetConfig, build_dataset

    cfg = DatasetConfig.from_yaml(args.config)
    db = Path(args.db or cfg.db)
    if args.warm_start_only:
        from aero_opt.samples.build import warm_start_fields

        if not cfg.warm_start or cfg.case != "euler":
            raise ConfigError(f"{args.config}: --warm-start-only needs an Euler config with warm_start: true")
        path = warm_start_fields(cfg, db.with_suffix(".warmstart.npz"))
        print(f"{path}: the converged solution on template '{cfg.template}' (the start of every run on it)")
        return 0
    counts = build_dataset(cfg, db=db, workers=args.workers, scheduler=args.scheduler, limit=args.limit,
                           retry_failed=args.retry_failed)  # fmt: skip
    with SampleStore(db, readonly=True) as store:
        total = store.counts()
    print(f"this run: {counts}; {db} now holds {total}")
    return 0


def _cmd_merge_samples(args: argparse.Namespace) -> int:
    from aero_opt.cfd.store import SampleStore
    from aero_opt.samples.from_study import study_samples

    studies = {}
    for src in args.sources:
        if Path(src).is_dir():
            studies[src] = study_samples(src)  # checked (and decoded) before the dataset is touched
        elif not Path(src).is_file():
            raise ConfigError(f"{src}: no such CFD dataset or study folder")
    with SampleStore(args.db) as store:
        for src in args.sources:
            if src in studies:
                n = store.add_new(studies[src], source_prefix=args.source_prefix)
            else:
                n = store.merge_from(src, source_prefix=args.source_prefix)
            print(f"{src}: {n} new samples merged into {args.db}")
        print(f"{args.db} now holds {store.counts()}")
    return 0


def surrogate_options(args: argparse.Namespace) -> dict:
    """``--checkpoint`` as the surrogate's ``checkpoint`` option (a surrogate without one refuses it by name)."""
    return {"checkpoint": args.checkpoint} if args.checkpoint else {}


def _cmd_predict(args: argparse.Namespace) -> int:
    import time

    import numpy as np
    import torch

    from aero_opt.airfoils.sampling import random_points
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.io_utils import atomic_write_text
    from aero_opt.representation import EncodeSettings, load_representation
    from aero_opt.representation.registry import resolve_model
    from aero_opt.samples.openfoam import OpenFOAMEvaluator
    from aero_opt.surrogate import FlowConditions, build_surrogate
    from aero_opt.surrogate.plot import plot_cp_curves

    torch.set_num_threads(1)  # small graphs: one thread is fastest, and robust next to CFD
    surrogate = build_surrogate(args.surrogate, **surrogate_options(args))
    conditions = FlowConditions(mach=args.mach, alpha=args.alpha, reynolds=args.reynolds)
    if isinstance(surrogate, OpenFOAMEvaluator):
        template = args.template or surrogate.template_name
    else:
        template = args.template or surrogate.surface_template or "coarse"
    foil = load_airfoil(args.spec)
    if args.post == "outline":  # the template's surface on the airfoil's own outline: no encoding needed
        from aero_opt.mesh.templates import build_template
        from aero_opt.representation.outline import SurfaceMesher, surface_on_outline

        tpl = build_template(template)
        surface = surface_on_outline(foil, tpl)
        mesh = SurfaceMesher(tpl).mesh(surface) if isinstance(surrogate, OpenFOAMEvaluator) else None
        encode_seconds = 0.0
    else:
        model = load_representation(resolve_model(args.model, "--model"), template=template, device=args.device)
        enc = model.encode(random_points(foil, args.points, seed=0), EncodeSettings(init="nearest"))
        mesh, surface, encode_seconds = enc.mesh, enc.mesh.vertices[enc.mesh.surface], enc.seconds
    t0 = time.perf_counter()
    if isinstance(surrogate, OpenFOAMEvaluator):  # a whole mesh, not a rebuilt volume
        r = surrogate.predict_mesh(mesh, conditions)
        cd, cl, cp = r.cd, r.cl, np.asarray(r.cp)
        status = r.status.value
    else:
        pred = surrogate.predict(torch.as_tensor(surface), conditions)
        cd, cl, cp = float(pred.cd[0]), float(pred.cl[0]), pred.cp[0].detach().cpu().numpy()
        status = "ok"
    seconds = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"spec": args.spec, "surrogate": args.surrogate, "conditions": vars(conditions), "status": status,
              "cd": cd, "cl": cl, "seconds": seconds, "encode_seconds": encode_seconds, "template": template, "post": args.post,
              "surface": surface.tolist(), "cp": np.asarray(cp).tolist()}  # fmt: skip
    atomic_write_text(out / "result.json", json.dumps(result, indent=2) + "\n")
    if len(cp) == len(surface) and np.all(np.isfinite(cp)):
        plot_cp_curves([(args.surrogate, surface, cp)], out / "cp.png",
                       title=f"{args.spec}, {args.surrogate}: Cd = {cd:.5f}, Cl = {cl:.4f}")  # fmt: skip
    print(f"{args.spec} ({args.surrogate}, {status}): Cd = {cd:.6f}  Cl = {cl:.5f}  ({1e3 * seconds:.1f} ms)")
    print(f"wrote {out / 'result.json'}")
    return 0


def add_parsers(sub) -> None:
    from aero_opt.surrogate import surrogate_names

    d = sub.add_parser("cfd-dataset", help="build or grow the surrogate's CFD dataset (restartable, one SQLite row per run)")
    d.add_argument("config", help="YAML, e.g. aero_opt/samples/configs/default.yaml")
    d.add_argument("--db", default=None, help="SQLite dataset (default: the config's db)")
    d.add_argument("--workers", type=int, default=None, help="local worker processes (default: the config's)")
    d.add_argument("--scheduler", default=None, help="dask.distributed scheduler address to run on instead")
    d.add_argument("--limit", type=int, default=None, help="only the first N airfoils of the config")
    d.add_argument("--retry-failed", action="store_true",
                   help="run again the samples whose solver crashed or ran out of wall time (not checkMesh failures or iteration caps)")
    d.add_argument("--warm-start-only", action="store_true",
                   help="only compute the template's converged solution (DB.warmstart.npz; also the verify stage's start)")
    d.set_defaults(func=_cmd_cfd_dataset)

    m = sub.add_parser("merge-samples", help="copy CFD samples (an SBO loop's, or a verified study's runs) into a dataset; "
                       "a key or CFD case (latent code, template, conditions) already there is skipped")  # fmt: skip
    m.add_argument("sources", nargs="+", help="SQLite datasets, or finished study folders run with verify: openfoam")
    m.add_argument("--db", required=True, help="the dataset to add them to")
    m.add_argument("--source-prefix", default="", help="only samples whose source starts with this (e.g. sbo-)")
    m.set_defaults(func=_cmd_merge_samples)

    p = sub.add_parser("predict", help="encode an airfoil and predict Cd, Cl and surface Cp with a surrogate")
    p.add_argument("spec", help="naca:XXXX, uiuc:NAME or a .dat file")
    p.add_argument("--surrogate", choices=surrogate_names(), default="gcnn")
    p.add_argument("--checkpoint", default=None, help="the surrogate's checkpoint option (gcnn: a trained model.pt; default: the shipped one)")
    p.add_argument("--mach", type=float, default=0.85)
    p.add_argument("--alpha", type=float, default=0.0)
    p.add_argument("--reynolds", type=float, default=None, help="neuralfoil/rans: Reynolds number")
    p.add_argument("--template", default=None, help="template to decode on (default: the surrogate's)")
    p.add_argument("--model", default=None, help="auto-decoder: a shipped model's name or a model.pt (default: default)")
    p.add_argument("--post", choices=("outline", "latent"), default="outline",
                   help="outline (default): the template's surface on the airfoil's outline; latent: the decoded "
                        "surface of its encoding (the paper's)")  # fmt: skip
    p.add_argument("--points", type=int, default=200, help="latent: surface points sampled for the encoding")
    p.add_argument("--device", choices=("auto", "cpu", "cuda"), default="auto")
    p.add_argument("--out", required=True)
    p.set_defaults(func=_cmd_predict)
