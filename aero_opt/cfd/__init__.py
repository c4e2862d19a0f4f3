"""OpenFOAM: locating the installation and running its tools."""

from aero_opt.openfoam_env import openfoam_available, openfoam_env, run_openfoam

__all__ = ["openfoam_available", "openfoam_env", "run_openfoam"]
