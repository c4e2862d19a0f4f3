"""The project's aerodynamic surrogates, plug-ins of the core's ``Surrogate`` interface.

Built in: ``gcnn`` (the paper's GCNN pressure surrogate, trained on real CFD), ``neuralfoil``
(NeuralFoil's XFoil-trained network in torch) and ``openfoam`` (the real solver; not differentiable),
each registered through the ``aero_opt.surrogates`` entry-point group. The interface is re-exported
here for plug-in authors.
"""

from aero_opt.surrogate import (
           FlowConditions,
           Prediction,
           Surrogate,
           build_surrogate,
           register_surrogate,
           surrogate_class,
           surrogate_names,
)

__all__ = ["FlowConditions", "Prediction", "Surrogate", "build_surrogate", "register_surrogate", "surrogate_class",
           "surrogate_names"]  # fmt: skip
