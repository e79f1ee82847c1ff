"""One configuration style for every plugin kind (harness.config): every built-in plugin's
parameters are a documented Config dataclass, `harness list --params` shows them, the suite
loader checks them at load time, and plugins without a Config keep working."""

from __future__ import annotations

import dataclasses
import inspect
import json
from typing import Any, ClassVar

import pytest

from harness.cli import main
from harness.config import (
    PluginConfig,
    build_config,
    config_fields,
    configure,
    hp,
    plugin_config,
    plugin_param_names,
    plugin_params,
)
from harness.envs.grid_world import GridSettings, GridWorldEnv
from harness.errors import ConfigError, MapError
from harness.kinds import KINDS
from harness.planning import PathPlanner
from harness.registry import get_registry, validate_params
from harness.suite.load import parse_suite

#: every built-in plugin (the harness's own distribution) of every kind
BUILTIN = [(kind, info.name) for kind in KINDS for info in get_registry().all(kind)
           if info.obj.__module__.startswith("harness_plugins.")]


@pytest.mark.parametrize("kind,name", BUILTIN, ids=[f"{k}-{n}" for k, n in BUILTIN])
def test_every_parameter_is_listed_with_default_and_doc(kind, name, capsys):
    cls = get_registry().get(kind, name)
    config = getattr(cls, "Config", None) if kind == "agent" else plugin_config(cls)
    assert config is not None and dataclasses.is_dataclass(config), \
        f"{kind} {name!r} declares no Config dataclass"
    assert main(["list", "--params", name, "--kind", kind, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    listed = out["hyperparameters"] if kind == "agent" else out["params"]
    fields = config_fields(config)
    assert [p["name"] for p in listed] == [f.name for f in fields]
    for p, f in zip(listed, fields):
        assert p["doc"], f"{kind} {name!r}: parameter {p['name']!r} has no doc (use hp())"
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        assert p["default"] == (list(default) if isinstance(default, tuple) else default)
    if kind != "agent":
        assert plugin_param_names(cls) == [f.name for f in fields]
        with pytest.raises(ConfigError, match=rf"{kind} '{name}' has no parameter 'no_such'"):
            validate_params(kind, name, {"no_such": 1})
        with pytest.raises(ConfigError, match="no parameter 'no_such'"):
            get_registry().create(kind, name, no_such=1)


def test_list_params_table_and_shared_names(capsys):
    assert main(["list", "--params", "floyd"]) == 0
    out = capsys.readouterr().out
    assert "planner 'floyd': 8 parameter(s)" in out and "planner_params" in out
    assert "connect_cells" in out and "'dijkstra'" in out
    assert main(["list", "--params", "none"]) == 0  # a simplifier and an augmentation
    out = capsys.readouterr().out
    assert "simplifier 'none': 0 parameter(s)" in out and "augmentation 'none'" in out
    assert main(["list", "--params", "GridWorld-v0"]) == 0
    assert "max_steps" in capsys.readouterr().out
    assert main(["list", "--params", "flyd"]) == 2
    assert "did you mean 'floyd'" in capsys.readouterr().err


def test_vessel_nav_env_keywords_are_listed_from_its_reference(capsys):
    from harness.envs.nav.env import VesselNavEnv
    from harness.envs.nav.settings import documented_params

    params = documented_params(VesselNavEnv)
    sig = inspect.signature(VesselNavEnv.__init__).parameters
    assert [p["name"] for p in params] == [n for n in sig if n != "self"]
    assert all(p["doc"] for p in params), [p["name"] for p in params if not p["doc"]]
    assert {p["name"]: p["default"] for p in params}["d_max"] == 0.02
    assert main(["list", "--params", "VesselNav-v0", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert listed["kind"] == "env" and len(listed["params"]) == len(params)


def test_grid_env_signature_defaults_are_its_settings():
    sig = inspect.signature(GridWorldEnv.__init__).parameters
    for f in config_fields(GridSettings):
        assert sig[f.name].default == getattr(GridSettings(), f.name), f.name


# -- errors name the plugin; old positional calls still work ---------------------------------
@pytest.mark.parametrize("kind,name,params,needle", [
    ("planner", "floyd", {"connect_cells": 0}, "planner 'floyd': connect_cells must be >= 1"),
    ("planner", "astar", {"penalties": [0.5]}, "planner 'astar': penalties must be finite"),
    ("planner", "floyd", {"method": "bfs"}, "method must be one of dijkstra, floyd-warshall"),
    ("planner", "floyd", {"nodes_x": "a"}, "nodes_x must be a whole number"),
    ("planner", "modified-floyd", {"nodes_xx": 3}, "did you mean 'nodes_x'"),
    ("simplifier", "rdp", {"tolerance": -1}, "simplifier 'rdp': tolerance must be >= 0"),
    ("map", "toy-horizontal", {"seed": -1}, "map 'toy-horizontal': seed must be >= 0"),
    ("map", "gshhs", {"bbox": "1,2,3"}, "map 'gshhs': bounding box"),
    ("augmentation", "her", {"k": 0}, "augmentation 'her': k must be a positive integer"),
    ("augmentation", "d4", {"mode": "often"}, "augmentation 'd4': mode must be 'store' or"),
])
def test_config_errors_name_plugin_and_parameter(kind, name, params, needle):
    with pytest.raises(ConfigError, match=needle):
        validate_params(kind, name, params)
    with pytest.raises(ConfigError, match=needle):
        get_registry().create(kind, name, **params)


def test_required_map_parameters_keep_their_error_type():
    with pytest.raises(MapError, match="map 'gshhs' needs a bounding box"):
        validate_params("map", "gshhs", {})
    with pytest.raises(MapError, match="land_is"):
        validate_params("map", "image", {"path": "x.npy", "bbox": "0,1,0,1", "land_is": "green"})


def test_positional_parameters_follow_the_config_fields():
    reg = get_registry()
    floyd = reg.get("planner", "floyd")(60, None, None, 3, cache=False)
    assert (floyd.nodes_x, floyd.connect_cells, floyd.use_cache) == (60, 3, False)
    gshhs = reg.get("map", "gshhs")("-63.6,-63.5,44.6,44.7", 0.001)
    assert gshhs.bbox == (-63.6, -63.5, 44.6, 44.7) and gshhs.resolution == 0.001
    with pytest.raises(ConfigError, match="given twice"):
        reg.get("planner", "astar")(40, nodes_x=50)


# -- plugins without a Config ---------------------------------------------------------------
class _Legacy(PathPlanner):
    """A planner written before Config: keyword arguments in __init__."""

    name: ClassVar[str] = "legacy"

    def __init__(self, width: int = 3, mode: str = "fast"):
        self.width, self.mode = width, mode


def test_plugins_without_config_are_described_by_their_signature(monkeypatch):
    assert plugin_config(_Legacy) is None
    assert [(p["name"], p["default"]) for p in plugin_params(_Legacy)] == [("width", 3), ("mode", "fast")]
    assert plugin_param_names(_Legacy) == ["width", "mode"]
    monkeypatch.setattr(get_registry(), "get", lambda kind, name: _Legacy)
    assert validate_params("planner", "legacy", {"width": 5}) is None
    with pytest.raises(ConfigError, match="no parameter 'depth'.*accepted: width, mode"):
        validate_params("planner", "legacy", {"depth": 1})


def test_subclass_overriding_init_without_config_uses_its_signature():
    from harness_plugins.planners.base import GraphPlanner

    class Narrow(GraphPlanner):
        """Takes only nodes_x."""

        name: ClassVar[str] = "narrow"

        def __init__(self, nodes_x: int = 30):
            super().__init__(nodes_x)

    assert plugin_param_names(Narrow) == ["nodes_x"]
    assert Narrow().nodes_x == 30 and Narrow().penalties == ()


def test_a_third_party_config():
    @dataclasses.dataclass
    class WidthConfig(PluginConfig):
        width: int = hp(3, "cells")

        def __post_init__(self) -> None:
            if self.width < 1:
                raise ConfigError(f"width must be >= 1, got {self.width}")

    class Wide(PathPlanner):
        """A planner with a Config."""

        name: ClassVar[str] = "wide"
        Config: ClassVar[type] = WidthConfig

        def __init__(self, *args: Any, **params: Any):
            self.config = configure(self, "planner", args, params)

    assert Wide(width=4.0).config.width == 4
    with pytest.raises(ConfigError, match="planner 'wide': width must be >= 1, got 0"):
        Wide(0)
    with pytest.raises(ConfigError, match="planner 'wide': width must be an integer"):
        Wide(width="x")
    assert build_config(WidthConfig, {}, "x").width == 3


# -- the suite loader checks every kind's parameters ------------------------------------------
SUITE = """\
name: cfg
seeds: [0]
agents: [{name: greedy}]
augmentations: AUG
planners: [PAIR]
train_maps: [MAP]
test_maps: [MAP]
env: ENV
"""


@pytest.mark.parametrize("edit,needle", [
    ({"PAIR": "{planner: floyd, planner_params: {connect_cells: 0}}"},
     "cfg.yaml:5: planner 'floyd': connect_cells must be >= 1"),
    ({"PAIR": "{planner: astar, planner_params: {nodes: 40}}"},
     "cfg.yaml:5: planner 'astar' has no parameter 'nodes'"),
    ({"PAIR": "{simplifier: lardp, simplifier_params: {tolerance: -1}}"},
     "cfg.yaml:5: simplifier 'lardp': tolerance must be >= 0"),
    ({"AUG": "[none, {name: her, params: {k: 0}}]"}, "cfg.yaml:4: augmentation 'her': k must be"),
    ({"AUG": "[{name: sar+her, params: {kk: 2}}]"}, "no parameter 'kk'; accepted: k, mode, seed"),
    ({"MAP": "{name: halifax, params: {resolution: -1}}"}, "cfg.yaml:6: map 'halifax': resolution"),
    ({"MAP": "toy-horizontal", "ENV": "{max_steps: 0}"}, "cfg.yaml:8: env: max_steps must be >= 1"),
    ({"MAP": "toy-horizontal", "ENV": "{reward_wall: .inf}"}, "reward_wall must be a finite number"),
])
def test_suite_load_checks_every_plugin_kind(edit, needle):
    text = SUITE
    for key, value in {"AUG": "[none]", "PAIR": "{planner: floyd}", "MAP": "halifax", "ENV": "{}",
                       **edit}.items():
        text = text.replace(key, value)
    with pytest.raises(ConfigError) as err:
        parse_suite(text, "cfg.yaml")
    assert needle in str(err.value)
