"""CLI commands of the optimisation layer: ``run`` (a study YAML) and ``sbo`` (the SBO loop)."""

from __future__ import annotations

import argparse
from dataclasses import replace


def _cmd_run(args: argparse.Namespace) -> int:
    from aero_opt.study.runner import run_study
    from aero_opt.study.schema import load_study

    cfg = load_study(args.study)
    if args.max_iter:
        cfg = replace(cfg, optimizer=replace(cfg.optimizer, max_iter=args.max_iter))
    if args.out:
        cfg = replace(cfg, out=args.out)
    if args.no_verify and cfg.verify.enabled:
        print(f"{cfg.source}: verify: {cfg.verify.solver} skipped (--no-verify): the surrogate's numbers only")
        cfg = replace(cfg, verify=replace(cfg.verify, solver="none"))
    if args.so_far:
        from aero_opt.study.runner import report_so_far

        print(f"wrote {report_so_far(cfg) / 'summary.md'}")
        return 0
    out = run_study(cfg, force=args.force)
    import json

    summary = out / "summary.json"
    data = json.loads(summary.read_text())
    rows = data["rows"] if "rows" in data else [data]
    for r in rows:
        cfd = ""
        if r.get("cd_cfd_initial") is not None or r.get("cd_cfd_optimized") is not None:
            f = lambda v: f"{v:.5f}" if v is not None else "failed"  # noqa: E731
            cfd = f"; OpenFOAM Cd {f(r['cd_cfd_initial'])} -> {f(r['cd_cfd_optimized'])}"
        print(f"{r['spec']}: surrogate Cd {r['cd_initial']:.5f} -> {r['cd_optimized']:.5f} "
              f"({r['algorithm']}, {r['iterations']} it, {r['seconds']:.1f} s){cfd}")  # fmt: skip
        for name, c in r["constraints"].items():
            print(f"  {name:<24} max c(x) = {c['max_value']:+.3e}  {'holds' if c['holds'] else 'VIOLATED'}")
        for w in r.get("warnings", []):
            print(f"  warning: {w}")
    print(f"wrote {out}")
    return 0


def _cmd_sbo(args: argparse.Namespace) -> int:
    from aero_opt.sbo.loop import load_sbo, run_sbo

    cfg = load_sbo(args.config)
    table = run_sbo(cfg)
    print(table)
    return 0


def add_parsers(sub) -> None:
    r = sub.add_parser("run", help="run a shape-optimisation study YAML (resumes an interrupted run)")
    r.add_argument("study", help="study YAML, e.g. studies/naca0012-bounding.yaml")
    r.add_argument("--out", default=None, help="override the study's output folder")
    r.add_argument("--max-iter", type=int, default=None, help="override optimizer.max_iter")
    r.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    r.add_argument("--no-verify", action="store_true", help="skip the study's CFD verification (e.g. without OpenFOAM)")
    r.add_argument("--so-far", action="store_true",
                   help="write the table of an interrupted batch's finished airfoils (OUT.partial/summary.md) and stop")  # fmt: skip
    r.set_defaults(func=_cmd_run)

    s = sub.add_parser("sbo", help="surrogate-based optimisation loop (paper Algorithm 1), resumable")
    s.add_argument("config", help="SBO YAML, e.g. studies/sbo.yaml")
    s.set_defaults(func=_cmd_sbo)
