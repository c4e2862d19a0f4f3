"""OpenFOAM as the non-differentiable high-fidelity evaluator ``openfoam``."""
