import numpy as np
import pytest

from aero_opt.airfoils import (
    UIUC_TEST_AIRFOILS,
    load_airfoil,
    naca,
    naca_set,
    paper_split,
    random_naca_designations,
    random_points,
    random_subset,
    resample,
    uiuc,
    uiuc_set,
)  # fmt: skip
from aero_opt.errors import GeometryError


def test_uiuc_names_offline():
    names = uiuc.names()
    assert len(names) > 1500
    assert {"clarky", "ag24", "e387", "rg15", "sd6060"} <= set(names)


def test_clarky_normalised():
    foil = load_airfoil("uiuc:clarky")
    le = foil.coords[foil.leading_edge_index()]
    te = 0.5 * (foil.coords[0] + foil.coords[-1])
    assert np.allclose(te, (1.0, 0.0), atol=1e-12)
    assert np.linalg.norm(le) < 5e-3
    # Clark Y: 11.7 % thick (UIUC coordinates).
    assert foil.max_thickness() == pytest.approx(0.117, abs=2e-3)


def test_unknown_uiuc_name_suggests():
    with pytest.raises(GeometryError, match="did you mean.*clarky"):
        load_airfoil("uiuc:clarkyy")


def test_fixed_uiuc_test_list_loads():
    assert len(UIUC_TEST_AIRFOILS) == 50 and len(set(UIUC_TEST_AIRFOILS)) == 50
    for name in UIUC_TEST_AIRFOILS:
        assert not name.startswith("naca")
        load_airfoil(f"uiuc:{name}")


def test_resample_counts_and_uniform_arc_length():
    foil = naca("2412", 401)
    for n in (50, 100, 600):
        r = resample(foil, n, "uniform")
        assert r.n_points == n and r.is_closed
        seg = np.linalg.norm(np.diff(r.coords, axis=0), axis=1)
        assert seg.max() / seg.min() < 1.1
    c = resample(foil, 100, "cosine")
    seg = np.linalg.norm(np.diff(c.coords, axis=0), axis=1)
    assert seg[0] < 0.2 * seg.max()


def test_random_points_seeded_and_on_outline():
    foil = naca("0012", 801)
    a, b = random_points(foil, 100, seed=3), random_points(foil, 100, seed=3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, random_points(foil, 100, seed=4))
    dense = resample(foil, 4001).coords
    d = np.min(np.linalg.norm(a[:, None] - dense[None], axis=2), axis=1)
    assert d.max() < 1e-3
    s = random_subset(dense, 50, seed=1)
    assert s.shape == (50, 2) and np.array_equal(s, random_subset(dense, 50, seed=1))


def test_paper_split_seeded_and_disjoint():
    train, test = paper_split(seed=0)
    assert len(train) == 1000 and len(test) == 100
    assert not set(train) & set(test)
    assert paper_split(seed=0) == (train, test)
    assert {len(d) for d in train} == {4, 5}
    for d in random_naca_designations(200, seed=1):
        naca(d, 101).validated()


def test_sets_shapes_and_reproducible():
    train, test = paper_split(seed=0, n_train=20, n_test=5)
    a = naca_set(test, n_points=600)
    assert a.points.shape == (5, 600, 2) and a.names[0] == f"naca:{test[0]}"
    assert np.array_equal(a.points, naca_set(test, n_points=600).points)
    u = uiuc_set(("clarky", "ag24"), n_points=100)
    assert u.points.shape == (2, 100, 2)
    assert np.allclose(0.5 * (u.points[:, 0] + u.points[:, -1]), (1.0, 0.0), atol=1e-9)  # TE midpoint
