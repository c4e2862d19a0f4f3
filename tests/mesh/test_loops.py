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
