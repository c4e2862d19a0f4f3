"""The CFD dataset: store round trip, config validation, real OpenFOAM samples on decoded meshes, a killed build."""

from __future__ import annotations

import dataclasses
import os
import signal
import sqlite3
import subprocess
import sys
import time

from pathlib import Path

import numpy as np
import pytest
import yaml

from aero_opt.cfd.store import Sample, SampleStore, latent_hash
from aero_opt.errors import ConfigError
from aero_opt.samples.build import DatasetConfig, build_dataset

FAST = {"max_iter": 300, "min_iter": 100, "window": 100, "cd_tol": 0.5}  # a pipeline check, not converged physics


def test_store_round_trip_and_counts(tmp_path):
    s = Sample(key="k", spec="naca:0012", source="t", status="converged", conditions={"mach": 0.85, "alpha": 0.0},
               template="coarse", cd=0.05, cl=0.0, surface=np.random.rand(10, 2), cp=np.arange(10.0),
               p=np.arange(10.0), latent=np.ones(4))  # fmt: skip
    with SampleStore(tmp_path / "d.sqlite") as store:
        store.put(s)
        store.put(Sample(key="f", spec="x", source="t", status="failed", reason="mesh", conditions={}, template="coarse"))
        (back,) = store.samples()
        assert store.counts() == {"converged": 1, "failed": 1}
    np.testing.assert_array_equal(back.surface, s.surface)
    np.testing.assert_array_equal(back.cp, s.cp)
    assert back.conditions == s.conditions and back.latent.shape == (4,)
    (tmp_path / "junk.sqlite").write_text("not a database")
    with pytest.raises(ConfigError, match="not a usable CFD dataset"):
        SampleStore(tmp_path / "junk.sqlite")


@pytest.mark.parametrize("raw,message", [({"naca_tran": 3}, "unknown key(s) ['naca_tran']"),
                                         ({"uiuc": -1}, "non-negative integer for uiuc"),
                                         ({"controls": {"max_iters": 5}}, "unknown solver control(s) ['max_iters']"),
                                         ({"conditions": {"mach": "fast"}}, "mach"),
                                         ({"uiuc": 3, "uiuc_where": {"max_thick": 0.1}}, "unknown key(s) ['max_thick'] in uiuc_where"),
                                         ({"uiuc": 3, "uiuc_where": {"max_camber": 2}}, "in (0, 1) for uiuc_where.max_camber (got 2)"),
                                         ({"uiuc": 3, "uiuc_where": [0.1]}, "expected a mapping for uiuc_where"),
                                         ({"uiuc_where": {"max_camber": 0.01}}, "but uiuc is 0"),
                                         ({"bumps": {"count": 2, "hieght": 0.02}}, "unknown key(s) ['hieght'] in bumps"),
                                         ({"bumps": {"count": 2}}, "bumps needs height"),
                                         ({"bumps": {"count": 0, "height": 0.02}}, "positive integer for bumps.count (got 0)"),
                                         ({"bumps": {"count": 2, "height": 0.5}}, "bumps.height: expected a bump height in (0, 0.1]"),
                                         ({"bumps": {"count": 2, "height": 0.02, "centres": [0.9, 0.2]}}, "bumps.centres: expected [lo, hi]"),
                                         ({"bumps": {"count": 2, "height": 0.02, "of": ["naca:00x2"]}}, "bumps.of names 'naca:00x2'"),
                                         ({"bumps": [2]}, "expected a mapping for bumps")])  # fmt: skip
def test_config_errors(raw, message):
    with pytest.raises(ConfigError) as exc:
        DatasetConfig.from_dict(raw, "d.yaml")
    assert message in str(exc.value)


@pytest.mark.parametrize("sel,message", [({"source": "x"}, "latents_from needs db"),
                                         ({"db": "nothere.sqlite"}, "latents_from.db 'nothere.sqlite' does not exist"),
                                         ({"db": "d.sqlite", "stat": ["max_iter"]}, "unknown key(s) ['stat'] in latents_from"),
                                         ({"db": "d.sqlite", "status": "max_iter"}, "expected a list for latents_from.status")])  # fmt: skip
def test_latents_from_errors(tmp_path, monkeypatch, sel, message):
    monkeypatch.chdir(tmp_path)
    SampleStore(tmp_path / "d.sqlite").close()
    with pytest.raises(ConfigError) as exc:
        DatasetConfig.from_dict({"latents_from": sel}, "d.yaml")
    assert str(exc.value).startswith("d.yaml: ") and message in str(exc.value)


def test_latents_from_selects_stored_codes_lowest_cd_first(tmp_path):
    db = tmp_path / "old.sqlite"
    with SampleStore(db) as store:
        for i, (spec, status, cd) in enumerate([("a@opt-1", "max_iter", 0.003), ("b@opt-2", "converged", 0.02),
                                                ("c@opt-3", "max_iter", 0.001), ("d", "converged", 0.05),
                                                ("e@opt-4", "failed", None)]):  # fmt: skip
            store.put(Sample(key=f"{spec}|m", spec=spec, source="batch" if spec != "b@opt-2" else "other",
                             status=status, conditions={}, template="coarse-r20", cd=cd,
                             latent=np.full(4, float(i))))  # fmt: skip
    cfg = DatasetConfig.from_dict({"latents_from": {"db": str(db), "spec": "*@opt*"}}, "d.yaml")
    assert [spec for _, spec, _ in cfg.stored_latents()] == ["c@opt-3", "a@opt-1", "b@opt-2", "e@opt-4"]
    assert cfg.airfoils()[:2] == [("batch", "c@opt-3"), ("batch", "a@opt-1")]
    cfg = DatasetConfig.from_dict({"latents_from": {"db": str(db), "source": "batch", "status": ["max_iter"]}}, "d.yaml")
    picked = cfg.stored_latents()
    assert [spec for _, spec, _ in picked] == ["c@opt-3", "a@opt-1"]
    np.testing.assert_array_equal(picked[0][2], np.full(4, 2.0))
    from aero_opt.samples.build import payloads

    tasks = payloads(cfg, cfg.airfoils(), None, tmp_path / "new.sqlite", latents={s: z for _, s, z in picked})
    assert [t["latent"] for _, t in tasks] == [[2.0] * 4, [0.0] * 4]


def test_latents_from_rejects_a_spec_the_config_also_names_and_takes_a_spec_once(tmp_path):
    """A spec both named (``specs``) and selected by ``latents_from`` would be decoded from the stored code
    under its own name: one clear error. A spec stored under two conditions runs once, at its lower Cd."""
    db = tmp_path / "old.sqlite"
    with SampleStore(db) as store:
        for key, cd, z in (("naca:2412|a", 0.02, 1.0), ("naca:2412|b", 0.01, 2.0), ("x@opt|a", 0.03, 3.0)):
            store.put(Sample(key=key, spec=key.split("|")[0], source="batch", status="converged", conditions={},
                             template="coarse", cd=cd, latent=np.full(4, z)))  # fmt: skip
    with pytest.raises(ConfigError) as exc:
        DatasetConfig.from_dict({"specs": ["naca:2412", "naca:0012"], "latents_from": {"db": str(db)}}, "d.yaml")
    assert str(exc.value).startswith("d.yaml: latents_from selects 1 spec(s) the config also names (naca:2412)")
    cfg = DatasetConfig.from_dict({"specs": ["naca:0012"], "latents_from": {"db": str(db)}}, "d.yaml")
    stored = cfg.stored_latents()
    assert [spec for _, spec, _ in stored] == ["naca:2412", "x@opt"] and stored[0][2][0] == 2.0
    assert sorted(spec for _, spec in cfg.airfoils()) == ["naca:0012", "naca:2412", "x@opt"]


def test_warm_start_takes_the_nearest_stored_fields_or_the_template_solution(tmp_path):
    """Of two converged samples with kept fields, the one whose surface is nearer starts the run, a spec
    can be left out, a sample without fields is never chosen, and the template's own solution wins where
    its surface is nearer still."""
    from aero_opt.samples.build import _field_file, _initial_fields, _save_fields, nearest_stored_fields

    cond = {"mach": 0.85, "alpha": 0.0}
    base = np.stack([np.linspace(0, 1, 5), np.zeros(5)], axis=1)
    folder, db = tmp_path / "d.fields", tmp_path / "d.sqlite"
    with SampleStore(db) as store:
        for key, dy, fields in (("a", 0.01, True), ("b", 0.03, True), ("c", 0.011, False)):
            store.put(Sample(key=key, spec=f"naca:{key}", source="t", status="converged", conditions=cond,
                             template="coarse", cd=0.01, surface=base + [0.0, dy]))  # fmt: skip
            if fields:
                _save_fields(folder, key, {"p": np.full(3, ord(key), dtype=float)})
    assert not _field_file(folder, "c").is_file()
    target = base + [0.0, 0.012]
    fields, spec, d2 = nearest_stored_fields(db, folder, "coarse", cond, target)
    assert spec == "naca:a" and fields["p"][0] == ord("a") and d2 == pytest.approx(0.002**2)
    assert nearest_stored_fields(db, folder, "coarse", cond, target, exclude={"naca:a"})[1] == "naca:b"
    assert nearest_stored_fields(db, folder, "fine", cond, target) is None  # another template: other cells
    warm = tmp_path / "warm.npz"
    np.savez(warm, p=np.zeros(3))
    payload = {"fields_dir": str(folder), "db": str(db), "template": "coarse", "conditions": cond, "warm_start": str(warm)}
    assert _initial_fields(payload, target, base)[1] == "naca:a"  # 0.002 from a, 0.012 from the template
    init, spec = _initial_fields(payload, base + [0.0, 0.001], base)
    assert spec == "" and init["p"][0] == 0.0  # the template's solution is nearer


def test_shipped_batch_50_config_reruns_the_optimised_codes():
    cfg = DatasetConfig.from_yaml("aero_opt/samples/configs/batch-50-optima.yaml")
    items = cfg.stored_latents()
    assert len(items) == 58 and all("@batch-50-optimized" in spec and len(z) == 256 for _, spec, z in items)
    assert cfg.template == "coarse" and cfg.make_controls().trend_tol == 0.001


def test_shipped_r20_capped_config_makes_the_samples_default_yaml_would():
    """r20-capped.yaml names every capped run of the 20 c store outside batch-50, and its tasks are the ones
    default.yaml makes for those airfoils (key, encoding, rule), so default.yaml skips them later."""
    from aero_opt.samples.build import payloads

    root = Path(__file__).resolve().parents[2]
    con = sqlite3.connect(f"file:{root / 'data/cfd-dataset-r20.sqlite'}?mode=ro", uri=True)
    capped = {r[0] for r in con.execute("SELECT spec FROM samples WHERE status = 'max_iter' AND source != 'study-batch-50'")}
    con.close()
    capped_cfg = DatasetConfig.from_yaml(root / "aero_opt/samples/configs/r20-capped.yaml")
    default = DatasetConfig.from_yaml(root / "aero_opt/samples/configs/default.yaml")
    assert set(capped_cfg.specs) == capped and len(capped) == 7
    mine = dict(payloads(capped_cfg, capped_cfg.airfoils(), None))
    theirs = dict(payloads(default, [item for item in default.airfoils() if item[1] in capped], None))
    assert mine.keys() == theirs.keys()
    for key, task in mine.items():
        assert {k: v for k, v in task.items() if k != "source"} == {k: v for k, v in theirs[key].items() if k != "source"}


def test_shipped_config_selects_interleaved_sources():
    cfg = DatasetConfig.from_yaml("aero_opt/samples/configs/default.yaml")
    items = cfg.airfoils()
    assert len(items) == cfg.naca_train + cfg.uiuc
    assert {s for s, _ in items[:10]} == {"naca-train", "uiuc"}
    from aero_opt.airfoils.dataset import UIUC_TEST_AIRFOILS

    assert not {spec.split(":")[1] for src, spec in items if src == "uiuc"} & set(UIUC_TEST_AIRFOILS)


def test_uiuc_where_draws_the_first_airfoils_of_the_seeded_order_that_meet_the_limits(monkeypatch):
    from aero_opt.airfoils import dataset, load_airfoil

    pool = dataset.uiuc_pool()[:80]
    monkeypatch.setattr(dataset, "uiuc_pool", lambda: pool)
    limits = {"max_thickness": 0.1, "max_camber": 0.02}
    cfg = DatasetConfig.from_dict({"uiuc": 5, "uiuc_where": limits, "seed": 3}, "d.yaml")
    names = [spec[5:] for _, spec in cfg.airfoils()]
    order = [str(n) for n in np.random.default_rng(3).permutation(pool)]
    passing = [n for n in order if _meets(load_airfoil(f"uiuc:{n}"), limits)]
    assert names == passing[:5]  # the seeded order, filtered: a larger uiuc extends the same draw
    unlimited = DatasetConfig.from_dict({"uiuc": 5, "seed": 3}, "d.yaml")
    assert [spec[5:] for _, spec in unlimited.airfoils()] == order[:5]


def _meets(foil, limits) -> bool:
    return foil.max_thickness() <= limits["max_thickness"] and foil.max_camber() <= limits["max_camber"]


def test_shipped_low_drag_config_draws_thin_flat_airfoils():
    from aero_opt.airfoils import load_airfoil

    cfg = DatasetConfig.from_yaml("aero_opt/samples/configs/low-drag.yaml")
    items = cfg.airfoils()
    drawn = [spec for src, spec in items if src == "uiuc"]
    assert len(drawn) == cfg.uiuc == 40
    for spec in drawn:
        foil = load_airfoil(spec)
        assert foil.max_thickness() <= 0.09 and foil.max_camber() <= 0.013, spec
    from aero_opt.airfoils.dataset import UIUC_TEST_AIRFOILS

    assert not {spec[5:] for spec in drawn} & set(UIUC_TEST_AIRFOILS)


def test_bump_variants_are_seeded_thickened_members_of_their_parents_family():
    from aero_opt.airfoils import load_airfoil
    from surrogates.gcnn.training import family

    raw = {"specs": ["naca:0012", "naca:2412"], "bumps": {"count": 3, "height": 0.02, "centres": [0.5, 0.95], "of": ["naca:0012"]}}
    cfg = DatasetConfig.from_dict(raw, "d.yaml")
    variants = cfg.bump_variants
    assert len(variants) == 3 and all(spec.startswith("naca:0012@bump-") for spec in variants)
    assert {family(f"{spec}|alpha=0,mach=0.85") for spec in variants} == {"naca:0012"}
    assert sorted(spec for _, spec in cfg.airfoils()) == sorted(["naca:0012", "naca:2412", *variants])
    assert list(DatasetConfig.from_dict(raw, "d.yaml").bump_variants) == list(variants)  # seeded: the same specs again
    assert not set(DatasetConfig.from_dict({**raw, "seed": 1}, "d.yaml").bump_variants) & set(variants)
    parent = load_airfoil("naca:0012").coords
    for outline in variants.values():
        dy = np.abs(outline[:, 1]) - np.abs(parent[:, 1])  # outward on both sides, up to the largest bump
        assert dy.min() >= -1e-12 and 1e-3 < dy.max() <= 2 * 0.02 + 1e-12
        assert np.all(dy[parent[:, 0] < 0.3] < 1e-3)  # centres at 0.5-0.95 c: the nose stays
    every = DatasetConfig.from_dict({**raw, "bumps": {"count": 1, "height": 0.02}}, "d.yaml").bump_variants
    assert sorted(spec.split("@")[0] for spec in every) == ["naca:0012", "naca:2412"]  # default: every named airfoil


def test_a_bump_variant_is_encoded_from_its_own_outline(monkeypatch):
    import json

    from aero_opt.airfoils import sampling
    from aero_opt.errors import GeometryError
    from aero_opt.samples.build import payloads, run_sample

    cfg = DatasetConfig.from_dict({"specs": ["naca:0012"], "bumps": {"count": 1, "height": 0.02}}, "d.yaml")
    outlines = cfg.bump_variants
    ((key, task),) = payloads(cfg, [("bumps", next(iter(outlines)))], None, outlines=outlines)
    seen = []

    def capture(foil, n, seed=0):
        seen.append(foil.coords)
        raise GeometryError("stop here")

    monkeypatch.setattr(sampling, "random_points", capture)
    out = json.loads(run_sample(task))
    assert out["status"] == "failed" and out["reason"] == "stop here"
    np.testing.assert_array_equal(seen[0], next(iter(outlines.values())))


def test_shipped_thick_bumps_config_makes_thick_airfoils_and_their_bounded_variants():
    from aero_opt.airfoils import load_airfoil

    cfg = DatasetConfig.from_yaml("aero_opt/samples/configs/thick-bumps.yaml")
    items = cfg.airfoils()
    variants = cfg.bump_variants
    assert len(items) == len(cfg.specs) * (1 + cfg.bumps["count"]) and len(variants) == 2 * len(cfg.specs)
    for spec, outline in variants.items():
        parent = load_airfoil(spec.split("@")[0])
        assert parent.max_thickness() >= 0.18 - 1e-3, spec
        assert np.all(np.abs(outline[:, 1]) >= np.abs(parent.coords[:, 1]) - 1e-12), spec  # contains its parent


@pytest.mark.usefixtures("openfoam")
def test_build_runs_real_cfd_on_decoded_meshes_and_resumes(tmp_path):
    cfg = DatasetConfig(specs=("naca:2412", "uiuc:clarky", "nothere.dat"), controls=FAST, warm_start=False,
                        points=100)  # fmt: skip
    db = tmp_path / "d.sqlite"
    counts = build_dataset(cfg, db=db, progress=False)
    assert counts["failed"] == 1 and counts["converged"] + counts["max_iter"] == 2
    with SampleStore(db, readonly=True) as store:
        good = store.samples(status=None)
    by_spec = {s.spec: s for s in good}
    bad = by_spec["nothere.dat"]
    assert bad.status == "failed" and "nothere.dat" in bad.reason
    s = by_spec["naca:2412"]
    assert s.surface.shape == (160, 2) and s.cp.shape == (160,) and s.latent.shape == (256,)
    assert np.isfinite(s.cd) and s.iterations >= 100 and s.openfoam != "" and s.wall_time > 0
    assert s.cp.min() < -0.3 and s.cp.max() > 0.8  # suction peak and stagnation, even after a short run
    again = build_dataset(cfg, db=db, progress=False)
    assert again["skipped"] == 3


@pytest.mark.slow
@pytest.mark.usefixtures("openfoam")
def test_killed_build_loses_only_running_cases(tmp_path):
    cfg = {"specs": [f"naca:00{t:02d}" for t in range(8, 16)], "controls": FAST, "warm_start": False, "points": 60,
           "workers": 2, "db": str(tmp_path / "d.sqlite")}  # fmt: skip
    path = tmp_path / "d.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cmd = [sys.executable, "-m", "aero_opt.cli.main", "cfd-dataset", str(path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    n, deadline = 0, time.time() + 400
    while time.time() < deadline and n < 3:
        time.sleep(0.5)
        try:
            with sqlite3.connect(tmp_path / "d.sqlite") as con:
                n = con.execute("SELECT COUNT(*) FROM samples").fetchone()[0]
        except sqlite3.OperationalError:
            continue
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 3 <= n < 8, n
    with sqlite3.connect(tmp_path / "d.sqlite") as con:
        before = dict(con.execute("SELECT key, finished_at FROM samples").fetchall())
    assert subprocess.run(cmd, capture_output=True, text=True, timeout=900).returncode == 0
    with sqlite3.connect(tmp_path / "d.sqlite") as con:
        after = dict(con.execute("SELECT key, finished_at FROM samples").fetchall())
    assert len(after) == 8 and all(after[k] == t for k, t in before.items())


def test_merge_samples_adds_only_new_keys(tmp_path):
    def put(path, keys, source):
        with SampleStore(path) as st:
            for k in keys:
                st.put(Sample(key=k, spec=k, source=source, status="converged", conditions={}, template="coarse", cd=0.1))

    put(tmp_path / "a.sqlite", ["x", "y"], "naca-train")
    put(tmp_path / "b.sqlite", ["y", "z"], "sbo-round-1")
    put(tmp_path / "b.sqlite", ["w"], "uiuc")
    with SampleStore(tmp_path / "a.sqlite") as st:
        assert st.merge_from(tmp_path / "b.sqlite", source_prefix="sbo-") == 1
        assert st.keys() == {"x", "y", "z"}


def test_merge_skips_the_same_cfd_case_under_another_key(tmp_path):
    """A shape merged once under an old name and again under a new one is stored once: the same case
    (surface, template, conditions) on both sides of a train/holdout split would leak."""
    surf = np.column_stack([np.linspace(0.0, 1.0, 8), np.linspace(-0.1, 0.1, 8)])
    old = Sample(key="old", spec="naca:0012@s-optimized", source="study-s", status="converged",
                 conditions={"mach": 0.85, "alpha": 0.0}, template="coarse", cd=0.05, surface=surf)  # fmt: skip
    with SampleStore(tmp_path / "a.sqlite") as st:
        st.put(old)
        renamed = dataclasses.replace(old, key="new", spec=f"naca:0012@s-optimized-{latent_hash(surf.ravel())}",
                                      surface=surf + 1e-9)  # the same case to 1e-7 c  # fmt: skip
        other_flow = dataclasses.replace(renamed, key="new-m08", conditions={"mach": 0.8, "alpha": 0.0})
        other_shape = dataclasses.replace(renamed, key="new-z", surface=surf + 1e-6)
        twice = dataclasses.replace(other_shape, key="new-z2")  # the same new case twice in one call
        assert st.add_new([renamed, other_flow, other_shape, twice]) == 2
        assert st.keys() == {"old", "new-m08", "new-z"}
        assert st.add_new([dataclasses.replace(old, key="x", surface=np.zeros((0, 2)))]) == 1  # no surface: by key only


def test_find_case_matches_surface_template_and_conditions_only(tmp_path):
    """The stored run of a CFD case is found by its surface (to 1e-7 c), template and conditions, whatever its key."""
    surf = np.column_stack([np.linspace(0.0, 1.0, 8), np.linspace(-0.1, 0.1, 8)])
    cond = {"mach": 0.85, "alpha": 0.0}
    with SampleStore(tmp_path / "a.sqlite") as st:
        st.put(Sample(key="a", spec="naca:0012@x", source="t", status="converged", conditions=cond, template="coarse",
                      cd=0.05, cp=np.ones(3), surface=surf))  # fmt: skip
        st.put(Sample(key="b", spec="other", source="t", status="converged", conditions=cond, template="coarse",
                      cd=0.07, surface=surf + 1.0))  # fmt: skip
        found = st.find_case(surf + 5e-8, {"alpha": 0.0, "mach": 0.85}, "coarse")
        assert found is not None and found.key == "a" and found.cd == 0.05 and np.array_equal(found.cp, np.ones(3))
        assert st.find_case(surf + 1e-6, cond, "coarse") is None
        assert st.find_case(surf, {"mach": 0.8, "alpha": 0.0}, "coarse") is None
        assert st.find_case(surf, cond, "default") is None
        assert st.find_case(surf[:4], cond, "coarse") is None  # another surface size


def test_retry_failed_reruns_solver_crashes_wall_time_limits_and_failed_meshes(tmp_path):
    from aero_opt.samples.build import pending

    reasons = {"crash": "rhoCentralFoam failed (exit code 1); started from naca:0012",
               "mesh": "mesh fails checkMesh (3 failed checks: E1=9 E2=52 E3=0 E4=8)", "cap": None,
               "slow": "wall-time limit of 3600 s reached at iteration 41000"}  # fmt: skip
    with SampleStore(tmp_path / "d.sqlite") as store:
        for key, reason in reasons.items():
            store.put(Sample(key=key, spec=key, source="t", status="max_iter" if key == "cap" else "failed", reason=reason,
                             conditions={}, template="coarse"))  # fmt: skip
        store.put(Sample(key="ok", spec="ok", source="t", status="converged", conditions={}, template="coarse", cd=0.1))
        tasks = [(k, {}) for k in ("crash", "mesh", "cap", "slow", "ok", "new")]
        assert [k for k, _ in pending(store, tasks)] == ["new"]
        assert [k for k, _ in pending(store, tasks, retry_failed=True)] == ["crash", "mesh", "slow", "new"]
