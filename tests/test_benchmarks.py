"""Helpers of the benchmark scripts: the temporary copy of a shipped YAML, the constraint studies' geometry."""

from __future__ import annotations

import importlib.util

import pytest
import yaml

from aero_opt.errors import ConfigError
from aero_opt.study.schema import load_study
from tests.paths import ROOT


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_copy_is_validated_used_and_removed():
    """benchmarks/temporary_yaml.py: the changed copy of a shipped YAML exists only while a benchmark runs it."""
    temporary_yaml = _script("temporary_yaml").temporary_yaml
    before = set((ROOT / "studies").glob(".bench-*.yaml"))
    raw = yaml.safe_load((ROOT / "studies" / "naca0012-bounding.yaml").read_text())
    raw["verify"] = {**raw["verify"], "templates": ["default"]}
    with temporary_yaml(raw, load_study) as path:
        assert path.startswith("studies/.bench-") and load_study(ROOT / path).verify.templates == ("default",)
    raw["optimizer"]["max_iter"] = -1
    with pytest.raises(ConfigError, match="optimizer.max_iter"):
        with temporary_yaml(raw, load_study):
            pass  # never reached: the copy fails its check first
    assert set((ROOT / "studies").glob(".bench-*.yaml")) == before  # both copies gone


def test_constraint_study_geometry_known_answers():
    """NACA 0012 against itself: ratios 1, symmetric; NACA 0015 (scaled thickness): 1.25 in both ratios."""
    from aero_opt.airfoils.naca import naca

    geometry = _script("constraint_studies").geometry
    n12, n15 = naca("0012", 201).coords, naca("0015", 201).coords
    g = geometry(n12, n12)
    assert g["thickness_ratio"] == pytest.approx(1.0) and g["area_ratio"] == pytest.approx(1.0)
    assert g["asymmetry"] < 1e-9
    g = geometry(n15, n12)
    assert g["thickness_ratio"] == pytest.approx(1.25, rel=1e-3) and g["area_ratio"] == pytest.approx(1.25, rel=1e-3)
    cambered = geometry(naca("2412", 201).coords, n12)
    assert cambered["asymmetry"] > 0.01  # 2 % camber: the sides differ by up to twice the camber line
