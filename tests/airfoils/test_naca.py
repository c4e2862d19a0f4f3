import numpy as np
import pytest

from aero_opt.airfoils import naca
from aero_opt.airfoils.naca import _camber_5, thickness
from aero_opt.errors import GeometryError


def test_naca0012_thickness_known_answer():
    # Abbott & von Doenhoff tabulate 0.06002 at x = 0.3 for the open-TE section (-0.1015);
    # the closed-TE coefficient -0.1036 lowers it by 5 * 0.12 * 0.0021 * 0.3**4 = 1.0e-5.
    assert thickness(np.array([0.3]), 0.12)[0] == pytest.approx(0.06002 - 1.02e-5, abs=5e-6)  # table rounds to 1e-5
    assert naca("0012", 801).max_thickness() == pytest.approx(0.12, abs=2e-4)


@pytest.mark.parametrize("digits,camber", [("0012", 0.0), ("2412", 0.02), ("4415", 0.04), ("6409", 0.06)])
def test_max_camber_known_answer(digits, camber):
    # the 4-digit mean line peaks at m (the first digit, in hundredths) at p; the outline's midpoint
    # between the surfaces at a given x follows it within the thickness's tilt (under 2e-4 c here)
    assert naca(digits, 801).max_camber() == pytest.approx(camber, abs=2e-4)


def test_closed_trailing_edge_and_normalisation():
    for d in ("0012", "2412", "23012", "24109", "44112"):
        foil = naca(d, 201)
        assert foil.is_closed
        assert np.allclose(foil.coords[0], (1.0, 0.0), atol=1e-12)
        # The nose point of the analytic section is the origin.
        assert np.min(np.linalg.norm(foil.coords, axis=1)) < 1e-12
        foil.validated()


def test_point_count_and_spacing():
    for n in (10, 11, 100, 601):
        assert naca("2412", n).n_points == n
    cos = naca("0012", 101, "cosine").coords[:51, 0]
    uni = naca("0012", 101, "uniform").coords[:51, 0]
    assert np.diff(uni[::-1]).std() < 1e-12  # uniform in x
    assert abs(cos[-2] - cos[-1]) < abs(uni[-2] - uni[-1])  # clustered at the LE


def test_camber_known_answers():
    # NACA 2412: max camber 2 % at 40 % chord; mean line = average of surfaces at equal x (approx.).
    foil = naca("2412", 2001, "uniform")
    up = foil.coords[:1001][::-1]
    lo = foil.coords[1000:]
    x = np.linspace(0.05, 0.95, 91)
    camber = 0.5 * (np.interp(x, up[:, 0], up[:, 1]) + np.interp(x, lo[:, 0], lo[:, 1]))
    assert camber.max() == pytest.approx(0.02, abs=5e-4)
    assert x[np.argmax(camber)] == pytest.approx(0.4, abs=0.03)
    # NACA 230xx: design camber 1.8 % near 15 % chord (Abbott & von Doenhoff, Table of 5-digit mean lines).
    foil = naca("23012", 2001, "uniform")
    up, lo = foil.coords[:1001][::-1], foil.coords[1000:]
    camber = 0.5 * (np.interp(x, up[:, 0], up[:, 1]) + np.interp(x, lo[:, 0], lo[:, 1]))
    assert camber.max() == pytest.approx(0.0184, abs=1e-3)


def test_reflex_mean_line_is_flat_at_the_trailing_edge():
    # Reflex 5-digit mean lines are designed for (near) zero pitching moment: their slope at
    # the TE is far smaller than the standard line's (-k1 m^3 / 6 = -0.0271 for P = 3).
    x = np.array([1.0])
    _, d_std = _camber_5(x, 2, 3, 0)
    _, d_rfx = _camber_5(x, 2, 3, 1)
    assert d_std[0] == pytest.approx(-15.957 * 0.2025**3 / 6, rel=1e-9)
    assert abs(d_rfx[0]) < 0.2 * abs(d_std[0])
    naca("23112", 201).validated()


@pytest.mark.parametrize("bad", ["12", "abcd", "0000", "1012", "23712", "26012x", "20512", "21112"])
def test_bad_designations(bad):
    with pytest.raises(GeometryError, match="naca:"):
        naca(bad)
