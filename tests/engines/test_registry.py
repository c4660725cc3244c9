"""Engines found by name through the entry-point group ``vpt.engines``: the project's own three,
a third-party one added by an entry point alone, and the refusals (an unknown name, a factory
whose object breaks the contract)."""

from __future__ import annotations

from importlib import metadata

import pytest

from engines import registry
from engines.contract import EngineConfig
from engines.files import FileEngine
from vpt_common.errors import InputError

TOY = metadata.EntryPoint(name="toy", value="tests.helpers.toy_engine:make", group=registry.GROUP)


@pytest.fixture
def toy_installed(monkeypatch):
    """An entry point as an installed package would declare it; the oracle is not touched."""
    real = metadata.entry_points

    def with_toy(**kwargs):
        found = list(real(**kwargs))
        return [*found, TOY] if kwargs.get("group") == registry.GROUP else found

    monkeypatch.setattr(registry.metadata, "entry_points", with_toy)
    yield
    registry.forget(lambda key: key[0].startswith("toy"))


def test_the_projects_engines_are_entry_points():
    assert {"vpt", "mitsuba", "files"} <= set(registry.available())


@pytest.mark.parametrize("spec, parsed", [("vpt", ("vpt", None)), ("files:/a/b", ("files", "/a/b")),
                                          ("files:C:/x", ("files", "C:/x")), ("toy:", ("toy", ""))])
def test_a_spec_is_a_name_and_an_argument(spec, parsed):
    assert registry.parse_spec(spec) == parsed


def test_an_unknown_engine_is_bad_input_naming_the_group():
    with pytest.raises(InputError, match=r"no such engine.*vpt\.engines"):
        registry.make_engine("no-such-engine")


def test_one_engine_per_spec_and_config(tmp_path):
    a = registry.make_engine(f"files:{tmp_path}")
    assert registry.make_engine(f"files:{tmp_path}") is a
    assert registry.make_engine(f"files:{tmp_path}", EngineConfig(device="gpu")) is not a
    assert isinstance(a, FileEngine) and a.root == tmp_path.resolve()


def test_a_third_party_engine_needs_only_an_entry_point(toy_installed):
    engine = registry.make_engine("toy:0.25")
    assert "toy" in registry.available()
    assert engine.name == "toy" and engine.bias == 0.25


def test_an_object_that_breaks_the_contract_is_refused(monkeypatch):
    class Broken:
        name = "broken"

    monkeypatch.setattr(registry, "factory", lambda name: lambda arg, config: Broken())
    with pytest.raises(TypeError, match="lacks the contract's unsupported, render_range"):
        registry.make_engine("broken")
