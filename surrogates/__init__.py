"""Aerodynamic surrogates (GCNN pressure surrogate, NeuralFoil, OpenFOAM) behind one ``Surrogate`` interface.

Planned in issue 5; nothing is registered yet.
"""
