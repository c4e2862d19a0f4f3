"""A study's loaded parts (decoder, surrogate, constraint terms, optimiser settings) and the steps every
stage shares: encoding the initial airfoil, its design surface, a design's mesh, naming an airfoil's folder."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write
from aero_opt.study.schema import StudyConfig


@dataclass
class StudyContext:
    """What every stage of a study uses: its config, the mesh representation, the surrogate (``None`` before
    one exists, as in the SBO loop's design of experiments) and the constraint terms."""

    cfg: StudyConfig
    model: object  # MeshRepresentation
    surrogate: object  # Surrogate or None
    terms: list

    @property
    def settings(self):
        """The optimiser settings (``cfg.optimizer``)."""
        return self.cfg.optimizer

    @property
    def conditions(self):
        """The flow conditions (``cfg.conditions``)."""
        return self.cfg.conditions

    @property
    def cfd_case(self) -> str:
        """The OpenFOAM case the verification runs: ``rans`` with a Reynolds number, else ``euler``."""
        return "rans" if self.conditions.reynolds else "euler"


def prepare(cfg: StudyConfig, surrogate: bool = True) -> StudyContext:
    """Load everything a study needs (representation, surrogate, constraints); any problem is a ConfigError
    before work starts. ``surrogate=False`` leaves the surrogate out (a design of experiments needs none)."""
    from aero_opt.representation import load_representation

    if cfg.verify.enabled and surrogate:
        from aero_opt.openfoam_env import openfoam_available

        if not openfoam_available():
            raise ConfigError(f"{cfg.source}: verify: openfoam needs OpenFOAM: run 'apt-get install -y openfoam' "
                              "(Debian's v1912 package), or set verify: none")  # fmt: skip
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    model = load_representation(cfg.model_path(), template=cfg.template, device=cfg.device)
    if not surrogate:
        return StudyContext(cfg, model, None, cfg.build_terms())
    sur = cfg.build_surrogate()
    sur.check_conditions(cfg.conditions)
    n_surf = len(model.template.surface)
    if sur.required_vertices is not None and sur.required_vertices != n_surf:
        raise ConfigError(f"{cfg.source}: the surrogate takes {sur.required_vertices} surface vertices but "
                          f"template '{cfg.template}' has {n_surf}")  # fmt: skip
    return StudyContext(cfg, model, sur, cfg.build_terms())


def slug(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(spec).stem if spec.endswith(".dat") else spec).strip("-")


def selig(surface: np.ndarray) -> np.ndarray:
    from aero_opt.mesh.loops import to_selig

    return to_selig(torch.as_tensor(surface)[None])[0].numpy()


def encode_initial(ctx: StudyContext, spec: str, folder: Path) -> torch.Tensor:
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.representation import EncodeSettings

    path = folder / "latent_initial.npy"
    if path.is_file():
        return torch.as_tensor(np.load(path))
    pts = random_points(load_airfoil(spec), ctx.cfg.points, seed=ctx.cfg.seed)
    # Only the code is kept: its mesh post-processing would be thrown away.
    enc = ctx.model.encode(pts, EncodeSettings(init="nearest", seed=ctx.cfg.seed, post="none"))
    atomic_write(path, lambda tmp: np.save(open(tmp, "wb"), enc.z.numpy()))
    return enc.z


def initial_design(ctx: StudyContext, spec: str, z0: torch.Tensor, folder: Path):
    """The design surface of the study's latent codes for the initial airfoil ``spec``
    (:class:`~aero_opt.representation.outline.DesignSurface`).

    With ``representation.baseline: outline`` (the default) it passes through the airfoil's own outline
    at the encoded code ``z0`` (the template's surface vertices on the outline, kept in
    ``folder/outline_initial.npy``); with ``latent`` it is the decoded surface (the paper's design space).
    With ``representation.bumps`` its design vector carries the bump coefficients after the latent code;
    with ``representation.symmetric`` every design is mirror-symmetric (``spec`` must be symmetric).
    """
    from aero_opt.representation.outline import DesignSurface

    if ctx.cfg.baseline == "latent":
        return DesignSurface(ctx.model.surface)
    return DesignSurface.on_outline(ctx.model, z0.to(ctx.model.device), initial_outline(ctx, spec, folder),
                                    modes=ctx.cfg.bumps, symmetric=ctx.cfg.symmetric, name=spec)  # fmt: skip


def initial_outline(ctx: StudyContext, spec: str, folder: Path) -> np.ndarray:
    """The template's surface vertices ``(S, 2)`` on the outline of ``spec`` (cached in ``folder``)."""
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.representation.outline import surface_on_outline

    path = folder / "outline_initial.npy"
    if path.is_file():
        return np.load(path)
    outline = surface_on_outline(load_airfoil(spec), ctx.model.template)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: np.save(open(tmp, "wb"), outline))
    return outline


def design_mesh(ctx: StudyContext, surface: np.ndarray, z: torch.Tensor):
    """The CFD mesh of a design: with the ``outline`` baseline the template moved to the design surface
    ``(S, 2)`` by the exact energy solve; with ``latent`` the decoded mesh of ``z`` (AM layer)."""
    if ctx.cfg.baseline == "latent":
        return decoded_mesh(ctx, z)
    from aero_opt.representation.outline import surface_mesher

    return surface_mesher(ctx.model.template).mesh(surface, name=f"{ctx.cfg.template}-design")


def decoded_mesh(ctx: StudyContext, z: torch.Tensor):
    with torch.no_grad():
        v = ctx.model.decode(torch.as_tensor(z, dtype=torch.float32), post="am")
    return ctx.model.template.with_vertices(v.double().cpu().numpy(), name=f"{ctx.cfg.template}-decoded")
