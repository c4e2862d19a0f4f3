"""The surrogate-based optimisation loop of paper Appendix D, Algorithm 1 (``aero-opt sbo``)."""
