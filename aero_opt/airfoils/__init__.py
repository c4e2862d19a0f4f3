"""Airfoil outlines: NACA generators, file readers, the UIUC database, sampling."""

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.dataset import (
    UIUC_TEST_AIRFOILS,
    AirfoilSet,
    naca_set,
    paper_split,
    random_naca_designations,
    uiuc_set,
)  # fmt: skip
from aero_opt.airfoils.naca import naca
from aero_opt.airfoils.readers import read_dat, read_point_cloud
from aero_opt.airfoils.sampling import random_points, random_subset, resample
from aero_opt.airfoils.spec import load_airfoil, load_points
from aero_opt.airfoils.writers import write_dat

__all__ = [
    "Airfoil", "AirfoilSet", "UIUC_TEST_AIRFOILS", "load_airfoil", "load_points", "naca", "naca_set",
    "paper_split", "random_naca_designations", "random_points", "random_subset", "read_dat",
    "read_point_cloud", "resample", "uiuc_set", "write_dat",
]  # fmt: skip
