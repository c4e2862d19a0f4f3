"""CFD samples from a finished study's OpenFOAM verification (``verify: openfoam``).

A verified study has run the real solver on the decoded initial and optimised meshes of every
airfoil; those runs are exactly the samples Algorithm 1 adds to the surrogate's data. Each one
becomes a :class:`Sample` with the decoded surface (re-decoded from the stored latent code with
the study's model and template, in mesh order), the per-vertex pressure and Cp, Cd, Cl and the
run's convergence info. Its name ``SPEC@STUDY-WHICH-HASH`` carries a hash of the latent code, so a
study re-run with another surrogate adds its new optimum instead of being skipped as already merged.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aero_opt.cfd.store import Sample, latent_hash
from aero_opt.errors import ConfigError
from aero_opt.samples.build import sample_key

WHICH = ("initial", "optimized")


def _airfoil_folders(study: Path) -> list[Path]:
    if (study / "summary.json").is_file() and (study / "latent_initial.npy").is_file():
        return [study]  # a single-airfoil study
    return sorted(p.parent for p in study.glob("*/summary.json"))


def study_samples(study: str | Path) -> list[Sample]:
    """Every verified CFD run of the finished study folder ``study`` as a sample.

    Raises:
        ConfigError: ``study`` is not a finished study folder, or was not verified with OpenFOAM.
    """
    from aero_opt.cfd.result import CFDResult
    from aero_opt.representation import DEFAULT_MODEL, load_representation

    study = Path(study)
    marker = study / "study.json"
    if not marker.is_file():
        raise ConfigError(f"{study}: not a finished study folder (no study.json)")
    cfg = json.loads(marker.read_text())
    verify = cfg.get("verify")
    solver = verify.get("solver") if isinstance(verify, dict) else verify  # a plain string in older folders
    if solver != "openfoam":
        raise ConfigError(f"{study}: the study was not verified with OpenFOAM (verify: {solver!r})")
    model_path = DEFAULT_MODEL if cfg["model"] == "default" else Path(cfg["model"])
    model = load_representation(model_path, template=cfg["template"], device="cpu")
    out = []
    for folder in _airfoil_folders(study):
        spec = json.loads((folder / "summary.json").read_text())["spec"]
        for which in WHICH:
            cfd, latent = folder / f"cfd-{which}.json", folder / f"latent_{which}.npy"
            if not (cfd.is_file() and latent.is_file()):
                continue
            surf = folder / f"surface_{which}.npy"  # the design's surface (older folders: the decoded one)
            out.append(run_sample(model, cfg["name"], spec, which, CFDResult.from_json(cfd.read_text()), np.load(latent),
                                  cfg["conditions"], cfg["template"], surface=np.load(surf) if surf.is_file() else None))  # fmt: skip
    return out


def run_sample(model, study: str, spec: str, which: str, result, z: np.ndarray, conditions: dict,
               template: str, surface: np.ndarray | None = None) -> Sample:  # fmt: skip
    """One verified CFD run of study ``study`` as a sample: the design's ``surface`` ``(S, 2)`` (by default
    re-decoded from the latent code ``z``, shape ``(d,)``, by ``model`` on its template), in mesh order;
    ``which`` is initial or optimized. Its name ``SPEC@STUDY-WHICH-HASH`` carries a hash of the surface."""
    import torch

    if surface is None:
        surface_idx = torch.tensor(np.array(model.template.surface))
        with torch.no_grad():
            surface = model.decode(torch.as_tensor(z, dtype=torch.float32), post="none")[surface_idx]
        surface = surface.double().cpu().numpy()
    surface = np.asarray(surface, dtype=float)
    name = f"{spec}@{study}-{which}-{latent_hash(surface.ravel())}"  # content-addressed, as the SBO's shapes
    r = result
    return Sample(key=sample_key(name, conditions), spec=name, source=f"study-{study}", status=r.status.value,
                  conditions=dict(conditions), template=template, reason=r.reason, cd=r.cd, cl=r.cl,
                  iterations=r.iterations, wall_time=r.wall_time, openfoam=r.openfoam or "",
                  surface=surface, cp=np.asarray(r.cp), p=np.asarray(r.p_surface),
                  latent=np.asarray(z, dtype=float))  # fmt: skip
