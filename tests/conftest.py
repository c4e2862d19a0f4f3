"""Shared fixtures. OpenFOAM tests skip without OpenFOAM, but fail in CI (CI=true)."""

from __future__ import annotations

import os

import pytest

from aero_opt.openfoam_env import openfoam_available
from tests.paths import ROOT

# The tests name shipped files (studies/, data/, configs) by their paths in the repository, as a user in
# its root would: the session runs there whatever folder pytest was started from.
os.chdir(ROOT)


@pytest.fixture(scope="session")
def openfoam() -> None:
    """Require OpenFOAM's checkMesh; a skip is turned into a failure when CI=true."""
    if not openfoam_available():
        reason = "OpenFOAM (Debian package 'openfoam', v1912) is not installed: checkMesh not on PATH"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"{reason}; in CI the OpenFOAM tests must run")
        pytest.skip(reason)


@pytest.fixture(scope="session")
def templates():
    """All registered templates, built once per session."""
    from aero_opt.mesh.templates import build_template, template_names

    return {name: build_template(name) for name in template_names()}
