"""aero-opt: airfoil shape optimisation on a learned latent representation of CFD meshes."""

from aero_opt.errors import AeroOptError, CFDError, ConfigError, GeometryError, MeshError

__version__ = "0.1.0"

__all__ = ["AeroOptError", "CFDError", "ConfigError", "GeometryError", "MeshError", "__version__"]
