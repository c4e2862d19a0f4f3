"""Aerodynamic surrogates behind one ``Surrogate`` interface, registered by their YAML names.

Built in: ``gcnn`` (the paper's GCNN pressure surrogate, trained on real CFD), ``neuralfoil``
(NeuralFoil's XFoil-trained network in torch) and ``openfoam`` (the real solver; not differentiable).
"""

from surrogates.base import FlowConditions, Prediction, Surrogate
from surrogates.registry import build_surrogate, register_surrogate, surrogate_class, surrogate_names

__all__ = ["FlowConditions", "Prediction", "Surrogate", "build_surrogate", "register_surrogate", "surrogate_class",
           "surrogate_names"]  # fmt: skip
