"""The ``aero-opt`` command line.

Every :class:`~aero_opt.errors.AeroOptError` becomes one line on stderr and
exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from aero_opt.errors import AeroOptError, ConfigError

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
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except AeroOptError as exc:
        print(f"aero-opt: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("aero-opt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
