"""Grid sequencing: cell fields mapped between meshes of different refinement."""

import numpy as np
import pytest

from aero_opt.cfd.mapping import cell_centres, map_cell_fields
from aero_opt.errors import CFDError


def test_linear_field_is_mapped_closely(templates):
    coarse, default = templates["coarse"], templates["default"]
    src = cell_centres(coarse)
    fields = {"p": 1e5 + 50.0 * src[:, 0] - 20.0 * src[:, 1],
              "U": np.column_stack([290 + src[:, 1], 3 * src[:, 0], np.zeros(len(src))])}
    out = map_cell_fields(coarse, fields, default)
    dst = cell_centres(default)
    assert out["p"].shape == (default.n_cells,) and out["U"].shape == (default.n_cells, 3)
    exact = 1e5 + 50.0 * dst[:, 0] - 20.0 * dst[:, 1]
    # Inverse-distance weighting of a linear field: error below the local cell size times the gradient.
    near = np.hypot(*dst.T) < 1.0
    assert np.max(np.abs(out["p"][near] - exact[near])) < 4.0
    assert np.allclose(out["U"][:, 2], 0.0)


def test_same_mesh_is_identity(templates):
    m = templates["coarse"]
    p = np.random.default_rng(0).normal(size=m.n_cells)
    assert np.allclose(map_cell_fields(m, {"p": p}, m)["p"], p)


def test_wrong_length_is_rejected(templates):
    with pytest.raises(CFDError, match="source mesh"):
        map_cell_fields(templates["coarse"], {"p": np.zeros(3)}, templates["default"])
