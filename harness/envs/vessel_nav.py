"""``harness/VesselNav-v0``: the paper's vessel simulator with planner and local view.

A *plan* is an origin and a destination circle in water, at most ``d_max`` apart and
connected by the path planner, with ``obstacles`` static vessels; it is split into
*episodes*, each towards an intermediate goal inside the 51 x 51 local view chosen by the
intermediate-goal rule; the next episode starts where the last one ended. See
docs/environments.md for every parameter, the observation values, the action geometry,
the outcomes, the ``info`` keys and the two episode modes.

Coordinates: positions and goals are ``(lon, lat)`` degrees. Internally the environment
works in continuous *padded pixel* coordinates ``(y, x)`` of the map raster padded by
``pad`` pixels of land (``y`` grows southwards, ``x`` eastwards).
"""

from __future__ import annotations

import collections
import difflib
import math
import operator
import weakref
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from harness.envs import geometry
from harness.envs.render import render_vessel_frame
from harness.envs.views import (
    GOAL,
    LAND,
    OBSTACLE,
    WATER,
    disc_pixels_many,
    disc_stamp_flat,
    pad_raster,
)
from harness.errors import ConfigError, HarnessError, MapError
from harness.maps import GeoMap, MapSource
from harness.planning import PathPlanner, Simplifier, intermediate_goal, view_half_box_deg

OUTCOMES = ("arrive_target", "arrive_destination", "hit_land", "hit_obstacle",
            "vanish_target", "timeout", "normal")
#: outcomes that end the plan as a failure
PLAN_FAILURES = frozenset({"hit_land", "hit_obstacle", "vanish_target", "timeout"})

#: discrete actions: (east, north) compass directions, clockwise from north; a diagonal
#: move changes longitude and latitude by ``velocity`` each (as in the original)
ACTION_NAMES = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
ACTION_DIRECTIONS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)],
                             dtype=np.float64)

_EPISODE_MODES = ("goal", "plan")
#: upper bounds on settings (README "Limits and errors"): beyond them a plan cannot be drawn or
#: stepped in bounded memory and time
MAX_OBSTACLES = 10_000
MAX_STEPS = 1_000_000
MAX_VIEW = 1_001
#: plans sampled together; origins per plan in a batch; destination candidates per origin
_PLAN_BATCH = 32
_ORIGIN_TRIES = 4
_DEST_TRIES = 16
#: continuous actions this little outside [-1, 1] (float rounding) are clipped, not refused
_ACTION_TOL = 1.000001
_VIEW_CHANNELS = ("single", "layers")


@dataclass(frozen=True, eq=False)
class Plan:
    """One plan: origin, destination, the static obstacles and the planned path."""

    plan_id: int
    origin: tuple[float, float]
    destination: tuple[float, float]
    obstacles: np.ndarray  # (K, 2) lon/lat
    path: np.ndarray  # (N, 2) planner path, origin ... destination
    waypoints: np.ndarray  # (M, 2) simplified path, origin ... destination
    meta: dict[str, Any] = field(default_factory=dict)


# -- per-map data shared by every env on the same GeoMap -------------------------------
@dataclass(eq=False)
class _MapData:  # must not reference the GeoMap (it is the weak key)
    pad: int
    base: np.ndarray  # uint8 padded raster, WATER / LAND
    land: np.ndarray  # bool padded, True on land and outside the map
    dland: np.ndarray  # float64 padded distance to the nearest land pixel, degrees
    water_flat: np.ndarray  # flat indices (into geomap.land) of water pixels


_MAP_DATA: weakref.WeakKeyDictionary[GeoMap, dict[int, _MapData]] = weakref.WeakKeyDictionary()
#: prepared planners by (map, planner name + parameters); a few, most recent last
_PLANNERS: collections.OrderedDict[tuple[int, str], tuple[GeoMap, PathPlanner]] = collections.OrderedDict()
_PLANNER_CACHE_SIZE = 8
_NAMED_MAPS: dict[str, GeoMap] = {}


def _map_data(geomap: GeoMap, pad: int) -> _MapData:
    import cv2

    per_map = _MAP_DATA.setdefault(geomap, {})
    data = per_map.get(pad)
    if data is None:
        base = pad_raster(geomap.land, pad)
        land = base == LAND
        water_u8 = (~land).astype(np.uint8)
        dist = cv2.distanceTransform(water_u8, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        dland = dist.astype(np.float64) * geomap.resolution
        water_flat = np.flatnonzero(~geomap.land)
        data = per_map[pad] = _MapData(pad, base, land, dland, water_flat)
    return data


def _key(name: str, params: dict[str, Any]) -> str:
    import json

    return json.dumps([name, params], sort_keys=True, default=repr)


def resolve_map(map: str | GeoMap | MapSource, map_params: dict[str, Any] | None) -> GeoMap:
    """A GeoMap from a plugin name (cached in-process), a MapSource or a GeoMap."""
    if isinstance(map, GeoMap):
        if map_params:
            raise ConfigError("map_params cannot be used with a GeoMap object; build the map "
                              "with those parameters first")
        return map.require_water()
    if isinstance(map, MapSource):
        return map.load()
    if not isinstance(map, str):
        raise ConfigError(f"map must be a map plugin name, a MapSource or a GeoMap, got {map!r}")
    key = _key(map, map_params or {})
    geomap = _NAMED_MAPS.get(key)
    if geomap is None:
        from harness.registry import get_registry

        reg = get_registry()
        _check_env_kind(reg, map, "nav")
        try:
            geomap = reg.create("map", map, **(map_params or {})).load()
        except HarnessError as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(str(exc)) from exc
        _NAMED_MAPS[key] = geomap
    return geomap


def _check_env_kind(reg: Any, name: str, kind: str) -> None:
    try:
        info = reg.info("map", name)
    except HarnessError as exc:
        raise ConfigError(str(exc)) from exc
    if info.capabilities.get("env_kind", "nav") != kind:
        other = "harness/GridWorld-v0" if kind == "nav" else "harness/VesselNav-v0"
        raise ConfigError(f"map {name!r} is a {info.capabilities.get('env_kind')!r} map; "
                          f"use it with {other}")


def _resolve_plugin(kind: str, obj: Any, params: dict[str, Any] | None, base: type) -> Any:
    if isinstance(obj, base):
        if params:
            raise ConfigError(f"{kind}_params cannot be used with a {kind} object")
        return obj
    if not isinstance(obj, str):
        raise ConfigError(f"{kind} must be a {kind} plugin name or a {base.__name__}, got {obj!r}")
    from harness.registry import get_registry

    try:
        return get_registry().create(kind, obj, **(params or {}))
    except HarnessError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(str(exc)) from exc
    except TypeError as exc:
        raise ConfigError(f"{kind} {obj!r}: bad parameters ({exc})") from exc


def _number(name: str, value: Any, *, low: float | None = None, strict: bool = True,
            integer: bool = False) -> Any:
    try:
        ok_type = not isinstance(value, bool)
        v = operator.index(value) if integer else float(value)
    except (TypeError, ValueError):
        ok_type = False
    if not ok_type or (not integer and not math.isfinite(v)):
        kind = "an integer" if integer else "a finite number"
        raise ConfigError(f"{name} must be {kind}, got {value!r}")
    if low is not None and (v <= low if strict else v < low):
        raise ConfigError(f"{name} must be {'>' if strict else '>='} {low}, got {value!r}")
    return v


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


class VesselNavEnv(gym.Env):
    """The paper's vessel-navigation simulator (``harness/VesselNav-v0``).

    A *plan* is an origin and a destination in water at most ``d_max`` apart that the path
    planner connects, with ``obstacles`` static vessels; the simplified path is split into
    *episodes*, each heading for an intermediate goal (the paper's rule). docs/environments.md
    has the details, figures and measured speeds.

    Observation
        ``Box(0, 255, (1, view_size, view_size), uint8)``: the local view centred on the
        vessel, water 0, land 128, obstacle vessels 77, the goal 255 (``view_channels=
        "layers"``: three 0/255 channels land, obstacles, goal).
    Action
        ``Discrete(8)`` compass moves of ``velocity`` degrees per axis, or (``action_type=
        "continuous"``) ``Box(-1, 1, (2,), float32)`` scaled by ``velocity``; a NaN action is
        refused.
    Reward
        ``reward_arrive`` on reaching the goal or destination; ``reward_land``,
        ``reward_obstacle``, ``reward_vanish`` on those outcomes; otherwise shaping
        ``reward_goal_coef`` x (goal distance before - after) - ``reward_land_coef`` x (land
        distance before - after) + ``reward_step``.
    Episode end
        ``episode="goal"``: terminated on reaching the intermediate goal (the next reset goes on
        with the plan) or on hit_land / hit_obstacle / vanish_target / arrive_destination;
        truncated after ``max_steps`` steps (timeout). ``episode="plan"``: one episode per plan.
        ``info["plan_ended"]`` / ``info["plan_success"]`` say how the plan ended.

    Arguments
    ``map`` (default ``"halifax"``)
        a nav map plugin name, a MapSource or a GeoMap (see docs/maps.md)
    ``map_params`` (default ``None``)
        parameters of the map plugin, e.g. {"resolution": 0.0005}
    ``planner`` (default ``"floyd"``)
        a path-planner plugin name (floyd, modified-floyd, astar) or a PathPlanner
    ``planner_params`` (default ``None``)
        parameters of the planner plugin
    ``simplifier`` (default ``"rdp"``)
        a simplifier plugin name (rdp, lardp, none) or a Simplifier
    ``simplifier_params`` (default ``None``)
        parameters of the simplifier, e.g. {"tolerance": 0.001}
    ``action_type`` (default ``"discrete"``)
        "discrete" (8 compass moves) or "continuous"
    ``velocity`` (default ``0.001``)
        degrees moved per axis per step (agents B1/B2: 0.0005)
    ``d_max`` (default ``0.02``)
        maximum origin-destination distance, degrees
    ``d_min`` (default ``goal_radius + agent_radius``)
        minimum origin-destination distance (a plan never starts inside its destination)
    ``obstacles`` (default ``30``)
        obstacle vessels per plan
    ``ais`` (default ``None``)
        AIS source for obstacle positions: a CSV path, a harness.ais.AISData or an (N, 2)
        lon/lat array; None: the synthetic sampler
    ``agent_radius`` (default ``0.00009``)
        vessel radius, degrees
    ``goal_radius`` (default ``0.001``)
        goal / destination circle radius, degrees
    ``obstacle_radius`` (default ``0.00019``)
        obstacle vessel radius, degrees
    ``view_size`` (default ``51``)
        side of the local view in pixels (odd)
    ``goal_box`` (default ``24``)
        half side, in pixels, of the intermediate-goal box
    ``max_steps`` (default ``100``)
        steps per episode before timeout
    ``max_episodes`` (default ``100``)
        episodes per plan
    ``episode`` (default ``"goal"``)
        episode mode, "goal" or "plan"
    ``view_channels`` (default ``"single"``)
        "single": one channel with the values below; "layers": three 0/255 channels (land,
        obstacles, goal)
    ``goal_draw_scale`` (default ``0.5``)
        the goal is drawn with radius goal_radius x goal_draw_scale (the original drew it at
        half its radius: 5 x 5 px)
    ``reward_arrive`` (default ``5.0``)
        reaching the intermediate goal or the destination
    ``reward_land`` (default ``-5.0``)
        hit_land
    ``reward_obstacle`` (default ``-5.0``)
        hit_obstacle
    ``reward_vanish`` (default ``-5.0``)
        vanish_target
    ``reward_goal_coef`` (default ``1000.0``)
        shaping: x (distance to the goal before - after), degrees
    ``reward_land_coef`` (default ``20.0``)
        shaping: x (distance to land before - after) is subtracted
    ``reward_step`` (default ``-0.01``)
        added to every non-terminal step
    ``plan_attempts`` (default ``1000``)
        origin/destination pairs tried per plan before giving up (MapError)
    ``render_mode`` (default ``None``)
        None or "rgb_array"
    ``seed`` (default ``None``)
        seed used by the first reset() when it gets none

    Version history
        v0: the paper's environment as in the authors' original code (see
        ../shared/docs/paper-and-original-environment.md for the numbers the paper omits).

    Augmentations use :attr:`action_type`, :attr:`action_directions`, :meth:`rotate_action`,
    :meth:`local_view`, :meth:`evaluate_transition` and :meth:`goal_in_view`; tests and
    scripted scenarios use :meth:`set_plan`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def _set_parameters(self, *, action_type: Any, episode: Any, view_channels: Any, render_mode: Any,
                        velocity: Any, d_max: Any, agent_radius: Any, goal_radius: Any,
                        obstacle_radius: Any, d_min: Any, obstacles: Any, view_size: Any,
                        goal_box: Any, max_steps: Any, max_episodes: Any, goal_draw_scale: Any,
                        plan_attempts: Any, reward_arrive: Any, reward_land: Any,
                        reward_obstacle: Any, reward_vanish: Any, reward_goal_coef: Any,
                        reward_land_coef: Any, reward_step: Any, seed: Any) -> None:
        """Check and store the scalar settings (everything but the map, planner, simplifier
        and AIS source); raises :class:`ConfigError` naming the setting."""
        self.action_type = _choice("action_type", action_type, ("discrete", "continuous"))
        self.episode_mode = _choice("episode", episode, _EPISODE_MODES)
        self.view_channels = _choice("view_channels", view_channels, _VIEW_CHANNELS)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.velocity = _number("velocity", velocity, low=0.0)
        self.d_max = _number("d_max", d_max, low=0.0)
        self.agent_radius = _number("agent_radius", agent_radius, low=0.0, strict=False)
        self.goal_radius = _number("goal_radius", goal_radius, low=0.0)
        self.obstacle_radius = _number("obstacle_radius", obstacle_radius, low=0.0, strict=False)
        self.d_min = (self.goal_radius + self.agent_radius if d_min is None
                      else _number("d_min", d_min, low=0.0, strict=False))
        if self.d_min >= self.d_max:
            raise ConfigError(f"d_min ({self.d_min}) must be smaller than d_max ({self.d_max})")
        self.n_obstacles = _number("obstacles", obstacles, low=0, strict=False, integer=True)
        self.view_size = _number("view_size", view_size, low=0, integer=True)
        if self.view_size % 2 == 0:
            raise ConfigError(f"view_size must be odd (the vessel is the centre pixel), got {view_size}")
        self.half = self.view_size // 2
        self.goal_box = _number("goal_box", goal_box, low=0, integer=True)
        if self.goal_box > self.half:
            raise ConfigError(f"goal_box ({goal_box} px) must be at most half the view ({self.half} px)")
        self.max_steps = _number("max_steps", max_steps, low=0, integer=True)
        self.max_episodes = _number("max_episodes", max_episodes, low=0, integer=True)
        self.goal_draw_scale = _number("goal_draw_scale", goal_draw_scale, low=0.0)
        self.plan_attempts = _number("plan_attempts", plan_attempts, low=0, integer=True)
        self.rewards = {k: float(_number(k, v)) for k, v in dict(
            reward_arrive=reward_arrive, reward_land=reward_land, reward_obstacle=reward_obstacle,
            reward_vanish=reward_vanish, reward_goal_coef=reward_goal_coef,
            reward_land_coef=reward_land_coef, reward_step=reward_step).items()}
        self._default_seed = None if seed is None else _number("seed", seed, low=0, strict=False,
                                                               integer=True)
        if self.n_obstacles > MAX_OBSTACLES:
            raise ConfigError(f"obstacles must be at most {MAX_OBSTACLES:,} per plan (each is "
                              f"drawn into the plan's raster and checked every step), got "
                              f"{self.n_obstacles:,}")
        if self.max_steps > MAX_STEPS or self.max_episodes > MAX_STEPS:
            raise ConfigError(f"max_steps and max_episodes must be at most {MAX_STEPS:,}")
        if self.view_size > MAX_VIEW:
            raise ConfigError(f"view_size must be at most {MAX_VIEW} px, got {self.view_size}")

    @classmethod
    def check_settings(cls, **settings: Any) -> None:
        """Validate env settings (the keyword arguments of ``harness/VesselNav-v0`` other than
        the map, planner, simplifier and AIS source) without building the env: unknown keys
        and bad values raise :class:`ConfigError`. The suite loader checks every cell with it."""
        import inspect

        sig = inspect.signature(cls.__init__)
        known = [k for k in sig.parameters if k != "self"]
        for key in settings:
            if key not in known:
                close = difflib.get_close_matches(key, known, n=1)
                raise ConfigError(f"harness/VesselNav-v0 has no setting {key!r}"
                                  + (f"; did you mean {close[0]!r}?" if close else
                                     f"; settings: {', '.join(known)}"))
        bound = sig.bind_partial(None, **settings)
        bound.apply_defaults()
        args = {k: v for k, v in bound.arguments.items()
                if k not in ("self", "map", "map_params", "planner", "planner_params", "simplifier",
                             "simplifier_params", "ais")}
        cls.__new__(cls)._set_parameters(**args)

    def __init__(
        self,
        map: str | GeoMap | MapSource = "halifax",
        map_params: dict[str, Any] | None = None,
        planner: str | PathPlanner = "floyd",
        planner_params: dict[str, Any] | None = None,
        simplifier: str | Simplifier = "rdp",
        simplifier_params: dict[str, Any] | None = None,
        action_type: str = "discrete",
        velocity: float = 0.001,
        d_max: float = 0.02,
        d_min: float | None = None,
        obstacles: int = 30,
        ais: Any = None,
        agent_radius: float = 0.00009,
        goal_radius: float = 0.001,
        obstacle_radius: float = 0.00019,
        view_size: int = 51,
        goal_box: int = 24,
        max_steps: int = 100,
        max_episodes: int = 100,
        episode: str = "goal",
        view_channels: str = "single",
        goal_draw_scale: float = 0.5,
        reward_arrive: float = 5.0,
        reward_land: float = -5.0,
        reward_obstacle: float = -5.0,
        reward_vanish: float = -5.0,
        reward_goal_coef: float = 1000.0,
        reward_land_coef: float = 20.0,
        reward_step: float = -0.01,
        plan_attempts: int = 1000,
        render_mode: str | None = None,
        seed: int | None = None,
    ):
        # -- parameters (checked without building anything: check_settings) --------------
        self._set_parameters(action_type=action_type, episode=episode,
            view_channels=view_channels, render_mode=render_mode, velocity=velocity,
            d_max=d_max, agent_radius=agent_radius, goal_radius=goal_radius,
            obstacle_radius=obstacle_radius, d_min=d_min, obstacles=obstacles,
            view_size=view_size, goal_box=goal_box, max_steps=max_steps,
            max_episodes=max_episodes, goal_draw_scale=goal_draw_scale,
            plan_attempts=plan_attempts, reward_arrive=reward_arrive, reward_land=reward_land,
            reward_obstacle=reward_obstacle, reward_vanish=reward_vanish,
            reward_goal_coef=reward_goal_coef, reward_land_coef=reward_land_coef,
            reward_step=reward_step, seed=seed)

        # -- map, planner, simplifier ----------------------------------------------------
        self.geomap = resolve_map(map, map_params)
        self.planner_name = planner if isinstance(planner, str) else getattr(planner, "name", "")
        planner_obj = _resolve_plugin("planner", planner, planner_params, PathPlanner)
        self.simplifier = _resolve_plugin("simplifier", simplifier, simplifier_params, Simplifier)
        if isinstance(planner, str):  # prepared planners are shared by envs on the same map
            pkey = (id(self.geomap), _key(planner, planner_params or {}))
            hit = _PLANNERS.get(pkey)
            if hit is None or hit[0] is not self.geomap:
                hit = (self.geomap, planner_obj.prepare(self.geomap) or planner_obj)
                _PLANNERS[pkey] = hit
                while len(_PLANNERS) > _PLANNER_CACHE_SIZE:
                    _PLANNERS.popitem(last=False)
            _PLANNERS.move_to_end(pkey)
            self.planner = hit[1]
        else:
            self.planner = planner_obj.prepare(self.geomap) or planner_obj

        res = self.resolution = self.geomap.resolution
        step_px = self.velocity / res * math.sqrt(2.0)
        self.pad = self.half + 2 + math.ceil(step_px)
        self._md = _map_data(self.geomap, self.pad)
        self._lon_min, self._lat_max = self.geomap.bbox[0], self.geomap.bbox[3]
        self._map_w = self.geomap.width
        self._inv_res = 1.0 / res
        # radii in pixels
        self._r_goal_contact = (self.agent_radius + self.goal_radius) / res
        self._r_obs_contact = (self.agent_radius + self.obstacle_radius) / res
        self._r_goal_draw = max(self.goal_radius * self.goal_draw_scale / res, 1e-9)
        self._r_obs_draw = max(self.obstacle_radius / res, 1e-9)
        self._goal_box_deg = view_half_box_deg(res, self.goal_box)
        # the "near an obstacle" square: (2k+1)^2 pixels around each obstacle's pixel. A move
        # that comes closer than the contact radius R to an obstacle passes through a pixel
        # at most ceil(R) rows / columns from the obstacle's; the step's fast path looks at
        # the move's pixel box grown by 1, so k = ceil(R) - 1 suffices (+1 for safety)
        self._near_k = k = math.ceil(self._r_obs_contact)
        wp = self._md.base.shape[1]
        self._near_offsets = ((np.arange(-k, k + 1) * wp)[:, None] + np.arange(-k, k + 1)).ravel()

        # -- obstacle source -------------------------------------------------------------
        self.ais = None
        self._ais_positions = np.zeros((0, 2))
        if ais is not None:
            from harness.ais import load_ais

            self.ais = load_ais(ais)
            pos = self.ais.positions
            self._ais_positions = pos[~self.geomap.is_land(pos[:, 0], pos[:, 1])]
            if self.n_obstacles and not len(self._ais_positions):
                raise ConfigError(f"none of the {len(pos)} AIS positions of {self.ais.source} lies "
                                  f"on water inside map {self.geomap.name!r} {self.geomap.bbox}")

        # -- spaces ----------------------------------------------------------------------
        n_ch = 1 if self.view_channels == "single" else 3
        self.observation_space = spaces.Box(0, 255, (n_ch, self.view_size, self.view_size), np.uint8)
        if self.action_type == "discrete":
            self.action_space: spaces.Space = spaces.Discrete(len(ACTION_DIRECTIONS))
            self.action_directions: np.ndarray | None = ACTION_DIRECTIONS.copy()
            self._deltas = [(float(e) * self.velocity, float(n) * self.velocity)
                            for e, n in ACTION_DIRECTIONS]
            self._rot_table: np.ndarray | None = _rotation_table(ACTION_DIRECTIONS)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
            self.action_directions = None
            self._deltas = []
            self._rot_table = None

        # -- per-plan rasters (copies of the map's) --------------------------------------
        md = self._md
        self._plan_raster = md.base.copy()  # land + the plan's obstacles
        self._ep_raster = md.base.copy()  # + the current goal
        self._hazard = md.land.astype(np.uint8)  # bit 1: land; bit 2: near an obstacle
        self._plan_flat = self._plan_raster.reshape(-1)
        self._ep_flat = self._ep_raster.reshape(-1)
        self._hazard_flat = self._hazard.reshape(-1)
        # flat indices of what the current plan drew: obstacles, their "near" squares, goal
        self._obs_patch = self._near_patch = self._goal_patch = np.zeros(0, np.intp)
        self._obs_y = np.zeros(0)
        self._obs_x = np.zeros(0)

        # -- state -----------------------------------------------------------------------
        self.plan: Plan | None = None
        self._pending_plan: dict[str, Any] | None = None
        self._plan_seed = 0
        self._seeded = False
        self._batch: dict[str, Any] | None = None
        self._plan_counter = 0
        self._plan_alive = False
        self._episode_over = True
        self._pos = (0.0, 0.0)
        self._goal = (0.0, 0.0)
        self._dest = (0.0, 0.0)
        self._waypoints = np.zeros((0, 2))
        self._wp_next = 0
        self._episode_in_plan = 0
        self._step_in_episode = 0
        self._trajectory: list[tuple[float, float]] = []
        self.plans_ended = 0
        self.plans_succeeded = 0

    # ==================================================================================
    # coordinates
    # ==================================================================================
    def _to_px(self, lon: Any, lat: Any) -> tuple[Any, Any]:
        """Continuous padded-pixel ``(y, x)`` of lon/lat (scalars or arrays)."""
        return ((self._lat_max - lat) * self._inv_res + self.pad,
                (lon - self._lon_min) * self._inv_res + self.pad)

    def _check_in_raster(self, lonlat: tuple[float, float], what: str) -> tuple[float, float]:
        y, x = self._to_px(*lonlat)
        h, w = self._md.base.shape
        m = self.half + 1
        if not (m <= y < h - m and m <= x < w - m):
            raise ValueError(f"{what} {lonlat} is too far outside map {self.geomap.name!r}")
        return y, x

    # ==================================================================================
    # action geometry (for augmentations)
    # ==================================================================================
    def rotate_action(self, action: Any, k: int) -> Any:
        """The action that matches ``action`` on the map turned by ``k`` quarter turns
        counter-clockwise (the observation ``np.rot90(obs, k, axes=(-2, -1))``): its
        direction ``(east, north)`` turned by ``k * 90`` degrees counter-clockwise,
        ``(e, n) -> (-n, e)`` per quarter turn. Works on one action or an array of them
        (discrete: integers; continuous: ``(..., 2)`` floats)."""
        k = int(k) % 4
        if self._rot_table is not None:
            out = self._rot_table[k][np.asarray(action, dtype=np.int64)]
            return int(out) if np.ndim(out) == 0 else out
        return rotate_vectors(action, k)

    def _action_delta(self, action: Any) -> tuple[float, float]:
        if self._deltas:
            if isinstance(action, (bool, np.bool_)):
                raise ValueError(f"invalid action {action!r} for Discrete(8): expected an integer")
            try:
                a = operator.index(action)
            except TypeError:
                raise ValueError(f"invalid action {action!r} for Discrete(8): expected an integer "
                                 "0..7 (N, NE, E, SE, S, SW, W, NW)") from None
            if not 0 <= a < 8:
                raise ValueError(f"invalid action {a} for Discrete(8): expected 0..7 "
                                 "(N, NE, E, SE, S, SW, W, NW)")
            return self._deltas[a]
        try:
            arr = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"invalid action {action!r}: expected 2 numbers (v_east, v_north) "
                             "in [-1, 1]") from None
        if arr.shape != (2,):
            raise ValueError(f"invalid action of shape {arr.shape}: expected (2,) = "
                             "(v_east, v_north) in [-1, 1]")
        e, n = float(arr[0]), float(arr[1])
        if not (-_ACTION_TOL <= e <= _ACTION_TOL and -_ACTION_TOL <= n <= _ACTION_TOL):
            raise ValueError(f"invalid action {arr.tolist()}: each component must be a finite "
                             "number in [-1, 1]")  # NaN fails the comparison too
        return min(max(e, -1.0), 1.0) * self.velocity, min(max(n, -1.0), 1.0) * self.velocity

    # ==================================================================================
    # plans
    # ==================================================================================
    def set_plan(self, origin: tuple[float, float], destination: tuple[float, float],
                 obstacles: Any = None, path: Any = None) -> None:
        """Make the next :meth:`reset` start this plan (abandoning any plan in progress).

        ``obstacles``: ``(K, 2)`` lon/lat centres (``None``: those the sampled plan of that
        id would have, ``()``: none).
        ``path``: ``(N, 2)`` lon/lat waypoints from origin to destination, used as the
        simplified path as given (``None``: the planner and simplifier make it).
        ``reset(options={"plan": {...}})`` with the same keys does the same.
        """
        origin = self._check_point("origin", origin)
        destination = self._check_point("destination", destination)
        obs = None
        if obstacles is not None:
            obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
            if not np.isfinite(obs).all():
                raise ConfigError("obstacle positions must be finite lon/lat pairs")
        wp = None
        if path is not None:
            wp = np.asarray(path, dtype=float).reshape(-1, 2)
            if len(wp) < 1 or not np.isfinite(wp).all():
                raise ConfigError("path must be a non-empty (N, 2) array of finite lon/lat")
        self._pending_plan = {"origin": origin, "destination": destination,
                              "obstacles": obs, "path": wp}

    def _check_point(self, what: str, p: Any) -> tuple[float, float]:
        try:
            lon, lat = (float(v) for v in p)
        except (TypeError, ValueError):
            raise ConfigError(f"{what} must be a (lon, lat) pair, got {p!r}") from None
        if not (math.isfinite(lon) and math.isfinite(lat)):
            raise ConfigError(f"{what} must be finite, got {p!r}")
        if bool(self.geomap.is_land(lon, lat)):
            raise ConfigError(f"{what} {p!r} is on land or outside map {self.geomap.name!r}")
        return lon, lat

    # -- plan sampling: plan i depends on the reset seed and i only -----------------------
    #
    # Plans are drawn in batches of _PLAN_BATCH with numpy (batch b from its own generator
    # seeded by (plan seed, b)): per plan the obstacles, _ORIGIN_TRIES origins on water
    # clear of the obstacles and, for each, the first of _DEST_TRIES destination candidates
    # (uniform in the disc of radius d_max, >= d_min away, on water, off the obstacles).
    # The first origin the planner connects to its destination makes the plan; when none
    # does, the plan's own generator (seeded by (plan seed, i)) draws further pairs.

    def _water_points(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform on the map's water, ``(n, 2)`` lon/lat."""
        flat = self._md.water_flat
        u = rng.random((n, 3))
        r, c = np.divmod(flat[(u[:, 0] * len(flat)).astype(np.intp)], self._map_w)
        return np.column_stack([self._lon_min + (c + u[:, 2]) * self.resolution,
                                self._lat_max - (r + u[:, 1]) * self.resolution])

    def _on_water(self, pts: np.ndarray) -> np.ndarray:
        rows = np.floor((self._lat_max - pts[..., 1]) * self._inv_res).astype(np.intp)
        cols = np.floor((pts[..., 0] - self._lon_min) * self._inv_res).astype(np.intp)
        h, w = self.geomap.shape
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        ok = np.zeros(rows.shape, bool)
        ok[inside] = ~self.geomap.land[rows[inside], cols[inside]]
        return ok

    def _plan_batch(self, b: int) -> dict[str, Any]:
        if self._batch is not None and self._batch["b"] == b and self._batch["seed"] == self._plan_seed:
            return self._batch
        B, K, D, n = _PLAN_BATCH, _ORIGIN_TRIES, _DEST_TRIES, self.n_obstacles
        rng = np.random.default_rng(np.random.SeedSequence(self._plan_seed, spawn_key=(b,)))
        if n and self.ais is not None:  # a random subset of the AIS positions per plan
            pos = self._ais_positions
            m = len(pos)
            if m <= 4 * n:
                idx = np.argsort(rng.random((B, m)), axis=1)[:, :n]
            else:
                idx = np.stack([rng.choice(m, n, replace=False) for _ in range(B)])
            obs = pos[idx]
        else:
            obs = self._water_points(rng, B * n).reshape(B, n, 2)
        org = self._water_points(rng, B * K).reshape(B, K, 2)
        u = rng.random((B, K, D, 2))
        rad = self.d_max * np.sqrt(u[..., 0])
        ang = 2.0 * np.pi * u[..., 1]
        dst = org[:, :, None, :] + np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=-1)
        valid = (rad >= self.d_min) & self._on_water(dst)
        first = valid.argmax(axis=2)
        ok = valid.any(axis=2)
        dest = np.take_along_axis(dst, first[:, :, None, None], axis=2)[:, :, 0, :]
        if obs.shape[1]:  # origins and destinations clear of the plan's obstacles
            co, cd = self._clearances()
            ox_, oy_ = obs[:, None, :, 0], obs[:, None, :, 1]
            d_o = (org[:, :, None, 0] - ox_) ** 2 + (org[:, :, None, 1] - oy_) ** 2
            d_d = (dest[:, :, None, 0] - ox_) ** 2 + (dest[:, :, None, 1] - oy_) ** 2
            ok &= (d_o.min(-1) > co * co) & (d_d.min(-1) > cd * cd)
        # obstacle stamps (flat padded indices), split per plan
        wp = self._md.base.shape[1]
        m = obs.shape[1]
        oy, ox = self._to_px(obs[..., 0].ravel(), obs[..., 1].ravel())
        r, c, owner = disc_pixels_many(oy, ox, self._r_obs_draw)
        drawn = r * wp + c
        keep = self._md.base.reshape(-1)[drawn] == WATER  # land stays land
        drawn, owner = drawn[keep], owner[keep]
        cuts = np.searchsorted(owner, np.arange(0, B * m + 1, max(m, 1))) if m else np.zeros(B + 1, int)
        near = (self._near_offsets[None, :]
                + (oy.astype(np.intp) * wp + ox.astype(np.intp))[:, None]).reshape(B, -1)
        self._batch = {
            "b": b, "seed": self._plan_seed, "obstacles": obs, "origins": org, "dest": dest,
            "ok": ok, "oy": oy.reshape(B, m), "ox": ox.reshape(B, m), "near": near,
            "drawn": [drawn[cuts[j]:cuts[j + 1]] for j in range(B)],
        }
        return self._batch

    def _clearances(self) -> tuple[float, float]:
        """Obstacle centres stay this far from the origin (the vessel's first move cannot
        touch them) and from the destination (its circle stays free)."""
        return (self.agent_radius + self.obstacle_radius + 2 * self.resolution,
                self.goal_radius + self.obstacle_radius)

    def _make_plan(self, plan_id: int) -> tuple[Plan, tuple[Any, ...] | None]:
        """The plan and its precomputed obstacle pixels (``None``: compute them)."""
        pending, self._pending_plan = self._pending_plan, None
        if pending is not None:
            return self._pending_to_plan(plan_id, pending), None
        batch = self._plan_batch(plan_id // _PLAN_BATCH)
        j = plan_id % _PLAN_BATCH
        obstacles = batch["obstacles"][j]
        px = (batch["drawn"][j], batch["near"][j], batch["oy"][j], batch["ox"][j])
        for k in range(_ORIGIN_TRIES):
            if not batch["ok"][j, k]:
                continue
            origin = (float(batch["origins"][j, k, 0]), float(batch["origins"][j, k, 1]))
            dest = (float(batch["dest"][j, k, 0]), float(batch["dest"][j, k, 1]))
            plan = self._connect(plan_id, origin, dest, obstacles, attempts=k + 1)
            if plan is not None:
                return plan, px
        # rare: keep drawing pairs from the plan's own generator
        rng = np.random.default_rng(np.random.SeedSequence(self._plan_seed, spawn_key=(plan_id, 1)))
        co, cd = self._clearances()
        for attempt in range(_ORIGIN_TRIES + 1, self.plan_attempts + 1):
            o = self._water_points(rng, 1)[0]
            u = rng.random((_DEST_TRIES, 2))
            rad = self.d_max * np.sqrt(u[:, 0])
            ang = 2.0 * np.pi * u[:, 1]
            cand = o + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
            valid = (rad >= self.d_min) & self._on_water(cand)
            if len(obstacles):
                if (((obstacles - o) ** 2).sum(-1) <= co * co).any():
                    continue
                valid &= (((cand[:, None, :] - obstacles[None]) ** 2).sum(-1) > cd * cd).all(-1)
            if not valid.any():
                continue
            d = cand[int(valid.argmax())]
            plan = self._connect(plan_id, (float(o[0]), float(o[1])), (float(d[0]), float(d[1])),
                                 obstacles, attempts=attempt)
            if plan is not None:
                return plan, px
        raise MapError(f"no connected origin/destination pair within d_max={self.d_max} found on "
                       f"map {self.geomap.name!r} after {self.plan_attempts} attempts; increase "
                       "d_max or plan_attempts, or check that the map has connected water")

    def _connect(self, plan_id: int, origin: tuple[float, float], dest: tuple[float, float],
                 obstacles: np.ndarray, **meta: Any) -> Plan | None:
        result = self.planner.plan(origin, dest)
        if not result.reachable or len(result.path) == 0:
            return None
        path = np.asarray(result.path, dtype=float)
        return self._finish_plan(plan_id, origin, dest, obstacles, path, self._simplify(path), **meta)

    def _pending_to_plan(self, plan_id: int, pending: dict[str, Any]) -> Plan:
        origin, dest = pending["origin"], pending["destination"]
        if pending["path"] is not None:
            path = waypoints = pending["path"]
        else:
            result = self.planner.plan(origin, dest)
            if not result.reachable:
                raise ConfigError(f"the planner cannot connect {origin} to {dest}: {result.reason}")
            path = np.asarray(result.path, dtype=float)
            waypoints = self._simplify(path)
        obstacles = pending["obstacles"]
        if obstacles is None:  # the obstacles the sampled plan of this id would have
            obstacles = self._plan_batch(plan_id // _PLAN_BATCH)["obstacles"][plan_id % _PLAN_BATCH]
        return self._finish_plan(plan_id, origin, dest, obstacles, path, waypoints, given=True)

    def _simplify(self, path: np.ndarray) -> np.ndarray:
        if len(path) <= 2:
            return path
        return np.asarray(self.simplifier.simplify(path, self.geomap), dtype=float)

    def _finish_plan(self, plan_id: int, origin: tuple[float, float], dest: tuple[float, float],
                     obstacles: Any, path: np.ndarray, waypoints: np.ndarray,
                     **meta: Any) -> Plan:
        wp = np.asarray(waypoints, dtype=float).reshape(-1, 2)
        if len(wp) == 0 or wp[-1, 0] != dest[0] or wp[-1, 1] != dest[1]:
            wp = np.vstack([wp, dest])
        obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 2)
        return Plan(plan_id, origin, dest, obstacles, path.reshape(-1, 2), wp, meta)

    # -- per-plan rasters -------------------------------------------------------------
    def _obstacle_pixels(self, obstacles: np.ndarray) -> tuple[Any, ...]:
        """Drawn pixels, "near" squares and pixel centres of obstacles (flat padded)."""
        h, w = self._md.base.shape
        oy, ox = self._to_px(obstacles[:, 0], obstacles[:, 1])
        m = max(self._near_k, math.ceil(self._r_obs_draw)) + 1
        ok = (oy >= m) & (oy < h - m) & (ox >= m) & (ox < w - m)  # others cannot matter
        oy, ox = oy[ok], ox[ok]
        r, c, _ = disc_pixels_many(oy, ox, self._r_obs_draw)
        drawn = r * w + c
        drawn = drawn[self._md.base.reshape(-1)[drawn] == WATER]
        near = (self._near_offsets[None, :]
                + (oy.astype(np.intp) * w + ox.astype(np.intp))[:, None]).ravel()
        return drawn, near, oy, ox

    def _install_plan(self, plan: Plan, px: tuple[Any, ...] | None = None) -> None:
        """Erase the last plan's obstacles and goal, draw the new plan's obstacles."""
        base_flat, plan_flat, ep_flat = self._md.base.reshape(-1), self._plan_flat, self._ep_flat
        gp = self._goal_patch
        ep_flat[gp] = plan_flat[gp]
        d = self._obs_patch
        plan_flat[d] = ep_flat[d] = base_flat[d]
        self._hazard_flat[self._near_patch] &= 1
        drawn, near, self._obs_y, self._obs_x = px or self._obstacle_pixels(plan.obstacles)
        plan_flat[drawn] = ep_flat[drawn] = OBSTACLE
        # a square around each obstacle that the vessel's centre must enter to touch it
        # (contact radius + 1 px): the step's fast path skips every move that avoids them
        self._hazard_flat[near] |= 2
        self._obs_patch, self._near_patch = drawn, near
        self._goal_patch = np.zeros(0, np.intp)

    def _goal_stamp(self, goal: tuple[float, float]) -> np.ndarray:
        """Flat padded indices of the goal disc (only its water pixels are painted)."""
        gy, gx = self._to_px(*goal)
        h, w = self._md.base.shape
        k = self._r_goal_draw + 2
        if not (k <= gy < h - k and k <= gx < w - k):
            return np.zeros(0, np.intp)
        return disc_stamp_flat(gy, gx, self._r_goal_draw, w)

    def _set_goal(self, goal: tuple[float, float]) -> None:
        gp = self._goal_patch
        self._ep_flat[gp] = self._plan_flat[gp]
        self._goal = goal
        gp = self._goal_stamp(goal)
        # water -> goal; land and obstacles stay on top
        self._ep_flat[gp] = _GOAL_PAINT[self._plan_flat[gp]]
        self._goal_patch = gp

    def _next_goal(self) -> None:
        ig = intermediate_goal(self._pos, self._waypoints[self._wp_next:], self._goal_box_deg)
        self._wp_next += ig.n_reached
        self._set_goal((float(ig.point[0]), float(ig.point[1])))
        self._episode_in_plan += 1
        self._step_in_episode = 0

    def _start_plan(self) -> None:
        plan, px = self._make_plan(self._plan_counter)
        self._plan_counter += 1
        self.plan = plan
        self._install_plan(plan, px)
        self._pos = plan.origin
        self._dest = plan.destination
        self._waypoints = plan.waypoints
        # the origin itself is never an intermediate goal
        wp0 = plan.waypoints[0]
        self._wp_next = int(len(plan.waypoints) > 1 and wp0[0] == plan.origin[0]
                            and wp0[1] == plan.origin[1])
        self._episode_in_plan = 0
        self._plan_alive = True
        self._trajectory = [self._pos]

    # ==================================================================================
    # Gymnasium API
    # ==================================================================================
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start the next episode: in ``episode="goal"`` mode the next intermediate goal of
        the plan in progress, or a new plan when it ended; in ``episode="plan"`` mode a new
        plan. ``seed`` restarts the plan sequence (plan ids from 0). ``options``:
        ``new_plan=True`` abandons the plan in progress; ``plan={...}`` starts the given plan
        (keys of :meth:`set_plan`). A reset before the episode ended abandons its plan."""
        if seed is None and self._default_seed is not None and not self._seeded:
            seed = self._default_seed
        super().reset(seed=seed)
        options = options or {}
        if seed is not None or not self._seeded:
            # the plan sequence depends on this seed only (one generator per plan id)
            self._plan_seed = int(self.np_random.integers(0, 2**63 - 1))
            self._seeded = True
            self._plan_counter = 0
            self._plan_alive = False
        if "plan" in options:
            p = dict(options["plan"])
            self.set_plan(p.pop("origin"), p.pop("destination"), **p)
        if (not self._plan_alive or self.episode_mode == "plan" or not self._episode_over
                or options.get("new_plan") or self._pending_plan is not None):
            self._start_plan()
        self._next_goal()
        self._episode_over = False
        assert self.plan is not None
        info = {"plan_id": self.plan.plan_id, "position": self._pos, "goal": self._goal,
                "destination": self._dest, "episode_in_plan": self._episode_in_plan}
        return self._observe(), info

    def step(self, action: Any):
        if self._episode_over:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        dlon, dlat = self._action_delta(action)
        prev = self._pos
        pos = (prev[0] + dlon, prev[1] + dlat)
        goal = self._goal
        reward, outcome = self._evaluate(prev, pos, goal)
        self._pos = pos
        self._step_in_episode += 1
        terminated = truncated = plan_ended = success = False
        if outcome == "normal":
            if self._step_in_episode >= self.max_steps:
                outcome = "timeout"
                truncated = plan_ended = True
        elif outcome == "arrive_target":
            if self._episode_in_plan >= self.max_episodes:
                plan_ended = True  # out of episodes: the plan fails
                if self.episode_mode == "goal":
                    terminated = True
                else:
                    truncated = True
            elif self.episode_mode == "goal":
                terminated = True
            else:
                self._next_goal()
        elif outcome == "arrive_destination":
            terminated = plan_ended = success = True
        else:  # hit_land, hit_obstacle, vanish_target
            terminated = plan_ended = True
        if plan_ended:
            self._plan_alive = False
            self.plans_ended += 1
            self.plans_succeeded += success
        if terminated or truncated:
            self._episode_over = True
        if self.render_mode is not None:
            self._trajectory.append(pos)
        info = {"outcome": outcome, "plan_id": self._plan_counter - 1, "plan_ended": plan_ended,
                "plan_success": success, "position": pos, "prev_position": prev, "goal": goal,
                "episode_in_plan": self._episode_in_plan, "step_in_episode": self._step_in_episode}
        return self._observe(), reward, terminated, truncated, info

    def _observe(self) -> np.ndarray:
        y, x = self._to_px(*self._pos)
        r, c = int(y), int(x)  # padded coordinates are positive: int() is floor()
        h = self.half
        view = self._ep_raster[r - h:r + h + 1, c - h:c + h + 1]
        if self.view_channels == "single":
            return view[None].copy()
        return _layers(view)

    # ==================================================================================
    # transition evaluation (also for goal relabelling)
    # ==================================================================================
    def _evaluate(self, prev: tuple[float, float], pos: tuple[float, float],
                  goal: tuple[float, float]) -> tuple[float, str]:
        """Reward and outcome of the move ``prev -> pos`` towards ``goal`` (no step limit).

        The earliest event along the swept segment wins (ties: land, obstacle,
        destination, goal); without one, a goal outside the new view is ``vanish_target``.
        """
        inv, pad, lon0, lat1 = self._inv_res, self.pad, self._lon_min, self._lat_max
        y0, x0 = (lat1 - prev[1]) * inv + pad, (prev[0] - lon0) * inv + pad
        y1, x1 = (lat1 - pos[1]) * inv + pad, (pos[0] - lon0) * inv + pad
        best_t, best = 2.0, ""
        r_lo, r_hi = (int(y0), int(y1)) if y0 <= y1 else (int(y1), int(y0))
        c_lo, c_hi = (int(x0), int(x1)) if x0 <= x1 else (int(x1), int(x0))
        # one slice decides for almost every move: no land and no obstacle anywhere near
        hz = self._hazard[r_lo - 1:r_hi + 2, c_lo - 1:c_hi + 2]
        if hz.any():
            bits = int(np.bitwise_or.reduce(hz, axis=None))
            if bits & 1:
                t = geometry.first_cell_hit(self._md.land, y0, x0, y1, x1)
                if t is not None:
                    best_t, best = t, "hit_land"
            if bits & 2:
                t = geometry.circles_contact(y0, x0, y1, x1, self._obs_y, self._obs_x,
                                             self._r_obs_contact)
                if t is not None and t < best_t:
                    best_t, best = t, "hit_obstacle"
        dest = self._dest
        dy, dx = (lat1 - dest[1]) * inv + pad, (dest[0] - lon0) * inv + pad
        t = geometry.circle_contact(y0, x0, y1, x1, dy, dx, self._r_goal_contact)
        if t is not None and t < best_t:
            best_t, best = t, "arrive_destination"
        if goal[0] != dest[0] or goal[1] != dest[1]:
            gy, gx = (lat1 - goal[1]) * inv + pad, (goal[0] - lon0) * inv + pad
            t = geometry.circle_contact(y0, x0, y1, x1, gy, gx, self._r_goal_contact)
            if t is not None and t < best_t:
                best_t, best = t, "arrive_target"
        else:
            gy, gx = dy, dx
        rw = self.rewards
        if best:
            if best == "hit_land":
                return rw["reward_land"], best
            if best == "hit_obstacle":
                return rw["reward_obstacle"], best
            return rw["reward_arrive"], best
        h = self.half
        if abs(math.floor(gy) - int(y1)) > h or abs(math.floor(gx) - int(x1)) > h:
            return rw["reward_vanish"], "vanish_target"
        dl = self._md.dland
        dg0 = math.hypot(goal[0] - prev[0], goal[1] - prev[1])
        dg1 = math.hypot(goal[0] - pos[0], goal[1] - pos[1])
        reward = (rw["reward_goal_coef"] * (dg0 - dg1)
                  - rw["reward_land_coef"] * (float(dl[int(y0), int(x0)]) - float(dl[int(y1), int(x1)]))
                  + rw["reward_step"])
        return reward, "normal"

    def evaluate_transition(self, prev_position: tuple[float, float], position: tuple[float, float],
                            goal: tuple[float, float]) -> tuple[float, bool, str]:
        """``(reward, terminated, outcome)`` of the move ``prev_position -> position`` had the
        goal been ``goal``, with the current plan's obstacles and destination (a
        ``compute_reward`` for goal relabelling).

        The step limit is not applied (``timeout`` is never returned). ``terminated``
        follows the episode mode: with ``episode="plan"`` reaching an intermediate goal is
        not terminal.
        """
        prev = (float(prev_position[0]), float(prev_position[1]))
        pos = (float(position[0]), float(position[1]))
        g = (float(goal[0]), float(goal[1]))
        self._check_in_raster(prev, "prev_position")
        self._check_in_raster(pos, "position")
        reward, outcome = self._evaluate(prev, pos, g)
        terminated = outcome != "normal" and not (outcome == "arrive_target"
                                                  and self.episode_mode == "plan")
        return reward, terminated, outcome

    def local_view(self, position: tuple[float, float], goal: tuple[float, float]) -> np.ndarray:
        """The observation with the vessel at ``position`` and the goal at ``goal``, with the
        current plan's obstacles (for goal relabelling; call it before the next reset)."""
        pos = (float(position[0]), float(position[1]))
        y, x = self._check_in_raster(pos, "position")
        r, c = int(y), int(x)
        h, n = self.half, self.view_size
        view = self._plan_raster[r - h:r + h + 1, c - h:c + h + 1].copy()
        w = self._md.base.shape[1]
        flat = self._goal_stamp((float(goal[0]), float(goal[1])))
        gr, gc = flat // w - (r - h), flat % w - (c - h)
        keep = (gr >= 0) & (gr < n) & (gc >= 0) & (gc < n)
        gr, gc = gr[keep], gc[keep]
        view[gr, gc] = _GOAL_PAINT[view[gr, gc]]
        return view[None] if self.view_channels == "single" else _layers(view)

    def goal_in_view(self, position: tuple[float, float], goal: tuple[float, float]) -> bool:
        """Whether ``goal``'s pixel lies inside the view centred on ``position``."""
        y, x = self._to_px(float(position[0]), float(position[1]))
        gy, gx = self._to_px(float(goal[0]), float(goal[1]))
        return (abs(math.floor(gy) - math.floor(y)) <= self.half
                and abs(math.floor(gx) - math.floor(x)) <= self.half)

    # ==================================================================================
    # rendering and read-only state
    # ==================================================================================
    def render(self) -> np.ndarray | None:
        """``render_mode="rgb_array"``: the global map (vessel, obstacles, path, goal)
        beside the local view, as an ``(H, W, 3)`` uint8 image."""
        if self.render_mode != "rgb_array":
            return None
        return render_vessel_frame(self)

    @property
    def position(self) -> tuple[float, float]:
        return self._pos

    @property
    def goal(self) -> tuple[float, float]:
        return self._goal

    @property
    def destination(self) -> tuple[float, float]:
        return self._dest

    @property
    def trajectory(self) -> list[tuple[float, float]]:
        """Positions of the current plan so far (recorded when ``render_mode`` is set)."""
        return list(self._trajectory)

    @property
    def plan_seed(self) -> int:
        return self._plan_seed


#: what a goal pixel becomes over each raster value: water -> goal, the rest unchanged
_GOAL_PAINT = np.arange(256, dtype=np.uint8)
_GOAL_PAINT[WATER] = GOAL


def _layers(view: np.ndarray) -> np.ndarray:
    out = np.empty((3,) + view.shape, dtype=np.uint8)
    np.multiply(view == LAND, 255, out=out[0], casting="unsafe")
    np.multiply(view == OBSTACLE, 255, out=out[1], casting="unsafe")
    np.multiply(view == GOAL, 255, out=out[2], casting="unsafe")
    return out


def _rotation_table(dirs: np.ndarray) -> np.ndarray:
    """``table[k, a]``: the action whose direction is ``dirs[a]`` turned ``k`` quarter
    turns counter-clockwise."""
    table = np.zeros((4, len(dirs)), dtype=np.int64)
    for k in range(4):
        rot = rotate_vectors(dirs, k)
        for i, v in enumerate(rot):
            j = np.flatnonzero(np.all(np.abs(dirs - v) < 1e-9, axis=1))
            if len(j) != 1:
                raise ValueError("the action directions are not closed under quarter turns")
            table[k, i] = j[0]
    return table


def rotate_vectors(v: Any, k: int) -> np.ndarray:
    """``(..., 2)`` vectors ``(east, north)`` turned ``k`` quarter turns counter-clockwise."""
    a = np.asarray(v, dtype=np.float64 if np.asarray(v).dtype == np.float64 else np.float32)
    k = int(k) % 4
    e, n = a[..., 0], a[..., 1]
    if k == 0:
        out = (e, n)
    elif k == 1:
        out = (-n, e)
    elif k == 2:
        out = (-e, -n)
    else:
        out = (n, -e)
    return np.stack(out, axis=-1).astype(a.dtype, copy=False)
