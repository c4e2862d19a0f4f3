"""NeuralFoil in torch as the differentiable low-speed viscous surrogate ``neuralfoil``."""
