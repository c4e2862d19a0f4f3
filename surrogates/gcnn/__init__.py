"""The GCNN pressure surrogate of paper Appendix D: network, training and the registered ``gcnn`` surrogate."""
