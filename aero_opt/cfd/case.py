"""Write an OpenFOAM case from a mesh and one of the shipped case templates."""

from __future__ import annotations

import string
from importlib import resources
from pathlib import Path

from aero_opt.cfd.conditions import Conditions, SolverControls
from aero_opt.cfd.wall_probes import probes_function
from aero_opt.errors import CFDError
from aero_opt.mesh.io.openfoam import write_openfoam_case
from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import DEFAULT_SPAN


class _CaseTemplate(string.Template):
    delimiter = "@@"  # OpenFOAM itself uses $ for macros


def template_files(case: str) -> dict[str, str]:
    """Relative path -> text of every file of the shipped case template ``case``."""
    root = resources.files("aero_opt.cfd") / "cases" / case
    if not root.is_dir():
        raise CFDError(f"no shipped case template '{case}'")
    out: dict[str, str] = {}

    def walk(node, prefix: str) -> None:
        for child in node.iterdir():
            rel = f"{prefix}{child.name}"
            if child.is_dir():
                walk(child, rel + "/")
            else:
                out[rel] = child.read_text()

    walk(root, "")
    return out


def case_substitutions(conditions: Conditions, controls: SolverControls, chord: float = 1.0) -> dict[str, object]:
    subs = dict(conditions.substitutions())
    subs.update({"max_iter": controls.max_iter, "write_interval": min(controls.write_interval, controls.max_iter),
                 "n_proc": controls.n_proc, "chord": chord, "area": chord * DEFAULT_SPAN, "cofr_x": 0.25 * chord})  # fmt: skip
    return subs


def write_case(mesh: Mesh, conditions: Conditions, controls: SolverControls, folder: str | Path) -> Path:
    """Write mesh and case files into ``folder`` (created); returns it."""
    folder = Path(folder)
    write_openfoam_case(mesh, folder)
    subs = {**case_substitutions(conditions, controls), "wall_probes": probes_function(mesh)}
    for rel, text in template_files(conditions.case).items():
        try:
            filled = _CaseTemplate(text).substitute({k: f"{v:.12g}" if isinstance(v, float) else v for k, v in subs.items()})
        except KeyError as exc:
            raise CFDError(f"case template {conditions.case}/{rel} needs a value for {exc}") from None
        path = folder / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(filled)
    return folder
