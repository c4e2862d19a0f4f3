"""One exception hierarchy for aero-opt.

Every error a user can cause derives from :class:`AeroOptError`; the CLI turns
any of them into one clear line and exit code 2.
"""

from __future__ import annotations


class AeroOptError(Exception):
    """Base class of every aero-opt error."""


class ConfigError(AeroOptError):
    """A configuration value (CLI option, YAML field) is missing or invalid."""


class GeometryError(AeroOptError):
    """An airfoil outline or point cloud is malformed or not an airfoil."""


class MeshError(AeroOptError):
    """A mesh is malformed, inconsistent, or cannot be built or written."""


class CFDError(AeroOptError):
    """An external CFD tool (OpenFOAM) is missing or failed."""


class SurrogateError(AeroOptError):
    """A surrogate was asked for something it cannot do (wrong input, conditions or capability)."""


class OptimizationError(AeroOptError):
    """An optimiser or a study cannot run as configured."""


class AeroOptWarning(UserWarning):
    """Something in the input was ignored or adjusted; the message names it."""


class CheckpointError(ConfigError):
    """A checkpoint file is missing, unreadable, or holds more than plain data (it is never executed)."""
