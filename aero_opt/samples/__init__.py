"""The surrogate's CFD dataset: a crash-safe sample store and the builder that fills it with OpenFOAM runs."""

from aero_opt.samples.store import Sample, SampleStore

__all__ = ["Sample", "SampleStore"]
