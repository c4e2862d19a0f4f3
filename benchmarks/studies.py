"""Run shipped studies and keep their reports in ``benchmarks/results/studies/NAME/``.

Command: `.venv/bin/python benchmarks/studies.py naca0012-bounding [NAME ...] [--reuse] [--templates default] [--so-far]`

Each NAME is ``studies/NAME.yaml``; the study runs with ``aero-opt run --force`` (``--reuse``: a finished
output folder is taken as it is) and its ``summary.md`` / ``summary.json``, plots and ``optimized.dat`` are
copied here. Each copied ``summary.md`` starts with the study's own command and says it was copied.
``--templates T ...`` runs the study with ``verify.templates: [T ...]`` as well (both shapes re-meshed on
each template and run again: the independent mesh of ADODG's comparisons), from a temporary copy of its
YAML, into ``runs/studies/NAME-templates/``. ``--so-far``: a batch study interrupted on the way is not run
further; the table of its airfoils finished so far (``aero-opt run --so-far``) is kept instead.
"""

from __future__ import annotations

import argparse
import contextlib
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from aero_opt.study.schema import load_study  # noqa: E402
from temporary_yaml import temporary_yaml  # noqa: E402  (benchmarks/temporary_yaml.py)

KEEP = ("summary.md", "summary.json", "rounds.md", "rounds.json", "optimized.dat", "cd_history.png", "cp.png",
        "shapes.png", "starts.png", "batch.png")  # fmt: skip


def keep(name: str, out: Path, dest: Path, flag: str = "") -> list[str]:
    """Copy the report files of the finished study folder ``out`` into ``dest``; returns their names."""
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    copied = []
    for f in KEEP:
        if (out / f).is_file():
            shutil.copyfile(out / f, dest / f)
            if f == "summary.md":
                lines = (dest / f).read_text().splitlines()
                at = next((i for i, ln in enumerate(lines) if ln.startswith("Command:")), 1)
                if flag.startswith(" --templates") and at < len(lines):  # it ran a temporary copy: name the study
                    lines[at] = f"Command: `aero-opt run studies/{name}.yaml` with{flag.replace(' --templates', ' verify.templates:')}."
                lines.insert(at + 1, f"Copied into `benchmarks/results/studies/{name}/` by "
                                     f"`.venv/bin/python benchmarks/studies.py {name}{flag}`.")  # fmt: skip
                (dest / f).write_text("\n".join(lines) + "\n")
            copied.append(f)
    return copied


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="+", help="study names: studies/NAME.yaml")
    ap.add_argument("--reuse", action="store_true", help="take a finished output folder as it is")
    ap.add_argument("--templates", nargs="+", default=None, metavar="T",
                    help="also verify both shapes on these templates (verify.templates), e.g. default")  # fmt: skip
    ap.add_argument("--so-far", action="store_true",
                    help="keep the table of an interrupted batch's finished airfoils; run nothing")  # fmt: skip
    args = ap.parse_args()
    if args.so_far and (args.reuse or args.templates):
        ap.error("--so-far runs nothing: it takes neither --reuse nor --templates")
    for name in args.names:
        path = ROOT / "studies" / f"{name}.yaml"
        cfg = load_study(path)
        out = ROOT / cfg.out
        study = f"studies/{name}.yaml"
        with contextlib.ExitStack() as stack:
            if args.templates:
                raw = yaml.safe_load(path.read_text())
                raw["verify"] = {**raw.get("verify", {}), "templates": list(args.templates)}
                raw["out"] = f"{cfg.out}-templates"
                out = ROOT / raw["out"]
                study = stack.enter_context(temporary_yaml(raw, load_study))
            if args.so_far:
                subprocess.run([str(ROOT / ".venv/bin/aero-opt"), "run", study, "--so-far"], cwd=ROOT, check=True)
                out = out.with_name(out.name + ".partial")
            elif not (args.reuse and (out / "summary.json").is_file()):
                cmd = [str(ROOT / ".venv/bin/aero-opt"), "run", study, "--force"]
                subprocess.run(cmd, cwd=ROOT, check=True)
        flag = f" --templates {' '.join(args.templates)}" if args.templates else (" --so-far" if args.so_far else "")
        copied = keep(name, out, ROOT / "benchmarks/results/studies" / name, flag)
        print(f"{name}: kept {', '.join(copied)}")


if __name__ == "__main__":
    main()
