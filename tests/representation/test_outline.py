"""Exact baselines (aero_opt.representation.outline): the template's surface on the user's outline, the
interior by the exact energy solve, designs through the outline at z0."""

import numpy as np
import pytest
import torch

from aero_opt.airfoils import load_airfoil
from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.representation.outline import (
    DesignSurface,
    SurfaceMesher,
    distance_to_loop,
    mirror_index,
    outline_of_points,
    surface_on_outline,
    template_leading_edge,
)
from tests.representation.test_surface_modes import Linear  # the stand-in representation


def _dense(foil: Airfoil) -> np.ndarray:
    from aero_opt.airfoils.spline import OutlineSpline

    sp = OutlineSpline(foil)
    return sp.at_arc_length(np.linspace(0.0, sp.length, 40_001))


@pytest.mark.parametrize("spec", ["naca:0012", "naca:2412", "naca:23015", "uiuc:clarky"])
def test_surface_lies_on_the_outline_in_template_order(templates, spec):
    t = templates["coarse"]
    foil = load_airfoil(spec)
    s = surface_on_outline(foil, t)
    assert s.shape == (len(t.surface), 2)
    assert np.max(distance_to_loop(s, _dense(foil))) < 1e-6
    # the template's order and spacing: TE first, upper side, the LE vertex at the outline's LE, lower side
    le = template_leading_edge(t)
    assert np.all(s[1:le, 1] > s[le + 1 :][::-1, 1])
    d_te = np.linalg.norm(_dense(foil) - 0.5 * (foil.coords[0] + foil.coords[-1]), axis=1)
    assert np.linalg.norm(s[le] - _dense(foil)[np.argmax(d_te)]) < 1e-4
    gaps = np.linalg.norm(np.diff(np.vstack([s, s[:1]]), axis=0), axis=1)
    ref = np.linalg.norm(np.diff(np.vstack([t.vertices[t.surface]] * 1 + [t.vertices[t.surface][:1]]), axis=0), axis=1)
    assert np.max(np.abs(gaps / gaps.sum() - ref / ref.sum())) < 2e-3  # the template's distribution


def test_naca0012_gives_the_template_itself_and_symmetric_inputs_stay_symmetric(templates):
    t = templates["coarse"]
    assert np.max(np.abs(surface_on_outline(load_airfoil("naca:0012"), t) - t.vertices[t.surface])) < 2e-5
    le = template_leading_edge(t)
    for spec in ("naca:0006", "naca:0012", "naca:0021"):
        s = surface_on_outline(load_airfoil(spec), t)
        up, lo = s[1:le], s[le + 1 :][::-1]
        assert np.max(np.abs(up[:, 0] - lo[:, 0])) < 1e-6 and np.max(np.abs(up[:, 1] + lo[:, 1])) < 1e-6
        assert abs(s[0, 1]) < 1e-12 and abs(s[le, 1]) < 1e-6


def test_blunt_trailing_edge_vertex_sits_at_the_midpoint(templates):
    t = templates["coarse"]
    c = load_airfoil("naca:2412").coords.copy()
    c[0, 1] += 2e-3
    c[-1, 1] -= 2e-3
    s = surface_on_outline(Airfoil("blunt", c), t)
    np.testing.assert_allclose(s[0], 0.5 * (c[0] + c[-1]), atol=1e-14)


def test_mesher_puts_the_surface_exactly_and_keeps_symmetry(templates):
    t = templates["coarse"]
    m = SurfaceMesher(t)
    s = surface_on_outline(load_airfoil("naca:0015"), t)
    mesh = m.mesh(s)
    np.testing.assert_allclose(mesh.vertices[mesh.surface], s, atol=1e-12)
    assert np.all(mesh.signed_areas() > 0)
    frozen = ~t.movable
    np.testing.assert_array_equal(mesh.vertices[frozen], t.vertices[frozen])
    # The template is mirror-symmetric about the chord line: so is the mesh of a symmetric airfoil.
    from scipy.spatial import cKDTree

    mirror = cKDTree(t.vertices).query(t.vertices * (1.0, -1.0))[1]
    assert np.max(np.abs(t.vertices[mirror] - t.vertices * (1, -1))) < 1e-9
    assert np.max(np.abs(mesh.vertices[mirror] - mesh.vertices * (1, -1))) < 1e-9
    with pytest.raises(Exception, match="160 surface vertices"):
        m.mesh(s[:10])


def test_mesher_reaches_a_highly_cambered_surface_in_steps(templates):
    """NACA 8518 is far from the template's NACA 0012: one energy solve folds cells at the trailing edge (the
    batch's NACA 8518 and 8813 failed checkMesh so), the stepped solve gives a valid mesh on the exact surface."""
    from aero_opt.mesh.quality import mesh_quality

    t = templates["coarse"]
    m = SurfaceMesher(t)
    s = surface_on_outline(load_airfoil("naca:8518"), t)
    with torch.no_grad():
        one = mesh_quality(t.with_vertices(m.vertices(torch.as_tensor(s)).numpy()))
    assert one.E1 + one.E2 + one.E3 + one.E4 > 0  # what the one-step solve gives
    mesh = m.mesh(s)
    q = mesh_quality(mesh)
    assert (q.E1, q.E2, q.E3, q.E4) == (0, 0, 0, 0)
    assert np.all(mesh.signed_areas() > 0)
    np.testing.assert_allclose(mesh.vertices[mesh.surface], s, atol=1e-12)
    frozen = ~t.movable
    np.testing.assert_array_equal(mesh.vertices[frozen], t.vertices[frozen])


def test_mesher_gradient_matches_finite_differences(templates):
    t = templates["tri-coarse"]
    m = SurfaceMesher(t)
    s0 = torch.tensor(t.vertices[t.surface], dtype=torch.float64)
    w = torch.randn(t.n_vertices, 2, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    f = lambda s: (m.vertices(s) * w).sum()  # noqa: E731
    s = s0.clone().requires_grad_(True)
    f(s).backward()
    d = torch.zeros_like(s0)
    d[5, 1] = 1.0
    h = 1e-5
    fd = (f(s0 + h * d) - f(s0 - h * d)) / (2 * h)
    assert float(s.grad[5, 1]) == pytest.approx(float(fd), rel=1e-6)


def test_design_surface_passes_through_the_outline_at_z0(templates):
    t = templates["coarse"]
    model = Linear(t)
    z0 = torch.tensor([0.3, -0.2])
    outline = surface_on_outline(load_airfoil("naca:2412"), t)
    design = DesignSurface.on_outline(model, z0, outline)
    np.testing.assert_allclose(design(z0).reshape(-1, 2).double().numpy(), outline, atol=1e-6)
    z = torch.tensor([0.5, 0.1], requires_grad=True)
    design(z).sum().backward()
    z2 = torch.tensor([0.5, 0.1], requires_grad=True)
    model.surface(z2).sum().backward()
    torch.testing.assert_close(z.grad, z2.grad)  # the residual is fixed: the same gradient


def test_symmetric_design_surface_is_mirror_symmetric_and_starts_at_the_outline(templates):
    from aero_opt.representation.surface_modes import BumpModes

    t = templates["coarse"]
    model, z0 = Linear(t), torch.tensor([0.3, -0.2])
    outline = surface_on_outline(load_airfoil("naca:0012"), t)
    modes = BumpModes(count=4, centres=(0.2, 0.8))
    design = DesignSurface.on_outline(model, z0.double(), outline, modes=modes, symmetric=True)
    m = mirror_index(t)
    np.testing.assert_allclose(design(design.start(z0.double())).numpy().reshape(-1, 2), outline, atol=1e-6)
    x = torch.cat([torch.tensor([0.5, 0.1]), torch.linspace(-1, 1, 8)]).double()  # upper and lower bumps differ
    s = design(x).reshape(-1, 2)
    np.testing.assert_allclose(s[m].numpy() * [1, -1], s.numpy(), atol=1e-14)  # mirror-symmetric exactly
    plain = DesignSurface.on_outline(model, z0.double(), outline, modes=modes)(x).reshape(-1, 2)
    assert float((plain[m] * torch.tensor([1.0, -1.0], dtype=plain.dtype) - plain).abs().max()) > 1e-3  # it was not
    np.testing.assert_allclose(s.numpy(), 0.5 * (plain + plain[m] * torch.tensor([1.0, -1.0], dtype=plain.dtype)).numpy(), atol=1e-14)
    # an outward upper bump and its outward lower twin (a negative coefficient moves the lower side down)
    # give the same symmetric shape: half of each side's own move on both
    up, lo = torch.zeros(10, dtype=torch.float64), torch.zeros(10, dtype=torch.float64)
    up[2 + 1], lo[2 + 4 + 1] = 1.0, -1.0
    up[:2], lo[:2] = z0, z0
    d_up = design(up).reshape(-1, 2) - torch.as_tensor(outline)
    d_lo = design(lo).reshape(-1, 2) - torch.as_tensor(outline)
    assert float(d_up[:, 1].abs().max()) == pytest.approx(0.5 * modes.scale, rel=0.05)
    np.testing.assert_allclose(d_up.numpy(), d_lo.numpy(), atol=1e-14)
    # differentiable: the gradient through the mirror matches central differences
    w = torch.randn(len(t.surface), 2, dtype=torch.float64, generator=torch.Generator().manual_seed(1))
    f = lambda v: (design(v).reshape(-1, 2) * w).sum()  # noqa: E731
    xg = x.clone().requires_grad_(True)
    f(xg).backward()
    h = 1e-6
    for k in (0, 4, 7):
        e = torch.zeros_like(x)
        e[k] = h
        assert float(xg.grad[k]) == pytest.approx(float((f(x + e) - f(x - e)) / (2 * h)), rel=1e-6, abs=1e-9)


def test_symmetric_design_space_rejects_an_asymmetric_airfoil_and_template(templates):
    from aero_opt.errors import ConfigError

    t = templates["coarse"]
    outline = surface_on_outline(load_airfoil("naca:2412"), t)
    with pytest.raises(ConfigError, match="naca:2412 is not symmetric"):
        DesignSurface.on_outline(Linear(t), torch.tensor([0.3, -0.2]), outline, symmetric=True, name="naca:2412")
    bent = t.with_vertices(t.vertices + np.array([0.0, 1e-3]) * (t.vertices[:, :1] > 0.5), name="bent")
    with pytest.raises(ConfigError, match="template 'bent': its surface is not mirror-symmetric"):
        mirror_index(bent)


def test_study_representation_symmetric_is_validated():
    from aero_opt.errors import ConfigError
    from aero_opt.study.schema import parse_study, settings_stamp

    raw = {"name": "s", "initial": "naca:0012", "out": "runs/x", "representation": {"symmetric": True}}
    cfg = parse_study(raw, "s.yaml")
    assert cfg.symmetric and '"symmetric": true' in settings_stamp(cfg)
    assert '"symmetric"' not in settings_stamp(parse_study({**raw, "representation": {}}, "s.yaml"))  # stamps kept
    for rep, message in (({"symmetric": "yes"}, "representation.symmetric: expected true or false"),
                         ({"symmetric": True, "baseline": "latent"}, "representation.baseline: expected outline with representation.symmetric")):  # fmt: skip
        with pytest.raises(ConfigError, match=f"s.yaml: {message}"):
            parse_study({**raw, "representation": rep}, "s.yaml")


def test_outline_of_a_point_cloud(templates):
    t = templates["coarse"]
    foil = load_airfoil("naca:2412")
    dense = _dense(foil)
    rng = np.random.default_rng(0)
    cloud = dense[rng.choice(len(dense), 20_000, replace=False)] + rng.normal(0, 1e-5, (20_000, 2))
    near = surface_on_outline(load_airfoil("naca:2512"), t)  # a nearby surface to order the cloud by
    s = surface_on_outline(outline_of_points(cloud, near), t)
    assert np.max(distance_to_loop(s, dense)) < 2e-4


def test_remesh_puts_another_templates_surface_on_the_design_outline(templates):
    """A design surface of one template re-meshed on another (verify.templates): the same outline, the new
    template's vertex count and order, its leading-edge vertex at the design's leading edge, one cached mesher."""
    from aero_opt.representation.outline import remesh, surface_mesher

    coarse, fine = templates["coarse"], templates["default"]
    design = surface_on_outline(load_airfoil("naca:2412"), coarse)
    mesh = remesh(design, fine)
    s = mesh.vertices[mesh.surface]
    assert s.shape == (len(fine.surface), 2) != design.shape
    assert float(distance_to_loop(s, design).max()) < 2e-4  # on a spline through the coarse polygon
    le = template_leading_edge(fine)
    assert np.linalg.norm(s[le] - design[template_leading_edge(coarse)]) < 2e-3
    np.testing.assert_allclose(mesh.vertices[fine.surface], s)
    assert surface_mesher(fine) is surface_mesher(fine)
