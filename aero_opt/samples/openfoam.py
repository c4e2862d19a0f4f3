"""OpenFOAM as the high-fidelity evaluator behind the ``Surrogate`` interface (not differentiable).

It serves verification ("what does the real solver say about this optimum?") and the new
samples of the SBO loop. :meth:`OpenFOAMEvaluator.predict_mesh` runs the solver on a complete
(decoded) mesh; :meth:`OpenFOAMEvaluator.predict` accepts a bare surface of the template's size
and builds the volume mesh around it by the exact minimiser of L_reg = ||K v||^2 with the
surface held (the same energy the AM layer minimises).
"""

from __future__ import annotations

import numpy as np
import torch

from aero_opt.errors import SurrogateError
from aero_opt.surrogate.base import FlowConditions, Prediction, Surrogate, as_batch


class OpenFOAMEvaluator(Surrogate):
    """Runs ``euler`` (rhoCentralFoam; or ``rans`` when ``conditions.reynolds`` is set and ``case='rans'``).

    Args:
        template: Template whose topology the surfaces and meshes share (default ``coarse``).
        case: ``euler`` (default) or ``rans``.
        controls: Overrides of the case's solver controls (e.g. ``{"max_iter": 20000}``).
        warm_start: Optional ``.npz`` of converged cell fields on the template (see the dataset builder).
    """

    differentiable = False

    def __init__(self, template: str = "coarse", case: str = "euler", controls: dict | None = None,
                 warm_start: str | None = None) -> None:  # fmt: skip
        if case not in ("euler", "rans"):
            raise SurrogateError(f"unknown OpenFOAM case '{case}'; choose one of: euler, rans")
        self.template_name, self.case = template, case
        self.controls = dict(controls or {})
        self.warm_start = warm_start
        self._template = None
        self.last_results: list = []

    @property
    def template(self):
        if self._template is None:
            from aero_opt.mesh.templates import build_template

            self._template = build_template(self.template_name)
        return self._template

    def _conditions(self, conditions: FlowConditions):
        from aero_opt.cfd.conditions import make_conditions

        if self.case == "euler":
            return make_conditions("euler", mach=conditions.mach, alpha=conditions.alpha)
        if conditions.reynolds is None:
            raise SurrogateError("the openfoam surrogate with case 'rans' needs a Reynolds number")
        return make_conditions("rans", reynolds=conditions.reynolds, alpha=conditions.alpha)

    def mesh_from_surface(self, surface: np.ndarray):
        """The template deformed to ``surface`` ``(S, 2)`` (the template's surface size)."""
        tpl = self.template
        if surface.shape != (len(tpl.surface), 2):
            raise SurrogateError(f"the openfoam surrogate on template '{self.template_name}' takes "
                                 f"{len(tpl.surface)} surface vertices (got {surface.shape[0]})")  # fmt: skip
        from aero_opt.representation.outline import surface_mesher

        return surface_mesher(tpl).mesh(surface, name=f"{self.template_name}-deformed")

    def predict_mesh(self, mesh, conditions: FlowConditions, progress=None, initial_fields: dict | None = None,
                     return_fields: bool = False):  # fmt: skip
        """Run the solver on a complete mesh; returns the :class:`CFDResult`. ``progress(iteration, cd)`` is
        called as the run goes (see :func:`aero_opt.cfd.runner.run_cfd`). ``initial_fields`` (cell fields of
        ``mesh``) start the run instead of the template's warm start; ``return_fields`` keeps the final ones."""
        import dataclasses

        from aero_opt.cfd.conditions import SolverControls
        from aero_opt.cfd.runner import run_cfd

        cond = self._conditions(conditions)
        base = dataclasses.asdict(cond.default_controls())
        controls = SolverControls(**{**base, **self.controls})
        init = initial_fields
        if init is None and self.warm_start and self.case == "euler":
            fields = dict(np.load(self.warm_start))
            if all(len(f) == mesh.n_cells for f in fields.values()):
                init = fields
        return run_cfd(mesh, cond, controls, initial_fields=init, progress=progress, return_fields=return_fields)

    def predict(self, surface: torch.Tensor, conditions: FlowConditions) -> Prediction:
        """Real CFD for each surface of ``(S, 2)``/``(B, S, 2)``; a failed run gives NaN (see ``last_results``)."""
        s, _ = as_batch(surface)
        cds, cls, cps = [], [], []
        self.last_results = []
        for surf in s.detach().cpu().double().numpy():
            r = self.predict_mesh(self.mesh_from_surface(surf), conditions)
            self.last_results.append(r)
            ok = r.ok and len(r.cp) == len(surf)
            cds.append(r.cd if r.ok else np.nan)
            cls.append(r.cl if r.ok else np.nan)
            cps.append(np.asarray(r.cp) if ok else np.full(len(surf), np.nan))
        t = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float64)  # noqa: E731
        return Prediction(cp=t(cps), cd=t(cds), cl=t(cls))
