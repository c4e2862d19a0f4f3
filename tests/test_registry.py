"""The shared Registry: duplicates rejected, unknown names list the choices, lazy built-ins."""

import pytest

from aero_opt.errors import ConfigError
from aero_opt.registry import Registry


def test_register_lookup_and_errors():
    reg: Registry = Registry("widget")
    reg.register("a", description="first")(int)
    reg.add("b", float)
    assert reg.names() == ["a", "b"] and reg.get("a") is int and reg.meta("a") == {"description": "first"}
    assert "b" in reg and "c" not in reg
    with pytest.raises(ConfigError, match="widget 'a' is already registered"):
        reg.add("a", str)
    with pytest.raises(ConfigError, match="unknown widget 'c'; choose one of: a, b"):
        reg.get("c")
    with pytest.raises(ConfigError, match="non-empty string name"):
        reg.add("", str)


def test_check_rejects_unfit_entries():
    def check(name, entry):
        if not callable(entry):
            raise ConfigError(f"{name} is not callable")

    reg: Registry = Registry("thing", check=check)
    with pytest.raises(ConfigError, match="x is not callable"):
        reg.add("x", 3)


def test_builtins_are_imported_lazily():
    import sys

    sys.modules.pop("json.tool", None)
    reg: Registry = Registry("tool", builtins=("json.tool",))
    assert "json.tool" not in sys.modules
    reg.names()
    assert "json.tool" in sys.modules


def test_register_class_sets_the_name():
    reg: Registry = Registry("kind")

    @reg.register_class("nice")
    class Thing:
        pass

    assert Thing.name == "nice" and reg.get("nice") is Thing


def test_subclass_check_admits_subclasses_and_names_the_decorator():
    from aero_opt.optimize.backend import Optimizer
    from aero_opt.registry import subclass_check

    check = subclass_check(Optimizer, "register_optimizer")
    check("fine", type("Fine", (Optimizer,), {}))
    with pytest.raises(ConfigError, match=r"@register_optimizer\('x'\) must decorate an Optimizer subclass"):
        check("x", int)
