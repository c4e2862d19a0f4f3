"""Surface-loop helpers (aero_opt.mesh.loops)."""

import numpy as np
import pytest

from aero_opt.mesh.loops import protrusion


def test_protrusion_is_the_distance_outside_and_zero_inside():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    pts = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, -0.2], [2.0, 2.0], [1.0, 0.5]])
    np.testing.assert_allclose(protrusion(pts, square), [0.0, 0.5, 0.2, np.sqrt(2.0), 0.0], atol=1e-12)


def test_a_polygon_on_a_convex_outline_cuts_its_arcs():
    """The vertices of an inscribed polygon lie on the circle; the arcs between them lie outside it by the
    sagitta r (1 - cos(pi / n))."""
    n = 40
    phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    poly = np.column_stack([np.cos(phi), np.sin(phi)])
    t = np.linspace(0.0, 2 * np.pi, 4001)
    circle = np.column_stack([np.cos(t), np.sin(t)])
    assert float(protrusion(circle, poly).max()) == pytest.approx(1 - np.cos(np.pi / n), rel=1e-3)


@pytest.mark.parametrize("orientation", [1, -1])
def test_enclose_moves_only_the_edges_points_leave_and_by_about_their_protrusion(orientation):
    from aero_opt.mesh.loops import enclose

    t = np.linspace(0.0, 2 * np.pi, 4001)[:-1]
    ellipse = np.column_stack([np.cos(t), 0.12 * np.sin(t)])
    poly = ellipse[::100][::orientation]  # 40 vertices on the outline: every arc between them is outside
    dented = poly.copy()
    dented[5, 1] *= 0.9  # one vertex pushed inside
    before = protrusion(ellipse, dented)
    out = enclose(dented, ellipse, clearance=1e-6)
    assert float(protrusion(ellipse, out).max()) == 0.0
    move = np.linalg.norm(out - dented, axis=1)
    assert move.max() <= 2.5 * before.max()  # a vertex of two offending edges takes both moves
    same = enclose(out, ellipse)
    np.testing.assert_array_equal(same, out)  # nothing outside: nothing moves
