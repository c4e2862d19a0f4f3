"""Multi-start optimisation: extra feasible starting codes around the initial airfoil.

From the encoded initial airfoil alone, Adam under the ``bounding`` constraint moves slowly: every
surface vertex starts on the constraint (margin 0), so each step has to keep all of them outside.
Starting also from thickened variants of the initial airfoil (``doe: bumps``; each contains it up to
the encoding error and is projected into the feasible set), or from random latent perturbations
(``doe: latent``), lets the same optimiser reach designs the single start does not (measured on the
flagship: README, results). ``from`` adds design vectors saved by an earlier run, e.g. the incumbent of
a trust-region SBO loop (``incumbent_z.npy``): the study then continues from what the loop found. Every
start is optimised with the study's optimiser; the feasible result with the best objective wins and is
the study's optimum.

Study YAML::

    starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
    starts: {from: benchmarks/results/sbo/NAME/incumbent_z.npy}     # only the saved design(s)
    starts: {from: FILE.npy, region: 0.001}   # each saved design optimised within 0.001 c of its own surface
    starts: {from: FILE.npy, region: 0}       # each saved design taken as it is (the surrogate only evaluates it)
    starts: {from: FILE.npy, region: 0, initial: false}  # only the saved design(s): the initial airfoil is no start
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from aero_opt.config_utils import is_number
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write

STARTS_KEYS = ("doe", "samples", "height", "centres", "radius", "from", "region", "initial")


@dataclass(frozen=True)
class StartsSpec:
    """Attributes:
        doe: ``bumps`` (the initial outline thickened by one or two Hicks-Henne bumps, encoded),
            ``latent`` (the initial code plus Gaussian noise of ``radius``), or None: no design of
            experiments (only ``path``'s starts; the default when ``from`` is given alone).
        samples: Extra starts besides the initial code (designs that stay infeasible after the projection are dropped).
        height: Largest bump height (chords), ``bumps`` only.
        centres: ``(lo, hi)``: range of the bump centres (x/c), ``bumps`` only.
        radius: Noise radius on z, ``latent`` only.
        path: An ``.npy`` file of design vectors ``(d,)`` or ``(k, d)`` (YAML key ``from``): extra starts, each
            of the study's design dimension (latent code, plus the surface modes' coefficients if any).
        region: With ``from``: each saved start is optimised with no surface vertex more than this many
            chords from its own (a trust region: e.g. an SBO loop's last radius, where its surrogate was
            checked by CFD); 0: each saved start is taken as it is (only the surrogate evaluates it, e.g. an
            SBO loop's CFD-verified incumbent where the loop's last rounds found nothing better); None: free.
        initial: Whether the initial airfoil is a start too (True); False only with ``from``: the study's
            optimum is one of the saved designs (e.g. an SBO loop's incumbent re-meshed and verified, not an
            optimum of its surrogate from the initial airfoil, where the loop's data do not reach).
    """

    doe: str | None = "bumps"
    samples: int = 8
    height: float = 0.03
    centres: tuple[float, float] = (0.5, 0.95)
    radius: float = 0.1
    path: str | None = None
    region: float | None = None
    initial: bool = True


def parse_starts(raw, where: str) -> StartsSpec | None:
    """``raw`` from the study's ``starts`` key (None or a mapping); errors name ``where``."""
    from aero_opt.airfoils.perturb import check_bumps
    from aero_opt.study.doe import DOE_KINDS

    if raw is None:
        return None
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a mapping such as {{doe: bumps, samples: 8}} (got {raw!r})")
    bad = sorted(set(raw) - set(STARTS_KEYS))
    if bad:
        raise ConfigError(f"{where}: unknown key(s) {bad}; expected some of {sorted(STARTS_KEYS)}")
    path = raw.get("from")
    if path is not None:
        load_start_file(path, f"{where}.from")
    doe = raw.get("doe", "bumps" if path is None else None)
    if doe is not None and doe not in DOE_KINDS:
        raise ConfigError(f"{where}.doe: unknown kind {doe!r}; choose one of: {', '.join(DOE_KINDS)}")
    n = raw.get("samples", 8)
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ConfigError(f"{where}.samples: expected a positive integer (got {n!r})")
    h, c = check_bumps(raw.get("height", 0.03), raw.get("centres", [0.5, 0.95]), f"{where}.height", f"{where}.centres")
    r = raw.get("radius", 0.1)
    if not is_number(r) or not r > 0:
        raise ConfigError(f"{where}.radius: expected a positive number (got {r!r})")
    region = raw.get("region")
    if region is not None and (path is None or not is_number(region) or not 0 <= region <= 0.1):
        raise ConfigError(f"{where}.region: expected a radius in [0, 0.1] chords for the starts of 'from', 0 "
                          f"taking them as they are (got {region!r}{'' if path is not None else ' without from'})")  # fmt: skip
    initial = raw.get("initial", True)
    if not isinstance(initial, bool) or (not initial and path is None):
        raise ConfigError(f"{where}.initial: expected true or false, false only with 'from' (a study needs a start; "
                          f"got {initial!r}{'' if path is not None else ' without from'})")  # fmt: skip
    return StartsSpec(doe, n, h, c, float(r), None if path is None else str(path),
                      None if region is None else float(region), initial)  # fmt: skip


def load_start_file(path, where: str, dims: tuple[int, ...] = ()) -> np.ndarray:
    """The design vectors ``(k, d)`` in the ``.npy`` file ``path``; errors name ``where``. ``dims``: the
    lengths the study accepts (its latent code, its whole design vector); any when empty."""
    if not isinstance(path, str) or not path.endswith(".npy"):
        raise ConfigError(f"{where}: expected the path of an .npy file of design vectors (got {path!r})")
    if not Path(path).is_file():
        raise ConfigError(f"{where}: {path}: no such file (expected an .npy file of design vectors, e.g. an SBO "
                          "loop's incumbent_z.npy)")  # fmt: skip
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{where}: {path}: not a readable .npy array ({exc})") from None
    if arr.ndim not in (1, 2) or arr.size == 0 or not np.issubdtype(arr.dtype, np.floating) or not np.isfinite(arr).all():
        raise ConfigError(f"{where}: {path}: expected finite design vectors of shape (d,) or (k, d) "
                          f"(got {arr.dtype} {arr.shape})")  # fmt: skip
    arr = arr.reshape(-1, arr.shape[-1]).astype(np.float32)
    if dims and arr.shape[1] not in dims:
        raise ConfigError(f"{where}: {path}: design vectors of length {arr.shape[1]}, but this study takes "
                          f"{' or '.join(map(str, sorted(set(dims))))} (its latent code, plus its surface modes' "
                          "coefficients): the file belongs to another representation")  # fmt: skip
    return arr


def start_codes(ctx, spec: str, z0: torch.Tensor, folder: Path, progress: bool = False,
                surface_fn=None) -> list[tuple[str, np.ndarray]]:  # fmt: skip
    """The extra starts for ``spec``, named: the design of experiments' codes ``start1..`` and the saved design
    vectors of ``starts.from``, ``from1..`` (each ``(d,)``; cached with their names in ``folder/starts.npz``, so
    a resumed run reuses them); feasibility is that of ``surface_fn`` (the design surface; default the
    decoded one)."""
    from aero_opt.airfoils.spec import load_airfoil
    from aero_opt.study.doe import feasible_bump_codes, feasible_perturbations

    st: StartsSpec = ctx.cfg.starts
    path = folder / "starts.npz"
    if path.is_file():
        with np.load(path) as d:
            if "names" in d.files:  # a cache without names predates them: rebuilt (the same seeded draws)
                return list(zip((str(n) for n in d["names"]), d["z"]))
    zs: list = []
    if st.doe == "bumps":
        zs = feasible_bump_codes(ctx.model, load_airfoil(spec), z0.to(ctx.model.device), ctx.terms, st.samples, st.height,
                                 ctx.cfg.points, seed=ctx.cfg.seed, centres=st.centres, progress=progress,
                                 surface_fn=surface_fn)  # fmt: skip
    elif st.doe == "latent":
        zs = feasible_perturbations(surface_fn or ctx.model.surface, z0.to(ctx.model.device), ctx.terms, st.samples,
                                    st.radius, seed=ctx.cfg.seed)  # fmt: skip
    named = [(f"start{i + 1}", np.asarray(z, dtype=np.float32).reshape(-1)) for i, z in enumerate(zs)]
    if st.path is not None:  # a latent code alone or a whole design vector (code + surface modes)
        d = int(z0.numel())
        dims = getattr(surface_fn, "lengths", ()) or (d, d + getattr(surface_fn, "n_modes", 0))
        saved = load_start_file(st.path, f"{ctx.cfg.source}: starts.from", dims)
        if hasattr(surface_fn, "start"):  # a design of fewer bump sets: zeros for the added ones
            saved = [surface_fn.start(torch.as_tensor(z)).numpy() if len(z) > d else z for z in saved]
        named += [(f"from{i + 1}", z) for i, z in enumerate(saved)]
    arr = np.array([z for _, z in named], dtype=np.float32).reshape(len(named), -1)
    atomic_write(path, lambda tmp: np.savez(open(tmp, "wb"), z=arr, names=np.array([n for n, _ in named])))
    return [(n, z) for (n, _), z in zip(named, arr)]
