"""Exact baselines: the template's surface vertices on the user's own outline, the interior by the exact
energy solve.

A latent code reconstructs an airfoil only approximately (the decoded NACA 0012 is up to 9e-4 c off, and
OpenFOAM gives it lift at alpha 0). :func:`surface_on_outline` instead places the template's surface
vertices on a cubic spline through the input outline, in the template's order and with its distribution
(the same fractions of each side's arc length, the leading-edge vertex at the outline's leading edge), so
the surface *is* the user's airfoil and a symmetric airfoil stays mirror-symmetric. :class:`SurfaceMesher`
then moves the deformation area to that surface by the minimiser of the AM layer's energy (one sparse
factorisation per template, differentiable), which gives a simulation-ready mesh.

A design built on a latent code ``z`` is ``surface(z) + r`` with the fixed residual ``r = outline -
surface(z0)`` of the initial code ``z0`` (:class:`DesignSurface`): at ``z0`` it is the input airfoil, and
constraints that refer to the initial shape see the true outline. With ``symmetric`` every design is made
mirror-symmetric about the chord line (:func:`mirror_index`): for a symmetric airfoil at zero incidence
(ADODG case 1) the design space holds only shapes the flow's own symmetry allows.
"""

from __future__ import annotations

import numpy as np
import torch

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.spline import OutlineSpline
from aero_opt.errors import ConfigError
from aero_opt.mesh.loops import distance_to_loop  # noqa: F401  (part of this module's API)
from aero_opt.mesh.model import Mesh

#: Mesh post-processing names: ``outline`` (the default of encode and studies) and the paper's latent-only ones.
BASELINES = ("outline", "latent")


def _side_fractions(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length of a polyline ``(k, 2)`` as fractions of its length, ``(k,)`` from 0 to 1."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return s / s[-1]


def template_leading_edge(template: Mesh) -> int:
    """Position in ``template.surface`` of its leading-edge vertex (farthest from the trailing edge)."""
    s = template.vertices[template.surface]
    return int(np.argmax(np.linalg.norm(s - s[0], axis=1)))


def surface_on_outline(airfoil: Airfoil, template: Mesh) -> np.ndarray:
    """The template's surface vertices placed on ``airfoil``'s outline, ``(S, 2)`` in template order.

    Each side (trailing edge to leading edge on the upper surface, back on the lower) gets the template's
    vertices at the same fractions of its arc length, measured on a cubic spline through the outline; the
    leading-edge vertex sits at the outline's leading edge (the point farthest from the trailing edge) and
    the trailing-edge vertex at the midpoint of the outline's ends (for a blunt trailing edge, half its
    thickness from either end).
    """
    ts = template.vertices[template.surface]
    le = template_leading_edge(template)
    up = _side_fractions(ts[: le + 1])  # TE -> LE
    lo = _side_fractions(np.vstack([ts[le:], ts[:1]]))  # LE -> TE
    sp = OutlineSpline(airfoil)
    s_le = sp.arc_length_of(sp.leading_edge_parameter())
    s_up = up * s_le
    s_lo = s_le + lo * (sp.length - s_le)
    out = np.empty_like(ts)
    out[: le + 1] = sp.at_arc_length(s_up)
    out[le:] = sp.at_arc_length(s_lo[:-1])
    out[0] = 0.5 * (airfoil.coords[0] + airfoil.coords[-1])
    return out


def outline_of_points(points: np.ndarray, surface: np.ndarray, name: str = "point cloud", bins: int = 400) -> Airfoil:
    """An ordered outline ``Airfoil`` of an unordered point cloud ``(P, 2)``, ordered along a surface
    ``(S, 2)`` close to it (a decoded one, in Selig order): each point takes the arc-length position of
    its nearest point on that polygon, and the points are averaged in ``bins`` equal bins of it (dense
    clouds are smoothed, not interpolated through every point). The ends join at the trailing edge."""
    loop = np.vstack([surface, surface[:1]])
    seg = np.diff(loop, axis=0)
    s_loop = np.concatenate([[0.0], np.cumsum(np.linalg.norm(seg, axis=1))])
    pos = np.empty(len(points))
    best = np.full(len(points), np.inf)
    for k in range(len(seg)):  # nearest point on each segment, vectorised over the points
        d = seg[k]
        t = np.clip(((points - loop[k]) @ d) / max(float(d @ d), 1e-30), 0.0, 1.0)
        dist = np.linalg.norm(points - (loop[k] + t[:, None] * d), axis=1)
        closer = dist < best
        best[closer], pos[closer] = dist[closer], s_loop[k] + t[closer] * np.linalg.norm(d)
    frac = pos / s_loop[-1]
    edges = np.linspace(0.0, 1.0, min(bins, max(len(points) // 2, 8)) + 1)
    idx = np.clip(np.searchsorted(edges, frac, side="right") - 1, 0, len(edges) - 2)
    count = np.bincount(idx, minlength=len(edges) - 1)
    keep = count > 0
    mean = np.column_stack([np.bincount(idx, weights=points[:, j], minlength=len(edges) - 1) for j in (0, 1)])
    pts = mean[keep] / count[keep, None]
    if len(pts) < 8:
        raise ConfigError(f"{name}: too few points along the outline ({len(pts)} bins hold points) for an exact baseline")
    te = surface[0]
    pts = np.vstack([te, pts, te])
    return Airfoil(name, pts)


class SurfaceMesher:
    """The template with its surface at given positions and the deformation area by the exact energy
    solve (:class:`~aero_opt.representation.active_model.ExactEnergySolve`, factorised once).

    Args:
        template: The template mesh (its surface vertex count ``S`` fixes the input size).
    """

    def __init__(self, template: Mesh, dtype=torch.float64) -> None:
        from aero_opt.representation.active_model import ExactEnergySolve
        from aero_opt.representation.kmatrix import build_k_matrix

        self.template = template
        self.dtype = dtype
        self._solve = ExactEnergySolve(template, build_k_matrix(template), dtype=dtype)
        self._surface = torch.as_tensor(np.array(template.surface))

    def vertices(self, surface: torch.Tensor) -> torch.Tensor:
        """All vertices ``(N, 2)``/``(B, N, 2)`` for surfaces ``(S, 2)``/``(B, S, 2)``, differentiable."""
        single = surface.dim() == 2
        s = surface.reshape(-1, len(self.template.surface), 2).to(self.dtype)
        base = torch.tensor(np.array(self.template.vertices), dtype=self.dtype).expand(s.shape[0], -1, -1)
        v = base.index_copy(1, self._surface, s)
        v = self._solve(v)
        return v[0] if single else v

    def mesh(self, surface: np.ndarray | torch.Tensor, name: str | None = None) -> Mesh:
        """The simulation-ready mesh whose surface is ``surface`` ``(S, 2)``."""
        s = torch.as_tensor(np.asarray(surface, dtype=float) if not torch.is_tensor(surface) else surface.detach())
        if s.shape != (len(self.template.surface), 2):
            raise ConfigError(f"template '{self.template.name}' has {len(self.template.surface)} surface vertices "
                              f"(got a surface of shape {tuple(s.shape)})")  # fmt: skip
        with torch.no_grad():
            v = self.vertices(s).cpu().numpy()
        mesh = self.template.with_vertices(v, name=name or f"{self.template.name}-on-outline")
        err = _errors(mesh)
        return mesh if err == 0 else self._in_steps(s.double().cpu().numpy(), mesh, err)

    def _in_steps(self, surface: np.ndarray, one_shot: Mesh, one_shot_errors: int) -> Mesh:
        """``surface`` reached in 2, 4 or 8 equal steps, each an exact energy solve on the previous step's mesh
        (its own K matrix): what a surface far from the template's (an 8 %-cambered airfoil) needs where the
        one-step solve folds cells. The first step count whose mesh has no checkMesh error wins; else the one
        with the fewest (``one_shot`` with its ``one_shot_errors`` included)."""
        from aero_opt.representation.active_model import ExactEnergySolve
        from aero_opt.representation.kmatrix import build_k_matrix

        start = np.asarray(self.template.vertices, dtype=float)[self.template.surface]
        best, best_err = one_shot, one_shot_errors
        for steps in STEPS:
            cur = self.template
            for i in range(1, steps + 1):
                solve = ExactEnergySolve(cur, build_k_matrix(cur), dtype=self.dtype)
                v = torch.tensor(np.array(cur.vertices), dtype=self.dtype)
                v[self._surface] = torch.as_tensor(start + i / steps * (surface - start), dtype=self.dtype)
                with torch.no_grad():
                    cur = cur.with_vertices(solve(v[None])[0].cpu().numpy(), name=one_shot.name)
            err = _errors(cur)
            if err < best_err:
                best, best_err = cur, err
            if err == 0:
                break
        return best


STEPS = (2, 4, 8)  # step counts tried, in order, when the one-step solve leaves checkMesh errors


def _errors(mesh: Mesh) -> int:
    """checkMesh's error count of ``mesh`` (E1-E4 of :func:`~aero_opt.mesh.quality.mesh_quality`)."""
    from aero_opt.mesh.quality import mesh_quality

    q = mesh_quality(mesh)
    return q.E1 + q.E2 + q.E3 + q.E4


_MESHERS: dict[tuple[str, int, int], SurfaceMesher] = {}


def surface_mesher(template: Mesh) -> SurfaceMesher:
    """The :class:`SurfaceMesher` of ``template``, factorised once per process (by template name and size)."""
    key = (template.name, len(template.vertices), template.n_cells)
    if key not in _MESHERS:
        _MESHERS[key] = SurfaceMesher(template)
    return _MESHERS[key]


def remesh(surface: np.ndarray, template: Mesh, name: str | None = None) -> Mesh:
    """The mesh of ``template`` whose surface lies on the outline of ``surface`` ``(S', 2)`` (a design surface
    of any template, in template order): the same airfoil on an independent mesh, its surface vertices placed
    by :func:`surface_on_outline` on a cubic spline through ``surface``."""
    loop = np.asarray(surface, dtype=float)
    outline = Airfoil(name or "design", np.vstack([loop, loop[:1]]))
    return surface_mesher(template).mesh(surface_on_outline(outline, template), name=name or f"{template.name}-remeshed")


def mirror_index(template: Mesh, tol: float = 1e-9) -> np.ndarray:
    """The mirror partner of each surface vertex of a symmetric template, ``(S,)``: vertex ``k`` (counted
    from the trailing edge along the upper side) mirrors vertex ``(S - k) mod S`` about ``y = 0``.

    Raises :class:`ConfigError` naming the template when its surface is not mirror-symmetric within ``tol``.
    """
    s = np.asarray(template.vertices, dtype=float)[template.surface]
    m = (-np.arange(len(s))) % len(s)
    gap = mirror_gap(s, m)
    if gap > tol:
        raise ConfigError(f"template '{template.name}': its surface is not mirror-symmetric (vertices {gap:.1e} c "
                          f"off their mirror partners; at most {tol:g} expected for a symmetric design space)")  # fmt: skip
    return m


def mirror_gap(surface: np.ndarray, mirror: np.ndarray) -> float:
    """How far a surface ``(S, 2)`` is from its mirror image about ``y = 0`` (vertex ``k`` against
    ``mirror[k]``): the largest coordinate difference, in chords."""
    return float(np.abs(np.asarray(surface)[mirror] * [1.0, -1.0] - surface).max())


def symmetrised(surface: torch.Tensor, mirror: torch.Tensor) -> torch.Tensor:
    """The mean of ``surface`` ``(..., S, 2)`` and its mirror image about ``y = 0`` (vertex ``k`` paired with
    ``mirror[k]``, :func:`mirror_index`): exactly mirror-symmetric, differentiable, and ``surface`` itself
    when that is symmetric already."""
    flip = torch.tensor([1.0, -1.0], dtype=surface.dtype, device=surface.device)
    return 0.5 * (surface + surface.index_select(-2, mirror.to(surface.device)) * flip)


class DesignSurface:
    """The design surface of a design vector: the decoded surface of its latent code plus a fixed residual,
    plus (optionally) linear surface modes (:mod:`aero_opt.representation.surface_modes`).

    The design vector is ``x = [z, b]``: the latent code ``z`` ``(d,)`` and ``K`` mode coefficients ``b``
    (none without modes). A latent code alone is accepted too (its coefficients are 0), so codes from an
    encoder or a design of experiments need no padding; :meth:`start` pads one into a design vector.

    Args:
        surface_fn: The representation's ``surface`` (latent ``(B, d)`` -> ``(B, S, 2)``).
        residual: ``(S, 2)`` added to every decoded surface (``None``: the latent-only design).
        basis: ``(K, S, 2)`` surface modes (``None``: no modes).
        latent_dim: ``d`` (needed with ``basis``).
        prefixes: The mode counts a shorter design vector may carry (its missing coefficients are 0):
            ``(0, K)`` by default; a stack of bump sets gives each set's running total.
        mirror: ``(S,)`` mirror partners (:func:`mirror_index`): every surface is made symmetric
            (:func:`symmetrised`) after the residual and the modes are added (``None``: as it is).
    """

    def __init__(self, surface_fn, residual: torch.Tensor | None = None, basis: torch.Tensor | None = None,
                 latent_dim: int | None = None, prefixes: tuple[int, ...] | None = None,
                 mirror: np.ndarray | torch.Tensor | None = None) -> None:  # fmt: skip
        if basis is not None and latent_dim is None:
            raise ValueError("surface modes need the latent dimension")
        self.surface_fn = surface_fn
        self.residual = residual
        self.basis = None if basis is None else torch.as_tensor(basis, dtype=torch.float64)
        self.latent_dim = latent_dim
        self.prefixes = tuple(prefixes) if prefixes is not None else (0, self.n_modes)
        self.mirror = None if mirror is None else torch.as_tensor(np.asarray(mirror), dtype=torch.long)

    @property
    def lengths(self) -> tuple[int, ...]:
        """The lengths :meth:`start` accepts: ``d`` plus each of :attr:`prefixes`."""
        return tuple((self.latent_dim or 0) + p for p in self.prefixes) if self.basis is not None else ()

    @property
    def n_modes(self) -> int:
        """``K``, the number of surface-mode coefficients after the latent code."""
        return 0 if self.basis is None else len(self.basis)

    def start(self, z: torch.Tensor) -> torch.Tensor:
        """``z`` as a design vector ``(d + K,)``: a latent code ``(d,)`` gets zero mode coefficients, and a
        design vector of the first bump sets of a stack (a length in :attr:`lengths`) zeros for the rest."""
        z = torch.as_tensor(z)
        if self.basis is None or z.shape[-1] == self.latent_dim + self.n_modes:
            return z
        if z.shape[-1] not in self.lengths:
            raise ValueError(f"expected a latent code of {self.latent_dim} or a design vector of "
                             f"{' or '.join(str(n) for n in self.lengths[1:])} numbers (got {z.shape[-1]})")  # fmt: skip
        pad = self.latent_dim + self.n_modes - z.shape[-1]
        return torch.cat([z, z.new_zeros(z.shape[:-1] + (pad,))], dim=-1)

    def __call__(self, z: torch.Tensor) -> torch.Tensor:
        b = None
        if self.basis is not None and z.shape[-1] != self.latent_dim:
            z, b = z[..., : self.latent_dim], z[..., self.latent_dim :]
        s = self.surface_fn(z)
        if self.residual is not None:
            s = s + self.residual.to(device=s.device, dtype=s.dtype)
        if b is not None:
            s = s + torch.einsum("...k,ksc->...sc", b.to(s.dtype), self.basis.to(device=s.device, dtype=s.dtype))
        return s if self.mirror is None else symmetrised(s, self.mirror)

    @classmethod
    def on_outline(cls, model, z0: torch.Tensor, outline: np.ndarray, modes=None, symmetric: bool = False,
                   name: str = "the initial airfoil") -> "DesignSurface":  # fmt: skip
        """The design space through the exact outline ``(S, 2)`` at ``z0``, with the surface modes of
        ``modes`` (a :class:`~aero_opt.representation.surface_modes.BumpModes` or ``BumpStack``) when given;
        ``symmetric``: every design mirror-symmetric, which needs a symmetric template and a symmetric
        ``outline`` (else :class:`ConfigError` naming ``name``: the design would not start at it)."""
        mirror = None
        if symmetric:
            mirror = mirror_index(model.template)
            gap = mirror_gap(outline, mirror)
            if gap > SYMMETRIC_TOL:
                raise ConfigError(f"representation.symmetric: {name} is not symmetric (its sides differ by {gap:.1e} c, "
                                  f"at most {SYMMETRIC_TOL:g} c expected); drop symmetric or start from a symmetric airfoil")  # fmt: skip
        with torch.no_grad():
            s0 = model.surface(z0.reshape(1, -1)).reshape(-1, 2).double().cpu()
        basis = prefixes = None
        if modes is not None:
            from aero_opt.representation.surface_modes import bump_basis

            basis = torch.as_tensor(bump_basis(outline, template_leading_edge(model.template), modes))
            prefixes = modes.prefixes
        return cls(model.surface, torch.as_tensor(outline, dtype=torch.float64) - s0, basis=basis,
                   latent_dim=int(z0.numel()) if modes is not None else None, prefixes=prefixes, mirror=mirror)  # fmt: skip


SYMMETRIC_TOL = 1e-6  # chords: how far a symmetric design space's initial outline may be from its mirror image
