"""The real solver as the surrogate ``openfoam`` (not differentiable): the core's OpenFOAM evaluator, registered.

Use it for verification runs from a script or as the SBO loop's high-fidelity model: see
:class:`aero_opt.samples.openfoam.OpenFOAMEvaluator`.
"""

from __future__ import annotations

from aero_opt.samples.openfoam import OpenFOAMEvaluator
from aero_opt.surrogate import register_surrogate


@register_surrogate("openfoam")
class OpenFOAMSurrogate(OpenFOAMEvaluator):
    """``surrogate: {name: openfoam, options: {template: coarse, case: euler, controls: {...}}}``."""
