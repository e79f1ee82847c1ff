"""What every conformance check of :mod:`harness.testing` shares: the failure messages
(:class:`Failer`), plugin resolution and metadata checks, the synthetic test map
(:func:`synthetic_map`), the small check env (:func:`make_check_env`) and random rollouts."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from harness.errors import HarnessError
from harness.kinds import ACTION_TYPES, ENV_KINDS
from harness.maps import GeoMap

__all__ = [
    "SYNTHETIC_BBOX", "SYNTHETIC_POINTS", "SYNTHETIC_RESOLUTION", "Failer", "actions_equal",
    "check_env", "check_metadata", "instantiate", "make_check_env", "plugin_description",
    "plugin_name", "resolve_plugin", "rollout", "synthetic_map", "synthetic_point",
    "valid_action",
]


# -- shared helpers -----------------------------------------------------------------------

class Failer:
    """Builds the AssertionError messages of one plugin: ``<kind> 'name': <property>: why``."""

    def __init__(self, kind: str, name: str):
        self.kind, self.name = kind, name

    def __call__(self, prop: str, detail: str) -> AssertionError:
        return AssertionError(f"{self.kind} plugin {self.name!r} fails [{prop}]: {detail}")

    def check(self, ok: Any, prop: str, detail: str) -> None:
        if not ok:
            raise self(prop, detail)


def resolve_plugin(kind: str, plugin: Any) -> Any:
    """A registry name becomes the registered class; classes and instances pass through."""
    if isinstance(plugin, str):
        from harness.registry import get_registry

        return get_registry().get(kind, plugin)
    return plugin


def plugin_name(obj: Any) -> str:
    name = getattr(obj, "name", None)
    return name if isinstance(name, str) and name else getattr(obj, "__name__", repr(obj))


def plugin_description(cls: Any) -> str:
    desc = getattr(cls, "description", None)
    if desc:
        return str(desc)
    doc = inspect.getdoc(cls) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


def check_metadata(kind: str, obj: Any, fail: Failer) -> dict[str, Any]:
    """``name``, description and ``capabilities`` as the registry requires them."""
    cls = obj if isinstance(obj, type) else type(obj)
    name = getattr(obj, "name", None)
    fail.check(isinstance(name, str) and name.strip() == name and name,
               "name", f"class attribute `name` must be a non-empty string, got {name!r}")
    fail.check(plugin_description(cls), "description",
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
    if kind in ("map", "scenario"):
        fail.check(caps.get("env_kind") in ENV_KINDS, "capabilities",
                   f"capabilities['env_kind'] must be one of {sorted(ENV_KINDS)}, "
                   f"got {caps.get('env_kind')!r}")
    if kind == "augmentation":
        stage = getattr(obj, "stage", 10)
        fail.check(isinstance(stage, int) and not isinstance(stage, bool), "stage",
                   f"`stage` must be an int (0: relabels goals, 10: symmetry), got {stage!r}")
    return caps


def instantiate(kind: str, obj: Any, params: Mapping[str, Any], fail: Failer) -> Any:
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


def synthetic_point(geomap: GeoMap, name: str) -> tuple[float, float]:
    r, c = SYNTHETIC_POINTS[name]
    lon, lat = geomap.index_to_lonlat(r, c)
    return float(lon), float(lat)


def make_check_env(action_type: str = "discrete", geomap: GeoMap | None = None,
                   **env_params: Any) -> Any:
    """A small ``harness/VesselNav-v0`` on :func:`synthetic_map` (A* planner, 4 obstacles,
    a 21 x 21 view so that networks stay small) for the agent and augmentation checks;
    ``env_params`` override the defaults. (It builds an env; Gymnasium's and SB3's
    ``check_env`` check one.)"""
    from harness.envs.nav.env import VesselNavEnv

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


def valid_action(action_space: Any, action: Any) -> bool:
    from gymnasium import spaces

    if isinstance(action_space, spaces.Discrete):
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            return False
        return bool(action_space.contains(action))
    a = np.asarray(action)
    return a.dtype == np.float32 and bool(action_space.contains(a))


def rollout(env: Any, act: Callable[[np.ndarray], Any], steps: int, seed: int,
             fail: Failer | None = None, on_reset: Callable[[], None] | None = None,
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
            fail.check(valid_action(env.action_space, action), "act",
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


def actions_equal(a: Any, b: Any) -> bool:
    """Two actions (ints or float arrays) equal within 1e-6."""
    return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), atol=1e-6))
