"""Every registered plugin passes the conformance checks of ``harness.testing``, and the
checks catch broken plugins (each negative test breaks one property on purpose)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest

from harness.agents import agent_hyperparameters
from harness.agents.base import BaseAgent
from harness.augment import BaseAugmentation, Transition, make_augmentation
from harness.config import plugin_param_names
from harness.errors import HarnessError
from harness.maps import GeoMap, MapSource
from harness.planning import PathPlanner, PlanResult, Simplifier
from harness.registry import get_registry
from harness.testing import check_plugin
from harness.testing.agent import check_agent
from harness.testing.augment import check_augmentation
from harness.testing.base import synthetic_map
from harness.testing.geo import check_map, check_planner, check_simplifier

REG = get_registry()

# -- parameters for built-ins that need some (third-party plugins run with defaults) -----

_BOX = "-63.60,-63.50,44.60,44.70"
#: lon/lat points with known land / water (row 0 north, column 0 west)
_KNOWN = {
    "halifax": {"expect_water": [(-63.64, 44.70), (-63.55, 44.62)],  # Bedford Basin, harbour
                "expect_land": [(-63.58, 44.647), (-63.67, 44.60)]},  # peninsula, mainland
    "montreal": {"expect_water": [(-73.85, 45.40)],  # Lac Saint-Louis
                 "expect_land": [(-73.75, 45.47)]},  # Montreal island
    "gshhs": {"bbox": "-63.69,-63.49,44.58,44.73", "resolution": 0.001,
              "expect_water": [(-63.64, 44.70)], "expect_land": [(-63.58, 44.647)]},
    "mix": {"maps": ["halifax", "montreal"]},  # a composite: each part is checked
    # catalogue harbours: a point of water and of land each (checked on the charts)
    "boston": {"expect_water": [(-70.98, 42.33)], "expect_land": [(-71.05, 42.39)]},
    "sydney": {"expect_water": [(151.25, -33.85)], "expect_land": [(151.20, -33.875)]},
}
#: a land quadrant in the north-west of _BOX for the file-based maps
_NW_LAND = {"expect_land": [(-63.59, 44.69)], "expect_water": [(-63.51, 44.61), (-63.59, 44.61),
                                                              (-63.51, 44.69)]}


def _map_params(name: str, tmp_path: Path) -> dict[str, Any]:
    if name == "image":
        mask = np.zeros((20, 20), dtype=bool)
        mask[:10, :10] = True  # row 0 of the file is north
        np.save(tmp_path / "mask.npy", mask)
        return {"path": str(tmp_path / "mask.npy"), "bbox": _BOX, **_NW_LAND}
    if name == "shapefile":
        ring = [[-63.60, 44.65], [-63.55, 44.65], [-63.55, 44.70], [-63.60, 44.70], [-63.60, 44.65]]
        doc = {"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {},
             "geometry": {"type": "Polygon", "coordinates": [ring]}}]}
        (tmp_path / "land.geojson").write_text(json.dumps(doc))
        return {"path": str(tmp_path / "land.geojson"), "bbox": _BOX, "resolution": 0.002,
                **_NW_LAND}
    return dict(_KNOWN.get(name, {}))


def _accepts(cls: Any, param: str) -> bool:
    return param in (plugin_param_names(cls) or ())


def _small_agent_hyperparams(cls: type) -> dict[str, Any]:
    """Small replay and batch so that learning agents update within the check's steps."""
    names = {h["name"] for h in agent_hyperparameters(cls)}
    wanted = {"batch_size": 8, "learning_starts": 8, "buffer_size": 512}
    return {k: v for k, v in wanted.items() if k in names}


# -- every registered plugin -----------------------------------------------------------

@pytest.mark.parametrize("name", REG.names("map"))
def test_map_conforms(name, tmp_path):
    params = _map_params(name, tmp_path)
    try:
        check_map(name, **params)
    except HarnessError as exc:
        if params:
            raise
        pytest.skip(f"map {name!r} needs parameters the conformance test does not know: {exc}")


@pytest.mark.parametrize("name", REG.names("planner"))
def test_planner_conforms(name):
    cls = REG.get("planner", name)
    params = {"nodes_x": 40} if _accepts(cls, "nodes_x") else {}
    check_planner(name, **params)


@pytest.mark.parametrize("name", REG.names("simplifier"))
def test_simplifier_conforms(name):
    check_simplifier(name)


@pytest.mark.parametrize("name", REG.names("augmentation"))
def test_augmentation_conforms(name):
    check_augmentation(name)


@pytest.mark.parametrize("spec, params", [("sar", {"mode": "sample"}), ("d4", {"mode": "sample"}),
                                          ("her", {"k": 2}), ("sar+her", {}), ("her+d4", {})])
def test_builtin_augmentation_variants_conform(spec, params):
    names = spec.split("+")
    if not all(n in REG.names("augmentation") for n in names):
        pytest.skip(f"{spec}: not all parts are registered")
    check_augmentation(make_augmentation(spec, **params))


@pytest.mark.parametrize("name", REG.names("agent"))
def test_agent_conforms(name):
    cls = REG.get("agent", name)
    check_agent(name, **_small_agent_hyperparams(cls))


# -- the checks catch broken plugins -------------------------------------------------

def _straight_line_planner() -> type:
    class StraightLine(PathPlanner):
        """Ignores land: a straight line from start to goal."""

        name: ClassVar[str] = "straight-line"

        def prepare(self, geomap: GeoMap) -> PathPlanner:
            self.geomap = geomap
            return self

        def plan(self, start, goal):
            if np.any(~np.isfinite(np.asarray([*start, *goal], dtype=float))):
                return PlanResult.unreachable("not finite")
            if self.geomap.is_land(*start) or self.geomap.is_land(*goal):
                return PlanResult.unreachable("on land")
            return PlanResult(np.array([start, goal], dtype=float), True)

    return StraightLine


def test_check_planner_catches_a_path_through_land():
    with pytest.raises(AssertionError, match=r"planner plugin 'straight-line' fails \[stays in water\]"):
        check_planner(_straight_line_planner())


def test_check_planner_catches_exceptions_for_bad_points():
    base = REG.get("planner", "astar")

    class Raising(base):
        """Raises on land instead of returning an unreachable result."""

        name: ClassVar[str] = "raising"

        def plan(self, start, goal):
            if self.geomap.is_land(*start):
                raise ValueError("start on land")
            return super().plan(start, goal)

    with pytest.raises(AssertionError, match=r"'raising' fails \[no exceptions\].*start on land"):
        check_planner(Raising, nodes_x=40)


def test_check_planner_catches_wrong_ends():
    base = REG.get("planner", "astar")

    class Shifted(base):
        """Drops the goal point."""

        name: ClassVar[str] = "shifted"

        def plan(self, start, goal):
            r = super().plan(start, goal)
            if r.reachable:
                return PlanResult(r.path[:-1] if len(r.path) > 2 else r.path[:1].repeat(2, 0), True)
            return r

    with pytest.raises(AssertionError, match=r"'shifted' fails \[(ends at goal|path)\]"):
        check_planner(Shifted, nodes_x=40)


class _AddsMidpoints(Simplifier):
    """Puts a midpoint into every segment."""

    name: ClassVar[str] = "adds-midpoints"

    def simplify(self, path, geomap=None):
        p = np.asarray(path, dtype=float)
        if len(p) < 2:
            return p
        mid = (p[:-1] + p[1:]) / 2
        out = np.empty((2 * len(p) - 1, 2))
        out[0::2], out[1::2] = p, mid
        return out


class _DropsLast(Simplifier):
    """Forgets the last point."""

    name: ClassVar[str] = "drops-last"

    def keep_indices(self, path, geomap=None):
        return np.arange(max(len(path) - 1, 1))


class _CutsCorners(Simplifier):
    """Claims to need the map but ignores it: first and last point only."""

    name: ClassVar[str] = "cuts-corners"
    capabilities: ClassVar[dict[str, Any]] = {"needs_map": True}

    def keep_indices(self, path, geomap=None):
        return np.array([0, len(path) - 1]) if len(path) > 1 else np.arange(len(path))


@pytest.mark.parametrize("cls, prop", [(_AddsMidpoints, "subsequence"),
                                       (_DropsLast, "same first and last point"),
                                       (_CutsCorners, "stays in water")])
def test_check_simplifier_catches(cls, prop):
    with pytest.raises(AssertionError, match=rf"simplifier plugin {cls.name!r} fails \[{prop}\]"):
        check_simplifier(cls)


class _FlippedHalifax(MapSource):
    """Halifax with the raster upside down (row 0 south)."""

    name: ClassVar[str] = "flipped-halifax"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def build(self) -> GeoMap:
        from harness.maps import load_map

        m = load_map("halifax", resolution=0.001)
        return GeoMap(m.land[::-1].copy(), m.bbox, m.resolution, self.name)


class _WrongShape(MapSource):
    """A raster that does not cover its box at its resolution."""

    name: ClassVar[str] = "wrong-shape"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def build(self) -> GeoMap:
        return GeoMap(np.zeros((10, 30), dtype=bool), (0.0, 1.0, 0.0, 1.0), 0.1, self.name)


class _NoCapabilities(MapSource):
    """Forgets env_kind."""

    name: ClassVar[str] = "no-capabilities"
    capabilities: ClassVar[dict[str, Any]] = {}


def test_check_map_catches_a_flipped_raster():
    with pytest.raises(AssertionError, match=r"'flipped-halifax' fails \[orientation\]"):
        check_map(_FlippedHalifax, **_KNOWN["halifax"])


def test_check_map_catches_shape_and_capabilities():
    with pytest.raises(AssertionError, match=r"'wrong-shape' fails \[raster shape\].*10 x 30"):
        check_map(_WrongShape)
    with pytest.raises(AssertionError, match=r"'no-capabilities' fails \[capabilities\]"):
        check_map(_NoCapabilities)


class _MirrorsStateNotAction(BaseAugmentation):
    """Mirrors the views east-west but keeps the action: a wrong symmetry."""

    name: ClassVar[str] = "half-mirror"

    def augment(self, episode, env):
        out = list(episode)
        for t in episode:
            out.append(Transition(t.obs[..., ::-1].copy(), t.action, t.reward,
                                  t.next_obs[..., ::-1].copy(), t.terminated, t.truncated, t.info))
        return out


class _WrongReward(BaseAugmentation):
    """Relabels goals but keeps the old reward."""

    name: ClassVar[str] = "wrong-reward"
    stage: ClassVar[int] = 0

    def augment(self, episode, env):
        u = env.unwrapped
        out = list(episode)
        last = episode[-1].info["position"]
        for t in episode:
            prev, pos = t.info["prev_position"], t.info["position"]
            if u.goal_in_view(prev, last):
                out.append(Transition(u.local_view(prev, last), t.action, t.reward + 1.0,
                                      u.local_view(pos, last), t.terminated, False,
                                      {**t.info, "goal": last}))
        return out


def test_check_augmentation_catches_an_unmapped_action():
    with pytest.raises(AssertionError, match=r"'half-mirror' fails \[symmetry\]"):
        check_augmentation(_MirrorsStateNotAction)


def test_check_augmentation_catches_a_wrong_relabelled_reward():
    with pytest.raises(AssertionError, match=r"'wrong-reward' fails \[relabelling\]"):
        check_augmentation(_WrongReward)


class _OutOfRange(BaseAgent):
    """Returns an action past the end of the action space."""

    name: ClassVar[str] = "out-of-range"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": False}

    def act(self, obs, explore=False):
        return self.n_actions


class _Forgetful(BaseAgent):
    """Acts from a seed-dependent constant it does not checkpoint."""

    name: ClassVar[str] = "forgetful"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": False}

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.fixed = int(np.random.default_rng(self.seed).integers(self.n_actions))
        while self.fixed == int(np.random.default_rng(self.seed + 1).integers(self.n_actions)):
            self.fixed = (self.fixed + 1) % self.n_actions

    def act(self, obs, explore=False):
        return self.fixed


class _Overclaims(BaseAgent):
    """Says discrete only but builds for continuous spaces too."""

    name: ClassVar[str] = "overclaims"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": False}

    def __init__(self, observation_space, action_space, seed=0, env_spec=None, **hp):
        type(self).capabilities = {"action_types": {"discrete", "continuous"}, "learns": False}
        try:
            super().__init__(observation_space, action_space, seed, env_spec, **hp)
        finally:
            type(self).capabilities = {"action_types": {"discrete"}, "learns": False}

    def act(self, obs, explore=False):
        return self.random_action()


@pytest.mark.parametrize("cls, prop", [(_OutOfRange, "act"), (_Forgetful, "save/load"),
                                       (_Overclaims, "capabilities")])
def test_check_agent_catches(cls, prop):
    with pytest.raises(AssertionError, match=rf"agent plugin {cls.name!r} fails \[{prop}\]"):
        check_agent(cls)


def test_synthetic_map_layout():
    m = synthetic_map()
    assert m.shape == (160, 200)
    assert m.land[50, 100] and not m.land[30, 170] and not m.land[40, 50]
    # the lake is cut off: its water is not connected to the rest
    from scipy import ndimage

    labels, n = ndimage.label(m.water)
    assert n == 2 and labels[30, 170] != labels[40, 50]


def test_check_plugin_dispatches_by_kind():
    with pytest.raises(AssertionError, match=r"simplifier plugin 'adds-midpoints'"):
        check_plugin("simplifier", _AddsMidpoints)
    with pytest.raises(AssertionError, match=r"planner plugin 'straight-line'"):
        check_plugin("planner", _straight_line_planner())
    with pytest.raises(ValueError, match="unknown plugin kind"):
        check_plugin("nope", "x")
