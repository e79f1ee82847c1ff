"""Plugin discovery through (faked) entry points: third-party plugins, duplicates, breakage."""

from __future__ import annotations

import importlib.metadata
import json
import types

import pytest

from harness.cli import main
from harness.errors import ConfigError, HarnessError, PluginConflictError, PluginNotFoundError
from harness.hookspecs import hookimpl
from harness.kinds import KINDS
from harness.registry import Registry, get_registry, reset_registry


class FakeDist:
    def __init__(self, name: str, version: str = "1.0"):
        self.metadata = {"Name": name}
        self.version = version


class FakeEntryPoint:
    def __init__(self, name: str, module: object, dist: str, fail: Exception | None = None):
        self.name, self.value, self.group = name, f"{dist.replace('-', '_')}.plugins", "harness"
        self.dist = FakeDist(dist)
        self._module, self._fail = module, fail

    def load(self) -> object:
        if self._fail:
            raise self._fail
        return self._module


def _module(name: str, **hooks) -> types.ModuleType:
    mod = types.ModuleType(name)
    for hook_name, fn in hooks.items():
        setattr(mod, hook_name, hookimpl(fn))
    return mod


def _agent_class(name: str, action_types=("discrete",)) -> type:
    return type(name.title(), (), {"__doc__": f"The {name} agent.\n\nMore text.", "name": name,
                                   "capabilities": {"action_types": set(action_types)}})


@pytest.fixture
def fake_entry_points(monkeypatch):
    """Replace the real entry points with a list the test controls (built-ins included)."""
    real = list(importlib.metadata.entry_points(group="harness"))
    extra: list[FakeEntryPoint] = []

    def entry_points(**kw):
        assert kw == {"group": "harness"}
        return real + extra

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    reset_registry()
    yield extra
    reset_registry()


def test_builtin_plugins_come_through_entry_points():
    reg = Registry.discover(blocked=[])
    eps = {ep.name for ep in importlib.metadata.entry_points(group="harness")}
    assert {"builtin-maps", "builtin-planners", "builtin-agents", "builtin-augmentations"} <= eps
    for info in reg.all():
        assert info.distribution == "vessel-harness"
        assert info.kind in KINDS


def test_third_party_plugin_is_discovered(fake_entry_points):
    cls = _agent_class("wall-follower", ("discrete", "continuous"))
    fake_entry_points.append(FakeEntryPoint("example", _module("ex", register_agents=lambda: [cls]),
                                            "harness-plugin-example"))
    reg = Registry.discover(blocked=[])
    info = reg.info("agent", "wall-follower")
    assert info.obj is cls
    assert info.distribution == "harness-plugin-example"
    assert info.version == "1.0"
    assert info.description == "The wall-follower agent."
    assert set(info.capabilities["action_types"]) == {"discrete", "continuous"}


def test_duplicate_names_error_names_both_distributions(fake_entry_points):
    a, b = _agent_class("twin"), _agent_class("twin")
    fake_entry_points.append(FakeEntryPoint("one", _module("m1", register_agents=lambda: [a]), "dist-one"))
    fake_entry_points.append(FakeEntryPoint("two", _module("m2", register_agents=lambda: [b]), "dist-two"))
    fake_entry_points.append(FakeEntryPoint("ok", _module("m3", register_agents=lambda: [_agent_class("solo")]),
                                            "dist-three"))
    reg = Registry.discover(blocked=[])
    with pytest.raises(PluginConflictError) as err:
        reg.get("agent", "twin")
    assert "dist-one" in str(err.value) and "dist-two" in str(err.value)
    assert reg.get("agent", "solo").name == "solo"
    statuses = {(r["name"], r["distribution"]): r["status"] for r in reg.listing("agent")}
    assert statuses[("twin", "dist-one")] == statuses[("twin", "dist-two")] == "conflict"


def test_broken_import_is_reported_and_others_work(fake_entry_points):
    fake_entry_points.append(FakeEntryPoint("bad", None, "broken-dist", fail=ImportError("no module named zzz")))
    fake_entry_points.append(FakeEntryPoint("good", _module("g", register_agents=lambda: [_agent_class("good")]),
                                            "good-dist"))
    reg = Registry.discover(blocked=[])
    assert reg.get("agent", "good").name == "good"
    (broken,) = [b for b in reg.broken if b.distribution == "broken-dist"]
    assert "bad = broken_dist.plugins" in broken.entry_point
    assert "no module named zzz" in broken.error
    rows = [r for r in reg.listing() if r["status"] == "broken"]
    assert rows and rows[0]["distribution"] == "broken-dist"


def test_raising_hook_is_reported_and_others_work(fake_entry_points):
    def boom():
        raise RuntimeError("hook exploded")

    fake_entry_points.append(FakeEntryPoint("boom", _module("b", register_agents=boom,
                                                            register_maps=lambda: []), "boom-dist"))
    fake_entry_points.append(FakeEntryPoint("good", _module("g", register_agents=lambda: [_agent_class("fine")]),
                                            "good-dist"))
    reg = Registry.discover(blocked=[])
    assert reg.get("agent", "fine")
    (broken,) = [b for b in reg.broken if b.distribution == "boom-dist"]
    assert broken.kind == "agent" and "hook exploded" in broken.error and "register_agents" in broken.error


def test_bad_capabilities_and_missing_name_are_broken(fake_entry_points):
    nameless = type("Nameless", (), {})
    bad_caps = _agent_class("weird", ("teleport",))
    fake_entry_points.append(FakeEntryPoint("x", _module("x", register_agents=lambda: [nameless, bad_caps]),
                                            "x-dist"))
    reg = Registry.discover(blocked=[])
    errors = " | ".join(b.error for b in reg.broken if b.distribution == "x-dist")
    assert "without a `name`" in errors and "action_types" in errors
    with pytest.raises(PluginNotFoundError, match="broken"):
        reg.get("agent", "weird")


def test_unknown_name_lists_known_and_closest(fake_entry_points):
    fake_entry_points.append(FakeEntryPoint("e", _module("e", register_agents=lambda: [
        _agent_class("alpha"), _agent_class("bravo")]), "e-dist"))
    reg = Registry.discover(blocked=[])
    with pytest.raises(PluginNotFoundError) as err:
        reg.get("agent", "alpah")
    msg = str(err.value)
    assert "alpha" in msg and "bravo" in msg and "did you mean 'alpha'" in msg
    with pytest.raises(ConfigError, match="unknown plugin kind"):
        reg.get("widget", "x")


def test_blocking_by_name_and_entry_point(fake_entry_points):
    fake_entry_points.append(FakeEntryPoint("e", _module("e", register_agents=lambda: [
        _agent_class("alpha"), _agent_class("bravo")]), "e-dist"))
    assert "alpha" not in Registry.discover(blocked=["alpha"]).names("agent")
    assert "bravo" in Registry.discover(blocked=["alpha"]).names("agent")
    assert "bravo" not in Registry.discover(blocked=["e"]).names("agent")
    assert "bravo" not in Registry.discover(blocked=["agent:bravo"]).names("agent")


def test_create_rejects_unknown_parameters(fake_entry_points):
    class Tunable:
        """Tunable agent."""

        name = "tunable"
        capabilities = {"action_types": {"discrete"}}

        def __init__(self, lr: float = 0.1):
            self.lr = lr

    fake_entry_points.append(FakeEntryPoint("t", _module("t", register_agents=lambda: [Tunable]), "t-dist"))
    reg = Registry.discover(blocked=[])
    assert reg.create("agent", "tunable", lr=0.5).lr == 0.5
    with pytest.raises(ConfigError, match="no parameter 'lrr'.*accepted: lr"):
        reg.create("agent", "tunable", lrr=0.5)


def test_cli_list_json_and_table(fake_entry_points, capsys):
    fake_entry_points.append(FakeEntryPoint("e", _module("e", register_agents=lambda: [_agent_class("ext")]),
                                            "ext-dist"))
    fake_entry_points.append(FakeEntryPoint("bad", None, "broken-dist", fail=ImportError("gone")))
    assert main(["list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert all({"kind", "name", "distribution"} <= set(r) for r in rows)
    assert any(r["name"] == "ext" and r["distribution"] == "ext-dist" for r in rows)
    assert any(r["status"] == "broken" and r["distribution"] == "broken-dist" for r in rows)
    assert main(["list", "--kind", "agent"]) == 0
    out = capsys.readouterr().out
    assert "ext" in out and "ext-dist" in out and "BROKEN" in out and "gone" in out


def test_cli_no_plugin_blocks(fake_entry_points, capsys, monkeypatch):
    monkeypatch.delenv("HARNESS_NO_PLUGINS", raising=False)
    fake_entry_points.append(FakeEntryPoint("e", _module("e", register_agents=lambda: [_agent_class("ext")]),
                                            "ext-dist"))
    assert main(["--no-plugin", "ext", "list", "--json"]) == 0
    names = [r["name"] for r in json.loads(capsys.readouterr().out)]
    assert "ext" not in names


def test_get_registry_is_cached():
    reset_registry()
    assert get_registry() is get_registry()


def test_a_scenario_set_named_like_a_map_is_refused_by_suites(monkeypatch, tmp_path):
    from harness.scenarios import ScenarioSet
    from harness.suite.load import load_suite

    cls = type("Halifax", (ScenarioSet,), {"__doc__": "Scenarios named like a map.",
                                          "name": "halifax", "build": lambda self: []})
    clash = FakeEntryPoint("clash", _module("clash", register_scenarios=lambda: [cls]),
                           "harness-clash")
    real = importlib.metadata.entry_points

    def entry_points(**kw):  # other groups (pydantic's plugins) pass through
        found = real(**kw)
        return [*found, clash] if kw == {"group": "harness"} else found

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    reset_registry()
    suite = tmp_path / "s.yaml"
    suite.write_text("name: s\nseeds: [0]\nagents: [{name: greedy}]\naugmentations: [none]\n"
                     "train_maps: [halifax]\ntest_maps: [halifax]\n")
    with pytest.raises(HarnessError, match=r"'halifax' is both a map \(vessel-harness\) and a "
                                           r"scenario set \(harness-clash\)"):
        try:
            load_suite(suite)
        finally:
            reset_registry()
