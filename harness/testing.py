"""Conformance checks for plugin authors (public module ``harness.testing``).

Each ``check_*`` function exercises one plugin through the protocol the harness relies on
and raises :class:`AssertionError` naming the plugin and the property that failed;
it returns ``None`` when the plugin conforms. Use them in your package's tests::

    from harness.testing import check_agent, check_map, check_planner
    from my_package.agents import MyAgent

    def test_my_agent_conforms():
        check_agent(MyAgent)

Every check takes the plugin as a class, an instance (where the kind allows it) or a
registry name, plus the plugin's parameters as keywords. The checks build small synthetic
inputs themselves (:func:`synthetic_map`, :func:`make_check_env`), so they need no data files,
no network and run in seconds.

What is checked:

* :func:`check_agent` — metadata and capability flags; for every action type the agent
  claims: valid actions from ``act`` (explore on and off) on a real environment,
  ``begin_episode`` / ``observe`` / ``update`` / ``set_progress``, ``update`` metrics
  (learning agents learn once given data, non-learning ones return nothing), checkpoints
  (``save`` / ``load`` and ``state_dict`` / ``load_state_dict``) that restore the same
  greedy actions and load with ``torch.load(weights_only=True)``; for action types it does
  not claim, construction is refused with a :class:`~harness.errors.HarnessError`.
* :func:`check_map` — a :class:`~harness.maps.GeoMap` with a bool raster whose shape
  matches box and resolution, row 0 north / column 0 west (the box corners), water present,
  conversions that round-trip, ``is_land`` consistent with the raster (outside = land),
  the same raster on a second load (cache), and optional known land / water points.
* :func:`check_planner` — on a synthetic map with a wall, an island and an enclosed lake:
  paths start and end at start and goal, every segment stays in water, the path goes
  around land, the same query gives the same path, and unreachable queries (land, outside
  the map, a separate lake, non-finite points) give ``PlanResult(reachable=False)`` with a
  reason instead of raising.
* :func:`check_simplifier` — output is a subsequence of the input with the same first and
  last point, ``keep_indices`` agrees, 1- and 2-point paths work, the input is not
  modified; simplifiers with ``capabilities["needs_map"]`` keep in-water paths in water.
* :func:`check_augmentation` — on real episodes of every action type it claims: output
  transitions are well formed, the episode is not modified, and every output transition is
  an input transition, a goal relabelling consistent with the environment
  (``local_view`` / ``evaluate_transition``), or a symmetry image (rotation / reflection
  of state, next state *and* action, reward and termination unchanged) of one; the same
  for minibatches passed through ``sample_transform``.
"""

from __future__ import annotations

import inspect
import json
import math
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import HarnessError
from harness.kinds import ACTION_TYPES, ENV_KINDS
from harness.maps import GeoMap

__all__ = [
    "check_agent",
    "check_augmentation",
    "check_env",
    "make_check_env",
    "check_map",
    "check_planner",
    "check_plugin",
    "check_simplifier",
    "synthetic_map",
    "SYNTHETIC_POINTS",
]


# -- shared helpers -----------------------------------------------------------------------

class _Failer:
    """Builds the AssertionError messages of one plugin: ``<kind> 'name': <property>: why``."""

    def __init__(self, kind: str, name: str):
        self.kind, self.name = kind, name

    def __call__(self, prop: str, detail: str) -> AssertionError:
        return AssertionError(f"{self.kind} plugin {self.name!r} fails [{prop}]: {detail}")

    def check(self, ok: Any, prop: str, detail: str) -> None:
        if not ok:
            raise self(prop, detail)


def _resolve(kind: str, plugin: Any) -> Any:
    """A registry name becomes the registered class; classes and instances pass through."""
    if isinstance(plugin, str):
        from harness.registry import get_registry

        return get_registry().get(kind, plugin)
    return plugin


def _plugin_name(obj: Any) -> str:
    name = getattr(obj, "name", None)
    return name if isinstance(name, str) and name else getattr(obj, "__name__", repr(obj))


def _description(cls: Any) -> str:
    desc = getattr(cls, "description", None)
    if desc:
        return str(desc)
    doc = inspect.getdoc(cls) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


def _check_metadata(kind: str, obj: Any, fail: _Failer) -> dict[str, Any]:
    """``name``, description and ``capabilities`` as the registry requires them."""
    cls = obj if isinstance(obj, type) else type(obj)
    name = getattr(obj, "name", None)
    fail.check(isinstance(name, str) and name.strip() == name and name,
               "name", f"class attribute `name` must be a non-empty string, got {name!r}")
    fail.check(_description(cls), "description",
               "give the class a docstring (its first line is the description in `harness list`)")
    caps = getattr(obj, "capabilities", {})
    fail.check(isinstance(caps, Mapping), "capabilities",
               f"`capabilities` must be a mapping, got {type(caps).__name__}")
    caps = dict(caps)
    if kind in ("agent", "augmentation"):
        types = caps.get("action_types")
        fail.check(types and isinstance(types, (set, frozenset, list, tuple))
                   and set(types) <= ACTION_TYPES, "capabilities",
                   f"capabilities['action_types'] must be a non-empty subset of "
                   f"{sorted(ACTION_TYPES)}, got {types!r}")
    if kind == "agent" and "learns" in caps:
        fail.check(isinstance(caps["learns"], bool), "capabilities",
                   f"capabilities['learns'] must be True or False, got {caps['learns']!r}")
    if kind == "map":
        fail.check(caps.get("env_kind") in ENV_KINDS, "capabilities",
                   f"capabilities['env_kind'] must be one of {sorted(ENV_KINDS)}, "
                   f"got {caps.get('env_kind')!r}")
    if kind == "augmentation":
        stage = getattr(obj, "stage", 10)
        fail.check(isinstance(stage, int) and not isinstance(stage, bool), "stage",
                   f"`stage` must be an int (0: relabels goals, 10: symmetry), got {stage!r}")
    return caps


def _instantiate(kind: str, obj: Any, params: Mapping[str, Any], fail: _Failer) -> Any:
    if not isinstance(obj, type):
        fail.check(not params, "construction",
                   f"parameters {sorted(params)} were given with an instance; pass the class")
        return obj
    try:
        return obj(**params)
    except HarnessError:
        raise
    except Exception as exc:
        raise fail("construction", f"{obj.__name__}(**{dict(params)!r}) raised "
                                   f"{type(exc).__name__}: {exc}") from exc


# -- synthetic test inputs ----------------------------------------------------------------

#: box and resolution of :func:`synthetic_map` (200 x 160 px)
SYNTHETIC_BBOX = (10.0, 10.1, 50.0, 50.08)
SYNTHETIC_RESOLUTION = 0.0005

#: named pixels ``(row, col)`` of :func:`synthetic_map`
SYNTHETIC_POINTS: dict[str, tuple[int, int]] = {
    "west": (40, 50),  # open water west of the wall
    "east": (40, 120),  # open water between the wall and the lake block
    "south_west": (140, 70),  # south of the wall's end
    "island_west": (120, 10),  # west of the island
    "island_east": (120, 75),  # east of the island
    "south_east": (140, 170),  # below the lake block
    "lake": (30, 170),  # inside the enclosed lake
    "wall": (50, 100),  # on the wall (land)
}


def synthetic_map() -> GeoMap:
    """A 200 x 160 px test map: open water with a wall from the north edge (cols 95-104,
    rows 0-109: go round its south end), a round island (centre row 120, col 40, radius
    12 px) and an enclosed lake (rows 15-44, cols 155-184) in a land block in the north-east
    corner, reachable from nowhere else. Box :data:`SYNTHETIC_BBOX`, 0.0005 deg/px."""
    h, w = 160, 200
    land = np.zeros((h, w), dtype=bool)
    land[0:110, 95:105] = True
    land[0:60, 140:200] = True
    land[15:45, 155:185] = False
    rr, cc = np.ogrid[:h, :w]
    land[(rr - 120) ** 2 + (cc - 40) ** 2 <= 12 ** 2] = True
    return GeoMap(land, SYNTHETIC_BBOX, SYNTHETIC_RESOLUTION, "synthetic")


def _point(geomap: GeoMap, name: str) -> tuple[float, float]:
    r, c = SYNTHETIC_POINTS[name]
    lon, lat = geomap.index_to_lonlat(r, c)
    return float(lon), float(lat)


def make_check_env(action_type: str = "discrete", geomap: GeoMap | None = None,
                   **env_params: Any) -> Any:
    """A small ``harness/VesselNav-v0`` on :func:`synthetic_map` (A* planner, 4 obstacles,
    a 21 x 21 view so that networks stay small) for the agent and augmentation checks;
    ``env_params`` override the defaults. (It builds an env; Gymnasium's and SB3's
    ``check_env`` check one.)"""
    from harness.envs.vessel_nav import VesselNavEnv

    params: dict[str, Any] = {"planner": "astar", "planner_params": {"nodes_x": 40},
                              "simplifier": "rdp", "obstacles": 4, "max_steps": 30,
                              "d_max": 0.02, "view_size": 21, "goal_box": 10}
    params.update(env_params)
    return VesselNavEnv(map=geomap if geomap is not None else synthetic_map(),
                        action_type=action_type, **params)


def check_env(*args: Any, **kwargs: Any) -> Any:
    """Deprecated name of :func:`make_check_env` (it builds an env, it checks nothing)."""
    import warnings

    warnings.warn("harness.testing.check_env is deprecated: use make_check_env (it builds an "
                  "env; gymnasium.utils.env_checker.check_env checks one)", DeprecationWarning,
                  stacklevel=2)
    return make_check_env(*args, **kwargs)


def _valid_action(action_space: Any, action: Any) -> bool:
    from gymnasium import spaces

    if isinstance(action_space, spaces.Discrete):
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            return False
        return bool(action_space.contains(action))
    a = np.asarray(action)
    return a.dtype == np.float32 and bool(action_space.contains(a))


def _rollout(env: Any, act: Callable[[np.ndarray], Any], steps: int, seed: int,
             fail: _Failer | None = None, on_reset: Callable[[], None] | None = None,
             ) -> list[list[Any]]:
    """Episodes (lists of Transitions) of about ``steps`` steps in total."""
    from harness.augment import Transition

    episodes: list[list[Any]] = []
    obs, _ = env.reset(seed=seed)
    if on_reset:
        on_reset()
    episode: list[Any] = []
    for _ in range(steps):
        action = act(obs)
        if fail is not None:
            fail.check(_valid_action(env.action_space, action), "act",
                       f"act() returned {action!r} ({type(action).__name__}), not an action of "
                       f"{env.action_space} (discrete: an int; continuous: a float32 array)")
        nxt, reward, term, trunc, info = env.step(action)
        episode.append(Transition(obs, action, float(reward), nxt, bool(term), bool(trunc), info))
        obs = nxt
        if term or trunc:
            episodes.append(episode)
            episode = []
            obs, _ = env.reset()
            if on_reset:
                on_reset()
    if episode:
        episodes.append(episode)
    return episodes


# -- agents -------------------------------------------------------------------------------

def _actions_equal(a: Any, b: Any) -> bool:
    return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), atol=1e-6))


def _state_digest(state: Any) -> Any:
    """A comparable copy of a state dict (tensors as numpy)."""
    if isinstance(state, Mapping):
        return {k: _state_digest(v) for k, v in state.items()}
    if isinstance(state, (list, tuple)):
        return [_state_digest(v) for v in state]
    if hasattr(state, "detach"):
        return state.detach().cpu().numpy().copy()
    return state


def _states_differ(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() != b.keys() or any(_states_differ(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) != len(b) or any(_states_differ(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return not (np.shape(a) == np.shape(b) and np.array_equal(a, b))
    return a != b


def check_agent(agent: Any, *, env_factory: Callable[[str], Any] | None = None,
                steps: int = 32, seed: int = 0, require_learning: bool = True,
                **hyperparams: Any) -> None:
    """Check an agent class (or registry name) against :class:`harness.agent.Agent`.

    ``env_factory(action_type)`` makes the environment (default :func:`make_check_env`);
    ``hyperparams`` go to the constructor (e.g. a small ``batch_size`` /
    ``learning_starts`` so that a learning agent updates within ``steps`` steps;
    ``require_learning=False`` skips that property).
    """
    import torch

    from harness.agent import EnvSpec

    cls = _resolve("agent", agent)
    fail = _Failer("agent", _plugin_name(cls))
    fail.check(isinstance(cls, type), "construction",
               "pass the agent class (it is built for each environment's spaces)")
    caps = _check_metadata("agent", cls, fail)
    types = set(caps["action_types"])
    learns = bool(caps.get("learns", True))
    make_env = env_factory or make_check_env
    for action_type in sorted(ACTION_TYPES):
        env = make_env(action_type)
        spec = EnvSpec.from_env(env)
        args = (env.observation_space, env.action_space)
        if action_type not in types:
            try:
                cls(*args, seed=seed, env_spec=spec, **hyperparams)
            except HarnessError:
                continue
            except Exception as exc:
                raise fail("capabilities", f"building it for {action_type} actions (not in its "
                           f"action_types) raised {type(exc).__name__}: {exc} instead of a "
                           "HarnessError (ConfigError)") from exc
            raise fail("capabilities", f"it does not list {action_type!r} in action_types but "
                       f"accepted a {env.action_space} action space; raise ConfigError instead")
        a = cls(*args, seed=seed, env_spec=spec, **hyperparams)
        for meth in ("act", "begin_episode", "observe", "update", "set_progress", "state_dict",
                     "load_state_dict", "save", "load"):
            fail.check(callable(getattr(a, meth, None)), "protocol",
                       f"method {meth}() is missing (see harness.agent.Agent)")
        fail.check(hasattr(a, "sample_transform"), "protocol",
                   "attribute sample_transform is missing (set it to None in __init__)")
        a.set_progress(0.0)
        episodes = _rollout(env, lambda o, a=a: a.act(o, explore=True), steps, seed, fail,
                            on_reset=a.begin_episode)
        observations = [t.obs for ep in episodes for t in ep]
        for obs in observations[:8]:
            action = a.act(obs, explore=False)
            fail.check(_valid_action(env.action_space, action), "act",
                       f"act(obs, explore=False) returned {action!r}, not an action of "
                       f"{env.action_space}")
        snapshot = a.state_dict()
        before = _state_digest(snapshot)
        metrics_seen: list[Mapping[str, Any]] = []
        for ep in episodes:
            a.observe(ep)
        for _ in range(4):  # a few updates: enough to see learning, cheap for big networks
            if len(metrics_seen) >= 2:
                break
            m = a.update()
            fail.check(m is None or isinstance(m, Mapping), "update",
                       f"update() must return a dict of metrics, got {type(m).__name__}")
            if m:
                for k, v in m.items():
                    fail.check(isinstance(v, (int, float, np.floating, np.integer))
                               and math.isfinite(float(v)), "update",
                               f"update() metric {k!r} = {v!r} is not a finite number")
                metrics_seen.append(m)
        a.set_progress(0.5)
        if learns and require_learning:
            fail.check(metrics_seen, "capabilities",
                       f"learns=True but update() returned no metrics after {len(observations)} "
                       "observed transitions; give check_agent small hyperparameters "
                       "(e.g. batch_size=8, learning_starts=8) or require_learning=False")
            fail.check(_states_differ(before, _state_digest(a.state_dict())), "update",
                       "update() returned metrics but state_dict() did not change")
            fail.check(not _states_differ(before, _state_digest(snapshot)), "state_dict",
                       "a state_dict() taken before update() changed with it: return copies "
                       "(copy.deepcopy), not references to the live tensors")
        if not learns:
            fail.check(not metrics_seen, "capabilities",
                       "learns=False but update() returned metrics")
        # checkpoints
        probe = observations[:8]
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "agent.pt"
            a.save(path)
            fail.check(path.is_file(), "save", f"save({path}) wrote no file")
            try:
                data = torch.load(path, map_location="cpu", weights_only=True)
            except Exception as exc:
                raise fail("save", "the checkpoint cannot be read with torch.load(weights_only=True)"
                           f" ({type(exc).__name__}: {str(exc).splitlines()[0][:200]}); store "
                           "only tensors and plain values") from exc
            fail.check(isinstance(data, Mapping), "save",
                       f"the checkpoint holds a {type(data).__name__}, not a state dict")
            expected = [a.act(o, explore=False) for o in probe]
            b = cls(*args, seed=seed + 1, env_spec=spec, **hyperparams)
            b.load(path)
            got = [b.act(o, explore=False) for o in probe]
        for i, (x, y) in enumerate(zip(expected, got)):
            fail.check(_actions_equal(x, y), "save/load",
                       f"after save()/load() the agent acts differently on probe observation "
                       f"{i}: {x!r} before, {y!r} after ({action_type} actions)")
        b.set_progress(1.0)
        b.begin_episode()
        state = a.state_dict()
        expected = [a.act(o, explore=False) for o in probe]
        b.load_state_dict(state)
        got = [b.act(o, explore=False) for o in probe]
        for i, (x, y) in enumerate(zip(expected, got)):
            fail.check(_actions_equal(x, y), "state_dict",
                       f"after load_state_dict(state_dict()) the agent acts differently on probe "
                       f"observation {i}: {x!r} vs {y!r} ({action_type} actions)")
        env.close()


# -- maps ---------------------------------------------------------------------------------

def check_map(map_plugin: Any, *, expect_land: Iterable[tuple[float, float]] = (),
              expect_water: Iterable[tuple[float, float]] = (), seed: int = 0,
              **params: Any) -> GeoMap:
    """Check a map class (or registry name, or instance) against
    :class:`harness.maps.MapSource`; returns the loaded map.

    ``expect_land`` / ``expect_water``: lon/lat points known to be land / water, to check
    orientation against the real world (row 0 must be north, column 0 west).
    """
    obj = _resolve("map", map_plugin)
    fail = _Failer("map", _plugin_name(obj))
    caps = _check_metadata("map", obj, fail)
    source = _instantiate("map", obj, params, fail)
    fail.check(callable(getattr(source, "load", None)), "protocol",
               "load() is missing; subclass harness.maps.MapSource")
    m = source.load()
    fail.check(isinstance(m, GeoMap), "load", f"load() returned {type(m).__name__}, not a GeoMap")
    land = m.land
    fail.check(land.dtype == bool and land.ndim == 2 and land.size > 0, "raster",
               f"land must be a non-empty 2-D bool array, got {land.dtype} {land.shape}")
    lon_min, lon_max, lat_min, lat_max = m.bbox
    res = m.resolution
    fail.check(all(math.isfinite(v) for v in (*m.bbox, res)) and res > 0, "bounding box",
               f"bbox {m.bbox} and resolution {res} must be finite, resolution > 0")
    fail.check(lon_min < lon_max and lat_min < lat_max, "bounding box",
               f"bbox {m.bbox} is inverted or empty (lon_min, lon_max, lat_min, lat_max)")
    if caps["env_kind"] == "nav":
        fail.check(-180 <= lon_min and lon_max <= 180 and -90 <= lat_min and lat_max <= 90,
                   "bounding box", f"bbox {m.bbox} is outside lon [-180, 180] / lat [-90, 90]")
    h, w = m.shape
    exp_h = max(1, round((lat_max - lat_min) / res))
    exp_w = max(1, round((lon_max - lon_min) / res))
    fail.check((h, w) == (exp_h, exp_w), "raster shape",
               f"raster is {h} x {w} (rows x cols) but bbox {m.bbox} at {res} deg/px gives "
               f"{exp_h} x {exp_w}")
    # orientation: the north-west corner is pixel (0, 0), the south-east corner (h, w)
    r, c = m.lonlat_to_pixel(lon_min, lat_max)
    fail.check(abs(float(r)) < 1e-6 and abs(float(c)) < 1e-6, "orientation",
               f"lonlat_to_pixel of the north-west corner ({lon_min}, {lat_max}) is "
               f"({float(r)}, {float(c)}), not (0, 0): row 0 must be north, column 0 west")
    r, c = m.lonlat_to_pixel(lon_max, lat_min)
    fail.check(abs(float(r) - h) <= 0.5 + 1e-6 and abs(float(c) - w) <= 0.5 + 1e-6,
               "orientation", f"lonlat_to_pixel of the south-east corner ({lon_max}, {lat_min}) "
               f"is ({float(r):.3f}, {float(c):.3f}), not about ({h}, {w})")
    fail.check(m.water.any(), "water", f"the map has no water in {m.bbox}")
    # conversions round-trip and agree with the raster
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, h, 64)
    cols = rng.integers(0, w, 64)
    lon, lat = m.index_to_lonlat(rows, cols)
    r2, c2 = m.lonlat_to_index(lon, lat)
    fail.check(np.array_equal(r2, rows) and np.array_equal(c2, cols), "conversions",
               "lonlat_to_index(index_to_lonlat(row, col)) does not give (row, col) back")
    pr, pc = rng.uniform(0, h, 64), rng.uniform(0, w, 64)
    lon2, lat2 = m.pixel_to_lonlat(pr, pc)
    pr2, pc2 = m.lonlat_to_pixel(lon2, lat2)
    fail.check(np.allclose(pr2, pr) and np.allclose(pc2, pc), "conversions",
               "lonlat_to_pixel(pixel_to_lonlat(row, col)) does not give (row, col) back")
    fail.check(np.array_equal(m.is_land(lon, lat), land[rows, cols]), "conversions",
               "is_land() at pixel centres disagrees with the land raster")
    outside = [(lon_min - res, lat_max - res / 2), (lon_max + res, lat_min + res / 2),
               (lon_min + res / 2, lat_max + res), (lon_max - res / 2, lat_min - res)]
    for p in outside:
        fail.check(bool(m.is_land(*p)) and not bool(m.contains(*p)), "conversions",
                   f"point {p} outside the box must count as land and not be contained")
    for kind_word, points, want in (("land", expect_land, True), ("water", expect_water, False)):
        for p in points:
            lo, la = float(p[0]), float(p[1])
            fail.check(bool(m.contains(lo, la)), "expected points",
                       f"expected {kind_word} point {p} is outside the map {m.bbox}")
            fail.check(bool(m.is_land(lo, la)) == want, "orientation",
                       f"({lo}, {la}) should be {kind_word} but the map says "
                       f"{'land' if not want else 'water'} (raster flipped or shifted?)")
    key = source.cache_key() if callable(getattr(source, "cache_key", None)) else None
    if key is not None:
        fail.check(isinstance(key, Mapping), "cache key", f"cache_key() returned {key!r}, not a dict")
        try:
            json.dumps(key, sort_keys=True)
        except (TypeError, ValueError) as exc:
            raise fail("cache key", f"cache_key() is not JSON-serialisable: {exc}") from exc
    again = (_instantiate("map", obj, params, fail) if isinstance(obj, type) else source).load()
    fail.check(isinstance(again, GeoMap) and np.array_equal(again.land, land)
               and again.bbox == m.bbox and again.resolution == m.resolution, "determinism",
               "a second load() (from the cache where there is one) gives a different map")
    return m


# -- planners -----------------------------------------------------------------------------

def _first_bad_segment(geomap: GeoMap, path: np.ndarray) -> int | None:
    from harness.planning import segments_in_water

    if len(path) == 1:
        return None if not bool(geomap.is_land(*path[0])) else 0
    ok = segments_in_water(geomap, path[:-1], path[1:])
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else None


def _check_path(fail: _Failer, prop_prefix: str, geomap: GeoMap, result: Any,
                start: tuple[float, float], goal: tuple[float, float], tol: float) -> np.ndarray:
    path = np.asarray(result.path, dtype=float)
    fail.check(path.ndim == 2 and path.shape[1] == 2 and len(path) >= 2, "path",
               f"{prop_prefix}: path must be an (N >= 2, 2) lon/lat array, got shape {path.shape}")
    fail.check(np.isfinite(path).all(), "path", f"{prop_prefix}: path has non-finite points")
    d0 = math.hypot(path[0, 0] - start[0], path[0, 1] - start[1])
    d1 = math.hypot(path[-1, 0] - goal[0], path[-1, 1] - goal[1])
    fail.check(d0 <= tol, "starts at start",
               f"{prop_prefix}: path starts at {tuple(path[0])}, {d0:.2e} deg from the start "
               f"{start} (tolerance {tol:.1e})")
    fail.check(d1 <= tol, "ends at goal",
               f"{prop_prefix}: path ends at {tuple(path[-1])}, {d1:.2e} deg from the goal "
               f"{goal} (tolerance {tol:.1e})")
    bad = _first_bad_segment(geomap, path)
    fail.check(bad is None, "stays in water",
               f"{prop_prefix}: segment {bad} {tuple(path[bad]) if bad is not None else ''} -> "
               f"{tuple(path[bad + 1]) if bad is not None and bad + 1 < len(path) else ''} "
               "crosses land (harness.planning.segments_in_water)")
    length = float(getattr(result, "length_deg", float("nan")))
    if math.isfinite(length):
        poly = float(np.hypot(*np.diff(path, axis=0).T).sum())
        fail.check(abs(length - poly) <= 1e-6 * max(1.0, poly) + 1e-9, "length",
                   f"{prop_prefix}: length_deg {length} is not the path's length {poly}")
    return path


def check_planner(planner: Any, geomap: GeoMap | None = None, *,
                  queries: Sequence[tuple[tuple[float, float], tuple[float, float]]] = (),
                  n_random: int = 12, seed: int = 0, tolerance: float | None = None,
                  **params: Any) -> None:
    """Check a path planner class (or registry name, or instance) against
    :class:`harness.planning.PathPlanner`.

    By default it plans on :func:`synthetic_map` (designed reachable and unreachable
    queries plus ``n_random`` random water pairs). With ``geomap`` it plans the given
    ``queries`` (which must be reachable) and random pairs on that map, plus the
    land / outside-the-map / non-finite queries. ``tolerance`` (degrees, default one pixel)
    is how far the path's ends may be from start and goal.
    """
    from harness.planning import PlanResult

    obj = _resolve("planner", planner)
    fail = _Failer("planner", _plugin_name(obj))
    _check_metadata("planner", obj, fail)
    inst = _instantiate("planner", obj, params, fail)
    synthetic = geomap is None
    m = synthetic_map() if synthetic else geomap
    tol = m.resolution if tolerance is None else float(tolerance)
    prepared = inst.prepare(m)
    if prepared is None:
        prepared = inst
    fail.check(callable(getattr(prepared, "plan", None)), "prepare",
               f"prepare() returned {type(prepared).__name__} without plan()")

    def plan(start: Any, goal: Any, what: str) -> Any:
        try:
            res = prepared.plan(start, goal)
        except Exception as exc:
            raise fail("no exceptions", f"plan({start}, {goal}) [{what}] raised "
                       f"{type(exc).__name__}: {exc}; return PlanResult.unreachable(reason) "
                       "for points it cannot plan") from exc
        fail.check(isinstance(res, PlanResult), "returns PlanResult",
                   f"plan() [{what}] returned {type(res).__name__}, not a PlanResult")
        return res

    must_reach = list(queries)
    unreachable: list[tuple[str, Any, Any]] = []
    if synthetic:
        p = {k: _point(m, k) for k in SYNTHETIC_POINTS}
        must_reach += [(p["west"], p["east"]), (p["island_west"], p["island_east"]),
                       (p["east"], p["south_east"]), (p["south_west"], p["west"])]
        unreachable += [("start in an enclosed lake", p["lake"], p["east"]),
                        ("goal in an enclosed lake", p["west"], p["lake"])]
    water = np.flatnonzero(~m.land.ravel())
    fail.check(water.size, "map", "the test map has no water")
    w0 = m.index_to_lonlat(*np.divmod(int(water[water.size // 2]), m.width))
    w0 = (float(w0[0]), float(w0[1]))
    land_px = np.flatnonzero(m.land.ravel())
    if land_px.size:
        l0 = m.index_to_lonlat(*np.divmod(int(land_px[land_px.size // 2]), m.width))
        unreachable.append(("start on land", (float(l0[0]), float(l0[1])), w0))
        unreachable.append(("goal on land", w0, (float(l0[0]), float(l0[1]))))
    lon_min, lon_max, lat_min, lat_max = m.bbox
    span = max(lon_max - lon_min, lat_max - lat_min)
    unreachable.append(("start outside the map", (lon_max + span, lat_min - span), w0))
    unreachable.append(("goal outside the map", w0, (lon_min - span, lat_max + span)))
    unreachable.append(("non-finite start", (float("nan"), float("nan")), w0))

    for i, (s, g) in enumerate(must_reach):
        s, g = (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        res = plan(s, g, f"query {i}")
        fail.check(res.reachable, "reachable",
                   f"query {i} {s} -> {g} through open water is unreachable: {res.reason!r}")
        path = _check_path(fail, f"query {i} {s} -> {g}", m, res, s, g, tol)
        again = np.asarray(plan(s, g, f"query {i} again").path, dtype=float)
        fail.check(again.shape == path.shape and np.allclose(again, path), "deterministic",
                   f"query {i} {s} -> {g} planned twice gives different paths")
    for what, s, g in unreachable:
        res = plan(s, g, what)
        fail.check(not res.reachable, "unreachable handled",
                   f"[{what}] plan({s}, {g}) says reachable")
        fail.check(isinstance(res.reason, str) and res.reason.strip(), "unreachable handled",
                   f"[{what}] an unreachable PlanResult needs a non-empty reason")
        fail.check(len(np.asarray(res.path).reshape(-1, 2)) == 0, "unreachable handled",
                   f"[{what}] an unreachable PlanResult must have an empty path")
    rng = np.random.default_rng(seed)
    picks = water[rng.integers(0, water.size, size=(n_random, 2))]
    for i, (a, b) in enumerate(picks):
        s = tuple(float(v) for v in m.index_to_lonlat(*np.divmod(int(a), m.width)))
        g = tuple(float(v) for v in m.index_to_lonlat(*np.divmod(int(b), m.width)))
        res = plan(s, g, f"random pair {i}")
        if res.reachable:
            _check_path(fail, f"random pair {i} {s} -> {g}", m, res, s, g, tol)
        else:
            fail.check(isinstance(res.reason, str) and res.reason.strip(), "unreachable handled",
                       f"random pair {i}: an unreachable PlanResult needs a non-empty reason")


# -- simplifiers --------------------------------------------------------------------------

def _subsequence(path: np.ndarray, out: np.ndarray) -> bool:
    j = 0
    for q in out:
        while j < len(path) and not np.array_equal(path[j], q):
            j += 1
        if j == len(path):
            return False
        j += 1
    return True


def _resample(poly: Sequence[tuple[float, float]], step: float) -> np.ndarray:
    pts = [np.asarray(poly[0], dtype=float)]
    for a, b in zip(poly[:-1], poly[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(1, math.ceil(np.hypot(*(b - a)) / step))
        for t in np.arange(1, n + 1) / n:
            pts.append(a + t * (b - a))
    return np.array(pts)


def _test_paths(m: GeoMap, seed: int) -> list[tuple[str, np.ndarray, bool]]:
    """(label, path, path is in water on ``m``)."""
    rng = np.random.default_rng(seed)
    p = {k: np.array(_point(m, k)) for k in SYNTHETIC_POINTS}
    res = m.resolution
    around_wall = _resample([p["west"], p["south_west"], p["south_west"] + (30 * res, 0),
                             p["east"]], 0.7 * res)
    noisy = around_wall.copy()
    noisy[1:-1] += rng.normal(0, 0.4 * res, noisy[1:-1].shape)
    line = np.linspace(p["west"], p["west"] + (0, -40 * res), 25)
    zig = np.array([p["south_west"] + (i * 2 * res, (i % 2) * 3 * res) for i in range(30)])
    back = np.vstack([line, line[::-1][1:], line[1:8]])
    dup = np.repeat(zig[:8], 2, axis=0)
    paths = [("around the wall", around_wall, True), ("noisy around the wall", noisy, True),
             ("collinear points", line, True), ("zig-zag", zig, True),
             ("doubling back", back, True), ("repeated points", dup, True),
             ("2 points", line[[0, -1]], True), ("1 point", line[:1], True)]
    out = []
    for label, path, _ in paths:
        out.append((label, path, _first_bad_segment(m, path) is None))
    return out


def check_simplifier(simplifier: Any, geomap: GeoMap | None = None, *,
                     paths: Sequence[np.ndarray] = (), seed: int = 0, **params: Any) -> None:
    """Check a simplifier class (or registry name, or instance) against
    :class:`harness.planning.Simplifier` on built-in test paths over :func:`synthetic_map`
    (with ``geomap``: also on ``paths``, lon/lat arrays on that map)."""
    obj = _resolve("simplifier", simplifier)
    fail = _Failer("simplifier", _plugin_name(obj))
    caps = _check_metadata("simplifier", obj, fail)
    inst = _instantiate("simplifier", obj, params, fail)
    fail.check(callable(getattr(inst, "simplify", None)), "protocol",
               "simplify(path, geomap=None) is missing; subclass harness.planning.Simplifier")
    needs_map = bool(caps.get("needs_map", False))
    cases = _test_paths(synthetic_map(), seed)
    cases = [(label, path, ok, synthetic_map()) for label, path, ok in cases]
    if geomap is not None:
        cases += [(f"given path {i}", np.asarray(pth, dtype=float), _first_bad_segment(
            geomap, np.asarray(pth, dtype=float)) is None, geomap) for i, pth in enumerate(paths)]
    for label, path, in_water, m in cases:
        original = path.copy()
        try:
            out = inst.simplify(path, m)
        except Exception as exc:
            raise fail("no crash", f"simplify() on the {label} path ({len(path)} points) raised "
                       f"{type(exc).__name__}: {exc}") from exc
        out = np.asarray(out, dtype=float)
        fail.check(np.array_equal(path, original), "input unchanged",
                   f"simplify() modified its input ({label} path)")
        n = len(path)
        fail.check(out.ndim == 2 and out.shape[1] == 2, "output shape",
                   f"{label}: output must be an (N, 2) array, got shape {out.shape}")
        fail.check(len(out) >= min(n, 2), "output shape",
                   f"{label}: a {n}-point path gave {len(out)} points (at least {min(n, 2)} needed)")
        fail.check(np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1]),
                   "same first and last point",
                   f"{label}: output runs {tuple(out[0])} .. {tuple(out[-1])}, input "
                   f"{tuple(path[0])} .. {tuple(path[-1])}")
        fail.check(_subsequence(path, out), "subsequence",
                   f"{label}: the output is not a subsequence of the input (points added, "
                   "moved or reordered)")
        if n <= 2:
            fail.check(len(out) == n, "short paths",
                       f"{label}: a {n}-point path must come back unchanged, got {len(out)} points")
        if callable(getattr(inst, "keep_indices", None)):
            try:
                idx = np.asarray(inst.keep_indices(path, m))
            except NotImplementedError:
                idx = None
            if idx is not None:
                fail.check(idx.ndim == 1 and (len(idx) == 0 or (idx[0] == 0 and idx[-1] == n - 1
                                                               and (np.diff(idx) > 0).all())),
                           "keep_indices", f"{label}: keep_indices must be increasing from 0 to "
                           f"{n - 1}, got {idx[:10].tolist()}...")
                fail.check(np.array_equal(path[idx], out), "keep_indices",
                           f"{label}: path[keep_indices(path)] differs from simplify(path)")
        if needs_map and in_water:
            bad = _first_bad_segment(m, out)
            fail.check(bad is None, "stays in water",
                       f"{label}: needs_map=True but output segment {bad} crosses land although "
                       "the input path stays in water")
        if not needs_map and n > 2:
            try:
                inst.simplify(path)
            except Exception as exc:
                raise fail("capabilities", f"needs_map=False but simplify(path) without a map "
                           f"raised {type(exc).__name__}: {exc}") from exc


# -- augmentations ------------------------------------------------------------------------

_D4 = [(f, k) for f in (False, True) for k in range(4)]


def _same_transition(a: Any, b: Any) -> bool:
    return (np.array_equal(a.obs, b.obs) and np.array_equal(a.next_obs, b.next_obs)
            and _actions_equal(a.action, b.action) and float(a.reward) == float(b.reward)
            and bool(a.terminated) == bool(b.terminated))


def _symmetric_image(t: Any, base: Any, geom: Any) -> bool:
    from harness.augment import transform_obs

    if float(t.reward) != float(base.reward) or bool(t.terminated) != bool(base.terminated):
        return False
    for sym in _D4[1:]:
        if (np.array_equal(transform_obs(base.obs, sym), t.obs)
                and np.array_equal(transform_obs(base.next_obs, sym), t.next_obs)
                and _actions_equal(geom.action(base.action, sym), t.action)):
            return True
    return False


def _obs_symmetric_image(t_obs: np.ndarray, base_obs: np.ndarray) -> list[tuple[bool, int]]:
    from harness.augment import transform_obs

    return [s for s in _D4[1:] if np.array_equal(transform_obs(base_obs, s), t_obs)]


def _relabelled(t: Any, env: Any) -> bool | None:
    """True/False: a consistent/inconsistent goal relabelling; None: not one."""
    u = getattr(env, "unwrapped", env)
    info = t.info or {}
    if not all(k in info for k in ("prev_position", "position", "goal")):
        return None
    if not all(hasattr(u, a) for a in ("local_view", "evaluate_transition")):
        return None
    prev, pos, goal = info["prev_position"], info["position"], info["goal"]
    obs = u.local_view(prev, goal)
    if not np.array_equal(obs, t.obs):
        return None
    reward, terminated, _ = u.evaluate_transition(prev, pos, goal)
    return (np.array_equal(u.local_view(pos, goal), t.next_obs)
            and math.isclose(float(reward), float(t.reward), rel_tol=1e-6, abs_tol=1e-9)
            and bool(terminated) == bool(t.terminated))


def _well_formed(fail: _Failer, t: Any, i: int, env: Any) -> None:
    from harness.augment import Transition

    fail.check(isinstance(t, Transition), "output",
               f"output {i} is a {type(t).__name__}, not a harness.augment.Transition")
    shape = tuple(env.observation_space.shape)
    for field_name in ("obs", "next_obs"):
        a = getattr(t, field_name)
        fail.check(isinstance(a, np.ndarray) and a.dtype == np.uint8 and a.shape == shape,
                   "output", f"output {i}: {field_name} must be a uint8 array of shape {shape}, "
                   f"got {getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}")
    fail.check(_valid_action(env.action_space, t.action), "output",
               f"output {i}: action {t.action!r} is not an action of {env.action_space}")
    fail.check(math.isfinite(float(t.reward)), "output", f"output {i}: reward {t.reward!r}")


def check_augmentation(augmentation: Any, *, env_factory: Callable[[str], Any] | None = None,
                       steps: int = 40, seed: int = 0, allow_other: bool = False,
                       **params: Any) -> None:
    """Check an augmentation class (or registry name, or instance) against
    :class:`harness.augment.Augmentation` on random-action episodes of every action type it
    claims. ``allow_other=True`` accepts output transitions that are neither originals,
    goal relabellings nor symmetry images (e.g. noise augmentations); the other properties
    are still checked."""
    from harness.augment import ActionGeometry, SampleBatch, Transition

    obj = _resolve("augmentation", augmentation)
    fail = _Failer("augmentation", _plugin_name(obj))
    caps = _check_metadata("augmentation", obj, fail)
    make_env = env_factory or make_check_env
    for action_type in sorted(set(caps["action_types"])):
        inst = _instantiate("augmentation", obj, params, fail)
        for meth in ("bind", "augment", "sample_transform"):
            fail.check(callable(getattr(inst, meth, None)), "protocol",
                       f"method {meth}() is missing (see harness.augment.Augmentation)")
        env = make_env(action_type)
        inst.bind(env)
        geom = ActionGeometry(env)
        rng = np.random.default_rng(seed)
        act_rng = np.random.default_rng(seed + 1)
        # augment right after each episode (before the next reset), as the training loop does
        episodes = []
        obs, _ = env.reset(seed=seed)
        total = 0
        while total < steps:
            ep: list[Any] = []
            while True:
                a = _random_action(env.action_space, act_rng)
                nxt, r, term, trunc, info = env.step(a)
                ep.append(Transition(obs, a, float(r), nxt, bool(term), bool(trunc), info))
                obs = nxt
                total += 1
                if term or trunc:
                    break
            snapshot = [(t.obs.copy(), t.next_obs.copy(), np.copy(t.action), t.reward,
                         dict(t.info)) for t in ep]
            try:
                out = inst.augment(ep, env)
            except Exception as exc:
                raise fail("no crash", f"augment() on a {len(ep)}-step {action_type} episode "
                           f"raised {type(exc).__name__}: {exc}") from exc
            for t, (o, no, a, r, info) in zip(ep, snapshot):
                fail.check(np.array_equal(t.obs, o) and np.array_equal(t.next_obs, no)
                           and np.array_equal(np.asarray(t.action), a) and t.reward == r
                           and dict(t.info).keys() == info.keys(), "input unchanged",
                           "augment() modified the episode's transitions in place")
            out = list(out)
            fail.check(len(out) >= 1, "output", f"augment() returned nothing for a "
                       f"{len(ep)}-step episode")
            _check_outputs(fail, out, ep, env, geom, action_type, allow_other)
            episodes.append(out)
            obs, _ = env.reset()
        fn = inst.sample_transform()
        if fn is not None:
            fail.check(callable(fn), "sample_transform",
                       f"sample_transform() returned {fn!r}, not a function or None")
            flat = [t for ep in episodes for t in ep][:64]
            disc = action_type == "discrete"
            batch = SampleBatch(
                np.stack([t.obs for t in flat]),
                np.array([t.action for t in flat], dtype=np.int64 if disc else np.float32),
                np.array([t.reward for t in flat], dtype=np.float32),
                np.stack([t.next_obs for t in flat]),
                np.array([t.terminated for t in flat], dtype=np.float32))
            keep = SampleBatch(*(None if x is None else x.copy() for x in batch))
            out = fn(batch, rng)
            fail.check(isinstance(out, SampleBatch), "sample_transform",
                       f"the sample transform returned {type(out).__name__}, not a SampleBatch")
            for f_name, a, b in zip(SampleBatch._fields, out, keep):
                if a is None or b is None:  # optional fields (e.g. n-step discounts)
                    fail.check(a is None and b is None, "sample_transform",
                               f"batch field {f_name} appeared or vanished")
                    continue
                fail.check(a.shape == b.shape and a.dtype == b.dtype, "sample_transform",
                           f"batch field {f_name}: {a.dtype} {a.shape} -> {b.dtype} {b.shape}")
            for f_name, a, b in zip(SampleBatch._fields, batch, keep):
                fail.check(np.array_equal(a, b), "sample_transform",
                           f"the sample transform modified the input batch's {f_name} in place")
            if not allow_other:
                for i in range(len(flat)):
                    t = Transition(out.obs[i], _as_action(out.actions[i], disc), float(out.rewards[i]),
                                   out.next_obs[i], bool(out.terminated[i]))
                    b = Transition(keep.obs[i], _as_action(keep.actions[i], disc),
                                   float(keep.rewards[i]), keep.next_obs[i], bool(keep.terminated[i]))
                    fail.check(_same_transition(t, b) or _symmetric_image(t, b, geom),
                               "symmetry", f"sampled row {i} is neither unchanged nor a "
                               "consistent rotation/reflection of state, next state and action")
        env.close()


def _as_action(a: Any, discrete: bool) -> Any:
    return int(a) if discrete else np.asarray(a, dtype=np.float32)


def _random_action(space: Any, rng: np.random.Generator) -> Any:
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        return int(rng.integers(space.n))
    return rng.uniform(space.low, space.high).astype(np.float32)


def _check_outputs(fail: _Failer, out: list[Any], episode: list[Any], env: Any, geom: Any,
                   action_type: str, allow_other: bool) -> None:
    """Every output is an original, a consistent relabelling or a consistent symmetry image."""
    for i, t in enumerate(out):
        _well_formed(fail, t, i, env)

    def candidates(t: Any, pool: list[Any]) -> list[Any]:
        key = _pos_key(t)
        return [b for b in pool if _pos_key(b) == key] or pool

    base: list[Any] = list(episode)
    pending: list[tuple[int, Any, bool | None]] = []
    for i, t in enumerate(out):
        if any(_same_transition(t, o) for o in candidates(t, episode)):
            continue
        if any(_symmetric_image(t, o, geom) for o in candidates(t, episode)):
            continue
        rel = _relabelled(t, env)
        if rel:
            base.append(t)
            continue
        pending.append((i, t, rel))
    for i, t, rel in pending:
        cands = candidates(t, base)
        if any(_symmetric_image(t, b, geom) for b in cands):
            continue
        if allow_other:
            continue
        if rel is False:
            raise fail("relabelling", f"output {i} is a goal relabelling (obs = local_view(prev, "
                       f"goal {t.info.get('goal')})) but its next state, reward {t.reward} or "
                       "termination disagrees with env.local_view / env.evaluate_transition")
        obs_matches = [s for b in cands for s in _obs_symmetric_image(t.obs, b.obs)]
        if obs_matches:
            raise fail("symmetry", f"output {i}: state and next state are a rotation/reflection "
                       f"{obs_matches[0]} (flip east-west, quarter turns) of a transition, but the "
                       f"action {t.action!r}, reward or termination does not match it "
                       f"({action_type} actions)")
        raise fail("output", f"output {i} is neither an input transition, a goal relabelling "
                   "consistent with the environment, nor a rotation/reflection of one "
                   "(pass allow_other=True for other kinds of augmentation)")


def _pos_key(t: Any) -> Any:
    info = t.info or {}
    return (tuple(info.get("prev_position", ())), tuple(info.get("position", ())))


# -- any kind -----------------------------------------------------------------------------

def check_plugin(kind: str, plugin: Any, **params: Any) -> Any:
    """Run the conformance check of ``kind`` (a row of :data:`harness.kinds.PLUGIN_KINDS`) on
    ``plugin``."""
    from harness.kinds import PLUGIN_KINDS

    if kind not in PLUGIN_KINDS:
        raise ValueError(f"unknown plugin kind {kind!r}; kinds: {', '.join(PLUGIN_KINDS)}")
    return globals()[PLUGIN_KINDS[kind].check](plugin, **params)

