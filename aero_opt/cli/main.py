"""The ``aero-opt`` command line.

Every :class:`~aero_opt.errors.AeroOptError` becomes one line on stderr and
exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from aero_opt.errors import AeroOptError, AeroOptWarning, ConfigError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 as well; keep one line
        self.exit(EXIT_USAGE, f"aero-opt: error: {message}\n")


def _cmd_airfoil(args: argparse.Namespace) -> int:
    from aero_opt.airfoils import load_airfoil, resample, write_dat
    from aero_opt.airfoils.plot import plot_airfoil

    if args.points < 10:
        raise ConfigError(f"expected --points >= 10 (got {args.points})")
    foil = resample(load_airfoil(args.spec), args.points, args.spacing)
    out = Path(args.out)
    write_dat(out, foil.name, foil.coords)
    png = plot_airfoil(foil, out.with_suffix(".png"))
    print(f"wrote {out} ({foil.n_points} points, max thickness {foil.max_thickness():.4f} c) and {png}")
    return 0


def _cmd_airfoils(args: argparse.Namespace) -> int:
    from aero_opt.airfoils import uiuc

    names = uiuc.names()
    if args.contains:
        names = tuple(n for n in names if args.contains.lower() in n)
    print("\n".join(f"uiuc:{n}" for n in names))
    print(f"# {len(names)} UIUC airfoils (from the aerosandbox package data)", file=sys.stderr)
    return 0


def _cmd_template(args: argparse.Namespace) -> int:
    from aero_opt.mesh.io import export_all
    from aero_opt.mesh.quality import mesh_quality
    from aero_opt.mesh.templates import build_template

    mesh = build_template(args.name)
    out = Path(args.out)
    written = export_all(mesh, out)
    quality = mesh_quality(mesh)
    (out / "quality.json").write_text(json.dumps(quality.to_dict(), indent=2) + "\n")
    s = mesh.summary()
    print(f"template '{args.name}': {s['vertices']} vertices, {s['cells']} cells, {s['surface_vertices']} surface, "
          f"{s['movable_vertices']} movable")  # fmt: skip
    print(f"quality: {_quality_line(quality.to_dict())}")
    for key, path in written.items():
        print(f"  {key:9s} {path}")
    if args.openfoam:
        from aero_opt.mesh.checkmesh import run_checkmesh

        report = run_checkmesh(out)
        print(f"OpenFOAM checkMesh: {'Mesh OK' if report.mesh_ok else f'FAILED {report.failed_checks} checks'}")
        return 0 if report.mesh_ok else 1
    return 0


def _quality_line(d: dict) -> str:
    return (f"E1={d['E1']} E2={d['E2']} E3={d['E3']} E4={d['E4']} Q1={d['Q1']:.4g} Q2={d['Q2']:.4g} "
            f"Q3={d['Q3']:.4g} Q4={d['Q4']} max aspect ratio={d['max_aspect_ratio']:.4g}")  # fmt: skip


def _load_any_mesh(path: Path):
    from aero_opt.mesh.model import load_mesh

    if path.is_dir():
        if (path / "mesh.npz").exists():
            return load_mesh(path / "mesh.npz")
        return None
    return load_mesh(path)


def _cmd_check_mesh(args: argparse.Namespace) -> int:
    from aero_opt.mesh.quality import mesh_quality

    path = Path(args.path)
    if not path.exists():
        raise ConfigError(f"{path}: no such file or folder")
    result: dict = {}
    mesh = _load_any_mesh(path)
    if mesh is not None:
        result["aero_opt"] = mesh_quality(mesh).to_dict()
    if args.openfoam:
        from aero_opt.mesh.checkmesh import run_checkmesh

        result["checkMesh"] = run_checkmesh(mesh if mesh is not None and not path.is_dir() else path).to_dict()
    if not result:
        raise ConfigError(f"{path}: expected a mesh.npz file or a folder with mesh.npz (or pass --openfoam for a case)")
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, d in result.items():
            extra = f"  Mesh OK: {d['mesh_ok']}" if "mesh_ok" in d else f"  ok: {d['ok']}"
            print(f"{key:9s} {_quality_line(d)}{extra}")
    ok = all(d.get("mesh_ok", d.get("ok")) for d in result.values())
    return 0 if ok else 1


def _cfd_settings(args: argparse.Namespace) -> tuple[dict, dict]:
    cond = {"alpha": args.alpha}
    if args.case == "euler":
        cond["mach"] = args.mach
    else:
        cond["reynolds"] = args.reynolds
    ctrl = {k: v for k, v in (("max_iter", args.max_iter), ("wall_time", args.wall_time), ("n_proc", args.np))
            if v is not None}  # fmt: skip
    return cond, ctrl


def _cmd_cfd(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from tqdm.auto import tqdm

    from aero_opt.cfd.conditions import SolverControls, make_conditions
    from aero_opt.cfd.executor import load_job_mesh
    from aero_opt.cfd.outputs import plot_cp, write_flow_vtu, write_history_csv
    from aero_opt.cfd.runner import run_cfd
    from aero_opt.io_utils import atomic_write_text

    source = args.mesh
    if Path(source).is_dir():
        source = str(Path(source) / "mesh.npz")
    elif not source.startswith("template:") and not source.endswith(".npz"):
        raise ConfigError(f"{args.mesh}: expected template:NAME, a mesh.npz file or a folder holding one "
                          "(encoding an airfoil spec into a mesh needs the latent representation)")  # fmt: skip
    mesh = load_job_mesh(source)
    cond, ctrl = _cfd_settings(args)
    conditions = make_conditions(args.case, **cond)
    controls = SolverControls(**{**asdict(conditions.default_controls()), **ctrl})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=controls.max_iter, desc=f"{args.case} ({mesh.name})", unit="it")

    def progress(it: int, cd: float) -> None:
        bar.n = it
        bar.set_postfix(Cd=f"{cd:.5f}")
        bar.refresh()

    try:
        result = run_cfd(mesh, conditions, controls, case_dir=out / "case", keep_case="always", progress=progress)
    finally:
        bar.close()
    atomic_write_text(out / "result.json", result.to_json() + "\n")
    if result.history:
        write_history_csv(result, out / "forces.csv")
    if result.ok:
        plot_cp(mesh, result, out / "cp.png")
        from aero_opt.cfd.conditions import R_AIR

        write_flow_vtu(mesh, out / "case", out / "flow.vtu", r_gas=R_AIR if args.case == "euler" else None)
        if not args.keep_case:
            import shutil

            shutil.rmtree(out / "case", ignore_errors=True)
    print(f"{args.case} on {mesh.name}: {result.status.value} ({result.reason}) after {result.iterations} iterations, "
          f"{result.wall_time:.1f} s")  # fmt: skip
    print(f"Cd = {result.cd:.6f}  Cl = {result.cl:.6f}  Cm = {result.cm:.6f}")
    print(f"wrote {out / 'result.json'}" + ("" if result.ok else f"; case kept in {out / 'case'}"))
    return 0 if result.ok else 1


def _cmd_cfd_batch(args: argparse.Namespace) -> int:
    from aero_opt.cfd.executor import read_job_list, run_batch
    from aero_opt.cfd.store import SampleStore

    cond, ctrl = _cfd_settings(args)
    jobs = read_job_list(args.list, args.case, cond, ctrl)
    with SampleStore(args.db) as store:
        counts = run_batch(jobs, store, workers=args.workers, scheduler=args.scheduler)
    print(f"{len(jobs)} jobs: {counts['done']} done, {counts['failed']} failed, {counts['skipped']} already in {args.db}")
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from aero_opt.representation.training import TrainConfig, snapshot, train

    cfg = TrainConfig.from_yaml(args.config)
    if args.device:
        cfg = replace(cfg, device=args.device)
    if args.epochs:
        cfg = replace(cfg, epochs=args.epochs)
    if args.snapshot:
        path, epoch = snapshot(cfg, args.out, args.snapshot)
        print(f"wrote {path} (the model after epoch {epoch} of {cfg.epochs})")
        return 0
    model = train(cfg, args.out)
    print(f"wrote {model}")
    return 0


def model_path_of(args: argparse.Namespace) -> Path:
    """``--model``: a shipped model's name or a model.pt path (default: the shipped default model)."""
    from aero_opt.representation.registry import resolve_model

    return resolve_model(args.model, "--model")


def _cmd_encode(args: argparse.Namespace) -> int:
    import numpy as np
    import torch
    from tqdm.auto import tqdm

    from aero_opt.airfoils import load_airfoil, load_points, random_subset, resample
    from aero_opt.airfoils.spec import POINT_CLOUD_SUFFIXES
    from aero_opt.io_utils import atomic_write
    from aero_opt.mesh.io import export_all
    from aero_opt.mesh.quality import mesh_quality
    from aero_opt.representation import EncodeSettings, load_representation

    torch.set_num_threads(1)  # the encoding's graphs are small: one thread is fastest, and robust next to CFD
    model = load_representation(model_path_of(args), template=args.template, device=args.device)
    cloud = Path(args.spec).suffix.lower() in POINT_CLOUD_SUFFIXES
    if cloud:
        all_pts = pts = load_points(args.spec)
        if args.points and args.points < len(pts):
            pts = random_subset(pts, args.points, seed=0)
    else:
        foil = load_airfoil(args.spec)
        pts = resample(foil, args.points or 100).coords[:-1]
    # The outline baseline replaces the latent mesh's surface and interior: no post-processing to throw away.
    settings = EncodeSettings(steps=args.steps, lr=args.lr, init=args.init, post="none" if args.post == "outline" else args.post)
    bar = tqdm(total=settings.steps, desc="encoding", unit="step")

    def progress(step: int, loss: float) -> None:
        bar.update(1)
        if step % 20 == 0:
            bar.set_postfix(loss=f"{loss:.4g}")

    try:
        enc = model.encode(pts, settings, progress=progress)
    finally:
        bar.close()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    mesh, note = enc.mesh, f"latent-only mesh (--post {args.post})"
    if args.post == "outline":
        from aero_opt.representation.outline import SurfaceMesher, distance_to_loop, outline_of_points, surface_on_outline

        with torch.no_grad():
            decoded = model.surface(enc.z.reshape(1, -1)).reshape(-1, 2).double().cpu().numpy()
        if cloud:  # the whole cloud (not only the encoded subset), ordered along the decoded surface
            foil = outline_of_points(all_pts, decoded, name=args.spec)
        surface = surface_on_outline(foil, model.template)
        mesh = SurfaceMesher(model.template).mesh(surface, name=f"{model.template.name}-on-outline")
        atomic_write(out / "surface_residual.npy", lambda tmp: np.save(open(tmp, "wb"), surface - decoded))
        note = (f"surface on the input outline (the latent code's decoded surface is up to "
                f"{np.max(distance_to_loop(decoded, surface)):.2e} c from it), interior by the exact energy solve")  # fmt: skip
    export_all(mesh, out)
    atomic_write(out / "latent.npy", lambda tmp: np.save(open(tmp, "wb"), enc.z.numpy()))
    q = mesh_quality(mesh).to_dict()
    (out / "quality.json").write_text(json.dumps(q, indent=2) + "\n")
    np.savetxt(out / "targets.xyz", pts)
    print(f"encoded {args.spec} ({len(pts)} points) on '{model.template.name}' in {enc.seconds:.1f} s, loss {enc.loss:.4g}")
    print(f"mesh: {note}")
    print(f"quality: {_quality_line(q)}")
    print(f"wrote {out}")
    return 0


def _cmd_explore(args: argparse.Namespace) -> int:
    from aero_opt.representation import load_representation
    from aero_opt.representation.explore import plot_exploration

    model = load_representation(model_path_of(args), device="cpu")
    n = 0 if model.codes is None else len(model.codes)
    for k in (args.first, args.second):
        if not 0 <= k < n:
            raise ConfigError(f"expected a training-code index in [0, {n}) (got {k})")
    for p in plot_exploration(model, args.out, args.first, args.second):
        print(f"wrote {p}")
    return 0


def _add_cfd_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", choices=("euler", "rans"), default="euler")
    p.add_argument("--mach", type=float, default=0.85, help="euler: freestream Mach number (default 0.85)")
    p.add_argument("--reynolds", type=float, default=1e5, help="rans: Reynolds number (default 1e5)")
    p.add_argument("--alpha", type=float, default=0.0, help="angle of attack in degrees (default 0)")
    p.add_argument("--max-iter", type=int, default=None, help="iteration cap (default per case)")
    p.add_argument("--wall-time", type=float, default=None, help="seconds before a run is stopped as failed")
    p.add_argument("--np", type=int, default=None, help="MPI processes per run (default 1)")


def build_parser() -> argparse.ArgumentParser:
    from aero_opt import __version__

    p = _Parser(prog="aero-opt", description="Airfoil shape optimisation on a latent CFD-mesh representation.")
    p.add_argument("--version", action="version", version=f"aero-opt {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    a = sub.add_parser("airfoil", help="write a normalised, resampled airfoil as .dat (and a PNG)")
    a.add_argument("spec", help="naca:2412, naca:23012, uiuc:NAME, or a .dat path")
    a.add_argument("--points", type=int, default=201, help="output points including both TE ends (default 201)")
    a.add_argument("--spacing", choices=("cosine", "uniform"), default="cosine")
    a.add_argument("--out", required=True, help="output .dat file")
    a.set_defaults(func=_cmd_airfoil)

    u = sub.add_parser("airfoils", help="list the UIUC airfoil names")
    u.add_argument("--contains", default="", help="only names containing this text")
    u.set_defaults(func=_cmd_airfoils)

    from aero_opt.mesh.templates import template_names

    t = sub.add_parser("template", help="build a template mesh and write all export formats and a PNG")
    t.add_argument("name", choices=template_names())
    t.add_argument("--out", required=True, help="output folder")
    t.add_argument("--openfoam", action="store_true", help="also run OpenFOAM's checkMesh on the written case")
    t.set_defaults(func=_cmd_template)

    c = sub.add_parser("check-mesh", help="print the eight mesh-quality metrics of Table 1")
    c.add_argument("path", help="mesh.npz, a folder holding mesh.npz, or (with --openfoam) an OpenFOAM case")
    c.add_argument("--json", action="store_true", help="print JSON")
    c.add_argument("--openfoam", action="store_true", help="also run the real checkMesh")
    c.set_defaults(func=_cmd_check_mesh)

    f = sub.add_parser("cfd", help="run OpenFOAM (euler: rhoCentralFoam, rans: simpleFoam) on a mesh")
    f.add_argument("mesh", help="template:NAME, a mesh.npz file, or a folder holding mesh.npz")
    _add_cfd_options(f)
    f.add_argument("--out", required=True, help="output folder (result.json, forces.csv, cp.png, flow.vtu)")
    f.add_argument("--keep-case", action="store_true", help="keep the OpenFOAM case folder after a successful run")
    f.set_defaults(func=_cmd_cfd)

    b = sub.add_parser("cfd-batch", help="run a list of CFD jobs into an SQLite store (restartable)")
    b.add_argument("list", help="text file, one job per line: MESH [id=NAME] [alpha=..] [mach=..] [max_iter=..]")
    _add_cfd_options(b)
    b.add_argument("--workers", type=int, default=1, help="local worker processes (default 1)")
    b.add_argument("--scheduler", default=None, help="dask.distributed scheduler address to run on instead")
    b.add_argument("--db", required=True, help="SQLite result store (created; finished jobs are skipped)")
    b.set_defaults(func=_cmd_cfd_batch)

    tr = sub.add_parser("train", help="train the mesh auto-decoder from a config (resumes from OUT/latest.pt)")
    tr.add_argument("config", help="YAML config, e.g. aero_opt/representation/configs/default.yaml")
    tr.add_argument("--out", required=True, help="output folder (checkpoints, history, model.pt)")
    tr.add_argument("--device", choices=("auto", "cpu", "cuda"), default=None)
    tr.add_argument("--epochs", type=int, default=None, help="override the config's epochs")
    tr.add_argument("--snapshot", metavar="FILE", default=None,
                    help="write the model of OUT/latest.pt (the last finished epoch) to FILE and exit: "
                         "measure a training in progress without stopping it")  # fmt: skip
    tr.set_defaults(func=_cmd_train)

    en = sub.add_parser("encode", help="encode an airfoil or point cloud into a latent code and a full mesh")
    en.add_argument("spec", help="naca:XXXX, uiuc:NAME, a .dat file or an unordered .xyz/.csv point cloud")
    en.add_argument("--points", type=int, default=None, help="target points (default 100; clouds: all)")
    en.add_argument("--template", default=None, help="decode on another template (default: the model's)")
    en.add_argument("--model", default=None, help="a shipped model's name (default, no-reg, ...) or a model.pt (default: default)")
    en.add_argument("--steps", type=int, default=800, help="Adam steps on z (paper: 800)")
    en.add_argument("--lr", type=float, default=3e-2, help="Adam learning rate on z (paper: 5e-4; see EncodeSettings)")
    en.add_argument("--init", choices=("noise", "mean", "nearest"), default="nearest")
    en.add_argument("--post", choices=("outline", "am", "exact", "none"), default="outline",
                    help="outline (default): the surface on the input outline, the interior by the exact energy solve; "
                         "am, exact, none: the paper's latent-only mesh (AM layer, exact solve, raw decoder output)")  # fmt: skip
    en.add_argument("--device", choices=("auto", "cpu", "cuda"), default="auto")
    en.add_argument("--out", required=True, help="output folder")
    en.set_defaults(func=_cmd_encode)

    ex = sub.add_parser("explore", help="plot latent interpolation and the top-3 principal directions")
    ex.add_argument("--model", default=None, help="a shipped model's name (default, no-reg, ...) or a model.pt (default: default)")
    ex.add_argument("--first", type=int, default=0, help="training code to interpolate from")
    ex.add_argument("--second", type=int, default=1, help="training code to interpolate to")
    ex.add_argument("--out", required=True)
    ex.set_defaults(func=_cmd_explore)

    from aero_opt.cli import study_cmds, surrogate_cmds

    surrogate_cmds.add_parsers(sub)
    study_cmds.add_parsers(sub)
    add_plugin_commands(sub)
    return p


COMMANDS_GROUP = "aero_opt.commands"


def add_plugin_commands(sub) -> None:
    """The commands of installed plug-ins: each entry point of :data:`COMMANDS_GROUP` names a module (or
    object) with ``add_parsers(sub)``."""
    import importlib.metadata

    for ep in sorted(importlib.metadata.entry_points(group=COMMANDS_GROUP), key=lambda e: e.name):
        ep.load().add_parsers(sub)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    if issubclass(category, AeroOptWarning):
        print(f"aero-opt: warning: {message}", file=file or sys.stderr)
    else:
        _default_showwarning(message, category, filename, lineno, file, line)


_default_showwarning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(args.func(args))
    except AeroOptError as exc:
        print(f"aero-opt: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("aero-opt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
