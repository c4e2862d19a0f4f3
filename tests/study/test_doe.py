"""The SBO design of experiments: Hicks-Henne bump designs contain the baseline and project to feasible codes."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import yaml

from aero_opt.airfoils.perturb import hicks_henne, thickened
from aero_opt.airfoils.spec import load_airfoil
from aero_opt.errors import ConfigError
from aero_opt.sbo.loop import load_sbo
from aero_opt.study.doe import bump_designs, feasible_bump_codes


def test_hicks_henne_bump_peaks_at_its_centre_and_vanishes_at_the_edges():
    x = np.linspace(0.0, 1.0, 2001)
    for c in (0.2, 0.5, 0.85):
        b = hicks_henne(x, c)
        assert b[0] == pytest.approx(0.0, abs=1e-12) and b[-1] == pytest.approx(0.0, abs=1e-12)
        assert x[np.argmax(b)] == pytest.approx(c, abs=1e-3) and b.max() == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="centre"):
        hicks_henne(x, 1.0)


def test_thickened_outline_contains_the_original_and_adds_the_bump_height():
    foil = load_airfoil("naca:0012")
    t = thickened(foil, [(0.8, 0.01)])
    c0, c1 = np.asarray(foil.coords), np.asarray(t.coords)
    assert np.allclose(c0[:, 0], c1[:, 0])
    assert (np.abs(c1[:, 1]) >= np.abs(c0[:, 1]) - 1e-12).all()
    i = int(np.argmin(np.abs(c0[: len(c0) // 2, 0] - 0.8)))  # upper surface near x = 0.8
    assert c1[i, 1] - c0[i, 1] == pytest.approx(0.01 * hicks_henne(c0[i : i + 1, 0], 0.8)[0], rel=1e-9)


def test_bump_designs_are_seeded_and_bounded():
    foil = load_airfoil("naca:0012")
    a, b = bump_designs(foil, 4, 0.02, seed=3), bump_designs(foil, 4, 0.02, seed=3)
    assert all(np.array_equal(x.coords, y.coords) for x, y in zip(a, b))
    for d in bump_designs(foil, 4, 0.02, seed=3, centres=(0.6, 0.9)):
        dy = np.abs(np.asarray(d.coords)[:, 1]) - np.abs(np.asarray(foil.coords)[:, 1])
        x = np.asarray(d.coords)[:, 0]
        assert dy[x < 0.15].max() < 0.01 * dy.max()  # next to nothing near the nose
    for d in a:
        dy = np.abs(np.asarray(d.coords)[:, 1]) - np.abs(np.asarray(foil.coords)[:, 1])
        assert dy.min() > -1e-12 and 0.0 < dy.max() <= 2 * 0.02 + 1e-12  # at most two bumps


@pytest.mark.slow
def test_feasible_bump_codes_satisfy_the_bounding_constraint():
    from aero_opt.constraint.base import ConstraintContext
    from aero_opt.representation import DEFAULT_MODEL, AutoDecoder
    from aero_opt.study.schema import load_study

    study = load_study("studies/naca0012-bounding-latent.yaml")
    model = AutoDecoder.load(DEFAULT_MODEL, template=study.template, device="cpu")
    from aero_opt.airfoils.sampling import random_points
    from aero_opt.representation.autodecoder import EncodeSettings

    foil = load_airfoil("naca:0012")
    settings = EncodeSettings(init="nearest", steps=300)
    z0 = model.encode(random_points(foil, 150, seed=0), settings).z
    terms = study.build_terms()
    zs = feasible_bump_codes(model, foil, z0, terms, 1, 0.02, 150, seed=0, settings=settings)
    assert len(zs) == 1
    with torch.no_grad():
        ctx = ConstraintContext(surface=model.surface(torch.as_tensor(zs[0], dtype=z0.dtype)).reshape(-1, 2).double(),
                                initial=model.surface(z0).reshape(-1, 2).double())  # fmt: skip
    assert float(terms[0].constraint.values(ctx).max()) <= 1e-3  # the bump DOE tolerance


def test_sbo_rejects_an_unknown_doe_and_a_bad_bump_height(tmp_path):
    from aero_opt.cfd.store import SampleStore

    with SampleStore(tmp_path / "empty.sqlite"):
        pass
    base = {"name": "x", "study": "studies/naca0012-bounding-latent.yaml", "dataset": str(tmp_path / "empty.sqlite"),
            "surrogate_config": "surrogates/gcnn/configs/default.yaml", "out": str(tmp_path / "o"), "initial": ["naca:0012"]}  # fmt: skip
    for extra, match in (({"doe": "sobol"}, "doe: unknown design of experiments 'sobol'; choose one of: latent, bumps"),
                         ({"doe": "bumps", "doe_height": 0.5}, "doe_height"),
                         ({"doe": "bumps", "doe_centres": [0.9, 0.5]}, "doe_centres: expected \\[lo, hi\\]")):  # fmt: skip
        (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, **extra}))
        with pytest.raises(ConfigError, match=match):
            load_sbo(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**base, "doe": "bumps", "doe_height": 0.03}))
    cfg = load_sbo(tmp_path / "s.yaml")
    assert cfg.doe == "bumps" and cfg.doe_height == 0.03


def test_sbo_sample_names_are_content_addressed():
    """An earlier loop's ``naca:0012@sbo1`` in the base dataset must not pass for this round's sample."""
    from aero_opt.sbo.stages import shape_name

    z = np.linspace(-1.0, 1.0, 256)
    a = shape_name("naca:0012", "sbo", 1, z)
    assert a == shape_name("naca:0012", "sbo", 1, z.copy()) and a.startswith("naca:0012@sbo1-")
    assert shape_name("naca:0012", "sbo", 2, z) != a
    assert shape_name("naca:0012", "sbo", 1, z + 1e-9) != a
