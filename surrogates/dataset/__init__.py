"""The surrogate's CFD dataset: a crash-safe sample store and the builder that fills it with OpenFOAM runs."""

from surrogates.dataset.store import Sample, SampleStore

__all__ = ["Sample", "SampleStore"]
