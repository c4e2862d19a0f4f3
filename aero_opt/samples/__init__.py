"""The surrogate's CFD dataset: the builder that fills the sample store (aero_opt.cfd.store) with OpenFOAM runs."""

from aero_opt.cfd.store import Sample, SampleStore

__all__ = ["Sample", "SampleStore"]
