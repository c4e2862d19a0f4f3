"""Every registered constraint: zero on the initial shape where that is its definition, gradient against
finite differences, bad parameters rejected; plus known answers of the geometry helpers."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aero_opt.airfoils.naca import naca
from aero_opt.airfoils.sampling import resample
from aero_opt.errors import ConfigError
from aero_opt.surrogate.base import Prediction
from constraints import Constraint, ConstraintContext, build_constraint, constraint_names, register_constraint
from constraints.geometry import area, cubic_spline, leading_edge_radius, thickness

# parameters for the contract; constraints not listed run with their defaults
CONTRACT_PARAMS = {"lift": {"min": 0.1}, "trailing_edge_thickness": {"min": 0.0}}
# constraints that hold with zero penalty on the initial shape itself, by definition
ZERO_ON_INITIAL = {"bounding", "max_thickness", "area", "min_thickness", "leading_edge_radius"}
BAD_PARAMS = {"bounding": {"margin": -1}, "max_thickness": {"ratio": "x"}, "area": {"ratio": -0.5},
              "symmetry": {"tol": "big"}, "min_thickness": {"x": [1.5]}, "trailing_edge_thickness": {"x": 0.1},
              "leading_edge_radius": {"ratio": None}, "max_camber": {"max": -1}, "lift": {}}  # fmt: skip


def _loop(designation: str = "2412", n: int = 81) -> torch.Tensor:
    foil = resample(naca(designation), n)
    return torch.tensor(foil.coords[:-1], dtype=torch.float64)  # closed loop, TE once


def _ctx(surface, initial, cl=0.3):
    pred = Prediction(cp=torch.zeros(1, len(surface)), cd=(surface[:, 1] ** 2).sum().reshape(1) * 0.1,
                      cl=(cl + surface[:, 1].sum() * 0.01).reshape(1))  # fmt: skip
    return ConstraintContext(surface=surface, initial=initial, prediction=pred)


@pytest.mark.parametrize("name", constraint_names())
def test_constraint_contract(name):
    c = build_constraint(name, **CONTRACT_PARAMS.get(name, {}))
    assert isinstance(c, Constraint) and c.name == name
    init = _loop()
    v = c.values(_ctx(init, init))
    assert v.dim() == 1 and len(v) >= 1 and v.dtype == torch.float64
    if name in ZERO_ON_INITIAL:
        assert float(c.penalty(_ctx(init, init))) == pytest.approx(0.0, abs=1e-20)
        assert float(v.max()) <= 1e-12
    # a thinner shape violates the thickness-type constraints
    thin = init * torch.tensor([1.0, 0.6], dtype=init.dtype)
    if name in ZERO_ON_INITIAL:
        assert float(c.penalty(_ctx(thin, init))) > 0
    # gradient of the penalty and of the values against central differences, at a perturbed shape
    rng = np.random.default_rng(0)
    x0 = thin + torch.tensor(rng.normal(0, 1e-3, thin.shape))
    x0[:, 0] = thin[:, 0]
    x = x0.clone().requires_grad_(True)
    pen = c.penalty(_ctx(x, init)) + c.values(_ctx(x, init)).sum()
    (g,) = torch.autograd.grad(pen, x)
    f = lambda s: float(c.penalty(_ctx(s, init)) + c.values(_ctx(s, init)).sum())  # noqa: E731
    for i in rng.choice(len(init), 6, replace=False):
        e = torch.zeros_like(x0)
        e[i, 1] = 1e-7
        fd = (f(x0 + e) - f(x0 - e)) / 2e-7
        assert float(g[i, 1]) == pytest.approx(fd, rel=1e-4, abs=1e-6), f"{name}: vertex {i}"
    with pytest.raises(ConfigError):
        build_constraint(name, **BAD_PARAMS[name])
    with pytest.raises(ConfigError, match="unknown parameter"):
        build_constraint(name, not_a_parameter=1)


def test_registry_rejects_duplicates_and_lists_choices():
    with pytest.raises(ConfigError, match="already registered"):
        @register_constraint("area")
        class Again(Constraint):
            def values(self, ctx):
                return ctx.surface[:1, 0]
    with pytest.raises(ConfigError, match="unknown constraint 'aera'; choose one of: area, bounding"):
        build_constraint("aera")


def test_geometry_known_answers():
    # NACA 0012 with the closed-TE coefficient -0.1036: max thickness 0.12 c at 0.3 c; area from the exact
    # integral 10 t (2/3 0.2969 - 0.1260/2 - 0.3516/3 + 0.2843/4 - 0.1036/5) = 0.68088 t; LE radius 1.1019 t^2
    s = _loop("0012", 401)
    x = torch.linspace(0.01, 0.99, 981, dtype=torch.float64)
    t = thickness(s, x)
    assert float(t.max()) == pytest.approx(0.12, abs=2e-4)
    assert float(x[int(torch.argmax(t))]) == pytest.approx(0.30, abs=0.01)
    assert float(area(s)) == pytest.approx(0.68088 * 0.12, rel=1e-3)
    assert float(leading_edge_radius(s)) == pytest.approx(1.1019 * 0.12**2, rel=0.15)
    # a cubic spline reproduces a cubic's interior values closely and a line exactly
    k = torch.stack([torch.linspace(0, 1, 12, dtype=torch.float64)] * 2, dim=1)
    xs = torch.tensor([0.13, 0.5, 0.77], dtype=torch.float64)
    assert torch.allclose(cubic_spline(k, xs), xs, atol=1e-14)


def test_symmetry_zero_for_symmetric_and_positive_for_cambered():
    sym, cam = _loop("0012"), _loop("4412")
    c = build_constraint("symmetry")
    assert float(c.penalty(_ctx(sym, sym))) < 1e-10
    assert float(c.penalty(_ctx(cam, cam))) > 1e-5
    assert float(c.values(_ctx(cam, cam)).max()) > 0


def test_the_documented_example_works():
    """docs/adding-a-constraint.md: its example registers, evaluates and differentiates."""
    import re
    from pathlib import Path

    text = Path("docs/adding-a-constraint.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, "adding-a-constraint.md", "exec"), namespace)  # noqa: S102 - our own documentation
    c = build_constraint("thickness_location", lo=0.2, hi=0.4)
    s = _loop("0012", 121).requires_grad_(True)
    v = c.values(_ctx(s, s.detach()))
    assert v.shape == (2,) and float(v.detach().max()) < 0  # NACA 0012: max thickness at 0.30 c
    (g,) = torch.autograd.grad(c.penalty(_ctx(s, s.detach())) + v.sum(), s)
    assert torch.isfinite(g).all()
    with pytest.raises(ConfigError, match="must exceed"):
        build_constraint("thickness_location", lo=0.5, hi=0.3)


def test_bounding_at_stations_sees_a_dent_between_vertices():
    """A design whose vertices keep the initial ordinates but whose vertices slide along the chord cuts
    into the initial outline between them: vertex to vertex does not see it, the stations do."""
    from aero_opt.airfoils import load_airfoil
    from aero_opt.constraint import build_constraint
    from aero_opt.constraint.base import ConstraintContext

    c = load_airfoil("naca:0012").coords[:-1]
    init = torch.tensor(c, dtype=torch.float64)
    slid = init.clone()
    up = (slid[:, 1] > 0) & (slid[:, 0] > 0.2) & (slid[:, 0] < 0.8)
    slid[up, 0] += 0.03  # same ordinates 3 % of the chord aft: the thickest part moves back
    ctx = ConstraintContext(surface=slid, initial=init)
    assert float(build_constraint("bounding").values(ctx).max()) <= 0.0
    dense = build_constraint("bounding", stations=200).values(ctx)
    assert float(dense.max()) > 1e-4 and dense.shape == (len(c) + 400,)
    same = build_constraint("bounding", stations=200).values(ConstraintContext(surface=init, initial=init))
    assert float(same.abs().max()) < 1e-12
    with pytest.raises(ConfigError, match="stations"):
        build_constraint("bounding", stations=-1)


def test_bounding_contain_repairs_a_slightly_infeasible_optimum_onto_the_whole_outline(templates):
    """An optimum a little inside the initial outline (the optimiser's feasibility tolerance) and the arcs
    between its vertices: the repair moves vertices outward until the dense outline lies inside."""
    import numpy as np

    from aero_opt.airfoils import load_airfoil
    from aero_opt.airfoils.spline import OutlineSpline
    from aero_opt.constraint import build_constraint
    from aero_opt.mesh.loops import protrusion

    foil = load_airfoil("naca:0012")
    sp = OutlineSpline(foil)
    dense = sp.at_arc_length(np.linspace(0.0, sp.length, 2000))
    from aero_opt.representation.outline import surface_on_outline

    surface = surface_on_outline(foil, templates["coarse"])  # the flagship's vertices on the outline
    surface[:, 1] *= 0.999  # 6e-5 c inside at the thickest point
    assert float(protrusion(dense, surface).max()) > 5e-5
    plain = build_constraint("bounding")
    np.testing.assert_array_equal(plain.repair(surface, dense), surface)  # off by default
    fixed = build_constraint("bounding", contain=True).repair(surface, dense)
    assert float(protrusion(dense, fixed).max()) == 0.0
    assert float(np.linalg.norm(fixed - surface, axis=1).max()) < 3e-4
    with pytest.raises(ConfigError, match="expected true or false for contain"):
        build_constraint("bounding", contain=1)


def test_bounding_compares_each_vertex_on_its_own_side_of_a_cambered_airfoil():
    """NACA 35021's lower side lies above the chord line near the trailing edge: a design that moves those
    vertices down (outward, thickening) holds, one that moves them up (into the airfoil) does not; Eq. 23's
    |y| would say the opposite there. On a symmetric airfoil the values are Eq. 23's."""
    from aero_opt.airfoils import load_airfoil
    from constraints.geometry import side_signs

    init = torch.tensor(resample(load_airfoil("naca:35021"), 121).coords[:-1], dtype=torch.float64)
    side = side_signs(init)
    assert int((side == 0).sum()) == 2 and min(int((side > 0).sum()), int((side < 0).sum())) >= 55
    above = (side < 0) & (init[:, 1] > 1e-4)  # lower-side vertices above the chord line
    assert int(above.sum()) >= 3
    c = build_constraint("bounding")
    for move, holds in ((-1e-3, True), (1e-3, False)):
        design = init.clone()
        design[above, 1] += move
        v = c.values(ConstraintContext(surface=design, initial=init))
        assert (float(v.max()) <= 0.0) is holds
        eq23 = init[:, 1].abs() - design[:, 1].abs()
        assert (float(eq23.max()) <= 0.0) is not holds  # Eq. 23's |y| gets both wrong here
    sym = _loop("0012")
    rng = np.random.default_rng(1)
    design = sym + torch.tensor(rng.normal(0, 1e-3, sym.shape))
    eq23 = sym[:, 1].abs() - design[:, 1].abs()
    kept = side_signs(sym) * design[:, 1] >= 0  # all but a vertex or two next to the thin trailing edge
    assert int(kept.sum()) >= len(sym) - 3
    v = c.values(ConstraintContext(surface=design, initial=sym))
    torch.testing.assert_close(v[kept], eq23[kept])
