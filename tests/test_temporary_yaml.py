"""benchmarks/temporary_yaml.py: the changed copy of a shipped YAML exists only while a benchmark runs it."""

from __future__ import annotations

import importlib.util

import pytest
import yaml

from aero_opt.errors import ConfigError
from aero_opt.study.schema import load_study
from tests.paths import ROOT


def _helper():
    spec = importlib.util.spec_from_file_location("temporary_yaml", ROOT / "benchmarks" / "temporary_yaml.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.temporary_yaml


def test_the_copy_is_validated_used_and_removed():
    temporary_yaml = _helper()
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
