"""A study's loaded parts (decoder, surrogate, constraint terms, optimiser settings) and the steps every
stage shares: encoding the initial airfoil, decoding a mesh, naming an airfoil's folder."""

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
    cfg: StudyConfig
    model: object
    surrogate: object
    terms: list
    settings: object
    conditions: object

    @property
    def cfd_case(self) -> str:
        """The OpenFOAM case the verification runs: ``rans`` with a Reynolds number, else ``euler``."""
        return "rans" if self.conditions.reynolds else "euler"


def prepare(cfg: StudyConfig) -> StudyContext:
    """Load everything a study needs (model, surrogate, constraints); any problem is a ConfigError before work starts."""
    from aero_opt.representation.autodecoder import AutoDecoder

    if cfg.verify.solver == "openfoam":
        from aero_opt.openfoam_env import openfoam_available

        if not openfoam_available():
            raise ConfigError(f"{cfg.source}: verify: openfoam needs OpenFOAM: run 'apt-get install -y openfoam' "
                              "(Debian's v1912 package), or set verify: none")  # fmt: skip
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    model = AutoDecoder.load(cfg.model_path(), template=cfg.template, device=cfg.device)
    surrogate = cfg.build_surrogate()
    conditions = cfg.conditions
    surrogate.check_conditions(conditions)
    n_surf = len(model.template.surface)
    if surrogate.required_vertices is not None and surrogate.required_vertices != n_surf:
        raise ConfigError(f"{cfg.source}: the surrogate takes {surrogate.required_vertices} surface vertices but "
                          f"template '{cfg.template}' has {n_surf}")  # fmt: skip
    return StudyContext(cfg, model, surrogate, cfg.build_terms(), cfg.optimizer, conditions)


def slug(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(spec).stem if spec.endswith(".dat") else spec).strip("-")


def selig(surface: np.ndarray) -> np.ndarray:
    from aero_opt.mesh.loops import to_selig

    return to_selig(torch.as_tensor(surface)[None])[0].numpy()


def encode_initial(ctx: StudyContext, spec: str, folder: Path) -> torch.Tensor:
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.representation.autodecoder import EncodeSettings

    path = folder / "latent_initial.npy"
    if path.is_file():
        return torch.as_tensor(np.load(path))
    pts = random_points(load_airfoil(spec), ctx.cfg.points, seed=ctx.cfg.seed)
    enc = ctx.model.encode(pts, EncodeSettings(init="nearest", seed=ctx.cfg.seed))
    atomic_write(path, lambda tmp: np.save(open(tmp, "wb"), enc.z.numpy()))
    return enc.z


def decoded_mesh(ctx: StudyContext, z: torch.Tensor):
    with torch.no_grad():
        v = ctx.model.decode(torch.as_tensor(z, dtype=torch.float32), post="am")
    return ctx.model.template.with_vertices(v.double().cpu().numpy(), name=f"{ctx.cfg.template}-decoded")
