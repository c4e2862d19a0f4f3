"""Run a shipped SBO loop and keep its round table and plot in ``benchmarks/results/sbo/NAME/``.

Command: `.venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding [--out DIR] [--workers N] [--rounds N]`

NAME is ``studies/NAME.yaml``; the loop runs with ``aero-opt sbo`` (resumable: a finished or interrupted
loop in its ``out`` folder goes on from where it is; ``--out`` names another folder, ``--workers`` overrides
its CFD workers, ``--rounds`` its number of rounds: a loop stopped early reports the rounds it finished) and its ``rounds.md``, ``rounds.json`` and ``rounds.png`` (and the incumbent's surface) are
copied here, ``rounds.md`` headed by this command.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
KEEP = ("rounds.md", "rounds.json", "rounds.png", "incumbent_surface.npy")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name", help="studies/NAME.yaml, an SBO YAML")
    ap.add_argument("--out", default=None, help="the loop's output folder (default: the YAML's out)")
    ap.add_argument("--workers", type=int, default=None, help="CFD runs at once (default: the YAML's)")
    ap.add_argument("--rounds", type=int, default=None, help="rounds (default: the YAML's)")
    args = ap.parse_args()
    raw = yaml.safe_load((ROOT / "studies" / f"{args.name}.yaml").read_text())
    if args.out:
        raw["out"] = args.out
    if args.workers:
        raw["workers"] = args.workers
    if args.rounds:
        raw["rounds"] = args.rounds
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=ROOT / "studies", prefix=".bench-", delete=False) as fh:
        yaml.safe_dump(raw, fh, sort_keys=False)
    try:
        subprocess.run([str(ROOT / ".venv/bin/aero-opt"), "sbo", fh.name], cwd=ROOT, check=True)
    finally:
        Path(fh.name).unlink(missing_ok=True)
    out, dest = ROOT / raw["out"], ROOT / "benchmarks/results/sbo" / args.name
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    for f in KEEP:
        if (out / f).is_file():
            shutil.copyfile(out / f, dest / f)
    extra = "".join(f" --{k} {v}" for k, v in (("out", args.out), ("workers", args.workers), ("rounds", args.rounds)) if v)
    text = (dest / "rounds.md").read_text().splitlines()
    text.insert(1, f"\nCommand: `.venv/bin/python benchmarks/sbo.py {args.name}{extra}` (the loop: `aero-opt sbo "
                   f"studies/{args.name}.yaml`).")  # fmt: skip
    (dest / "rounds.md").write_text("\n".join(text) + "\n")
    print(f"{args.name}: kept {', '.join(f for f in KEEP if (dest / f).is_file())} in {dest.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
