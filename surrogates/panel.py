"""A differentiable Hess-Smith panel method: incompressible potential flow about a closed surface loop.

Constant-strength source panels (one strength per panel) and one vortex strength shared by all panels,
with flow tangency at the panel midpoints and the Kutta condition at the trailing edge (vertex 0 of the
loop, as in every aero-opt surface): the tangential speeds of two panels either side of it are equal. The
system is ``S + 1`` unknowns, solved by one dense ``torch.linalg.solve``, so the result is
differentiable in the vertex positions.

It is the cheap physics a learned transonic surrogate can start from: the GCNN's ``panel`` option feeds
the incompressible Cp at each vertex as one more input. The panel method knows nothing of shocks; the
network learns the compressible correction on top of it. On the shipped Mach 0.85 data it did not help
(35.0 against 25.7 validation counts, ``docs/surrogate-tuning.md``), so the option is off by default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from surrogates.forces import signed_area


@dataclass
class PanelSolution:
    """Hess-Smith solution on ``B`` loops of ``S`` vertices.

    Attributes:
        vt: ``(B, S)`` tangential speed over the freestream speed at each panel midpoint (panel ``i`` joins
            vertex ``i`` and ``i + 1``), signed along the loop's direction.
        cp_vertex: ``(B, S)`` incompressible Cp at each vertex, ``1 - v^2`` with ``v`` the mean of the signed
            tangential speeds of the two panels beside it (so it is about 1 at a stagnation point).
        cl: ``(B,)`` lift coefficient from the circulation, ``2 * Gamma / (V c)`` with the chord ``c = 1``.
    """

    vt: torch.Tensor
    cp_vertex: torch.Tensor
    cl: torch.Tensor


def hess_smith(surface: torch.Tensor, alpha_deg: float = 0.0, kutta_offset: int = 1) -> PanelSolution:
    """Solve incompressible potential flow about closed loops whose vertex 0 is the trailing edge.

    The Kutta condition equates the tangential speeds of panels ``kutta_offset`` and ``S - 1 - kutta_offset``,
    the ``kutta_offset``-th panels from the trailing edge on either side. The default 1 skips the two panels
    beside vertex 0: on decoded meshes the trailing edge is rounded, or the two sides cross within about
    1e-4 chords, and there the condition is ill-posed (on the shipped dataset's first 180 surfaces, 9 went
    below Cp -2.5 with 0, down to -1,596; none with 1).

    Shapes:
        surface: ``(B, S, 2)`` ordered closed loops (either orientation), chord about 1.
    """
    dtype = surface.dtype
    b, s, _ = surface.shape
    p = surface
    q = torch.roll(surface, -1, dims=1)
    d = q - p  # (B, S, 2)
    length = d.norm(dim=-1).clamp_min(1e-12)  # (B, S)
    t = d / length.unsqueeze(-1)  # unit tangent along the loop
    m = torch.stack([-t[..., 1], t[..., 0]], dim=-1)  # unit normal to the left of the tangent
    side = torch.sign(signed_area(surface)).detach()  # +1: counter-clockwise, the outside is on the right
    n_out = -side.view(b, 1, 1) * m  # outward unit normal of each panel
    mid = 0.5 * (p + q)

    # Local coordinates of every midpoint i in the frame of every panel j: (B, S_i, S_j).
    rel = mid.unsqueeze(2) - p.unsqueeze(1)
    xl = (rel * t.unsqueeze(1)).sum(-1)
    yl = (rel * m.unsqueeze(1)).sum(-1)
    lj = length.unsqueeze(1)
    eye = torch.eye(s, dtype=torch.bool, device=surface.device).expand(b, s, s)
    # On the diagonal the midpoint sits on its own panel: use the analytic limits from the outside instead.
    xl_off = torch.where(eye, torch.zeros_like(xl), xl)
    yl_off = torch.where(eye, torch.ones_like(yl), yl)
    r1 = xl_off.square() + yl_off.square()
    r2 = (xl_off - lj).square() + yl_off.square()
    log_term = torch.log(r1 / r2) / (4.0 * math.pi)  # unit source, velocity along the panel
    ang_term = (torch.atan2(yl_off, xl_off - lj) - torch.atan2(yl_off, xl_off)) / (2.0 * math.pi)  # normal to it
    half = 0.5 * side.view(b, 1, 1).expand(b, s, s)
    us = torch.where(eye, torch.zeros_like(log_term), log_term)
    vs = torch.where(eye, -half, ang_term)  # the source's own jump, seen from the outside
    # A unit counter-clockwise vortex sheet: the source's velocity turned by 90 degrees.
    uv = torch.where(eye, half, -ang_term)
    vv = torch.where(eye, torch.zeros_like(log_term), log_term)

    def to_global(u: torch.Tensor, v: torch.Tensor) -> torch.Tensor:  # (B, S_i, S_j, 2)
        return u.unsqueeze(-1) * t.unsqueeze(1) + v.unsqueeze(-1) * m.unsqueeze(1)

    vel_src = to_global(us, vs)
    vel_vort = to_global(uv, vv).sum(2)  # one vortex strength on every panel: (B, S_i, 2)
    a = math.radians(alpha_deg)
    freestream = torch.tensor([math.cos(a), math.sin(a)], dtype=dtype, device=surface.device)

    n_i = n_out.unsqueeze(2)
    t_i = t.unsqueeze(2)
    mat = surface.new_zeros(b, s + 1, s + 1)
    mat[:, :s, :s] = (vel_src * n_i).sum(-1)
    mat[:, :s, s] = (vel_vort * n_out).sum(-1)
    tan_src = (vel_src * t_i).sum(-1)  # (B, S_i, S_j)
    tan_vort = (vel_vort * t).sum(-1)  # (B, S_i)
    # Kutta: the tangential speeds of panels k0 and k1, the kutta_offset-th either side of the trailing edge, cancel.
    k0, k1 = kutta_offset, s - 1 - kutta_offset
    mat[:, s, :s] = tan_src[:, k0] + tan_src[:, k1]
    mat[:, s, s] = tan_vort[:, k0] + tan_vort[:, k1]
    rhs = surface.new_zeros(b, s + 1)
    rhs[:, :s] = -(n_out * freestream).sum(-1)
    rhs[:, s] = -((t[:, k0] + t[:, k1]) * freestream).sum(-1)
    sol = torch.linalg.solve(mat, rhs)
    sigma, gamma = sol[:, :s], sol[:, s]
    vt = (tan_src @ sigma.unsqueeze(-1)).squeeze(-1) + gamma.unsqueeze(-1) * tan_vort + (t * freestream).sum(-1)
    v_vertex = 0.5 * (vt + torch.roll(vt, 1, dims=1))
    circulation = gamma * length.sum(-1)  # counter-clockwise; lift is clockwise circulation
    return PanelSolution(vt=vt, cp_vertex=1.0 - v_vertex.square(), cl=-2.0 * circulation)


PANEL_CP_FLOOR = -3.0


def panel_cp_feature(surface: torch.Tensor) -> torch.Tensor:
    """The Hess-Smith Cp at alpha 0 as a network input: solved in float64, floored at ``PANEL_CP_FLOOR``.

    Potential flow is singular at a sharp convex corner and ill-posed where a thin trailing edge crosses
    itself; of the shipped dataset's 251 converged surfaces, 5 go below Cp -2.5, the two worst to -13 and
    -128. The floor keeps those few from swamping the other inputs; float64 keeps the
    training-time and run-time values the same (float32 differs by up to 4 there).

    Shapes:
        surface: ``(B, S, 2)`` -> ``(B, S)`` in the dtype of ``surface``.
    """
    return hess_smith(surface.double()).cp_vertex.clamp_min(PANEL_CP_FLOOR).to(surface.dtype)
