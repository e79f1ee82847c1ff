"""The navigation core that ``harness/VesselNav-v0`` and ``harness/MultiVesselNav-v0`` share.

:class:`NavCore` is one map with its planner, simplifier and obstacle source, seen the way
the environments see it: the padded raster (:class:`MapData`), continuous padded-pixel
coordinates, the action geometry (moves, quarter-turn rotations), the contact and drawing
radii in pixels, goal stamps and obstacle pixels for the view rasters, and the checks of
points and actions. Plans are sampled by :class:`harness.envs.nav.plans.PlanSampler` over a
core; the settings are :class:`harness.envs.nav.settings.NavSettings`.

Coordinates: positions and goals are ``(lon, lat)`` degrees. The core works in continuous
*padded pixel* coordinates ``(y, x)`` of the map raster padded by :attr:`NavCore.pad` pixels
of land (``y`` grows southwards, ``x`` eastwards).
"""

from __future__ import annotations

import collections
import math
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from harness.dynamics import ACTION_DIRECTIONS, ACTION_NAMES
from harness.envs.nav.settings import NavSettings, check_step_pixels
from harness.envs.views import (
    GOAL,
    LAND,
    OBSTACLE,
    WATER,
    disc_pixels_many,
    disc_stamp_flat,
    discrete_action,
    pad_raster,
    real_array,
)
from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap, MapSource
from harness.planning import PathPlanner, Simplifier, view_half_box_deg

__all__ = ["NavCore", "MapData", "map_data", "resolve_map", "resolve_plugin", "GOAL_PAINT",
           "layers", "layers_batch", "rotate_vectors", "rotation_table", "ACTION_TOL"]

#: continuous actions this little outside [-1, 1] (float rounding) are clipped, not refused
ACTION_TOL = 1.000001


# -- per-map data shared by every env on the same GeoMap -------------------------------
@dataclass(eq=False)
class MapData:  # must not reference the GeoMap (it is the weak key)
    """A map's padded rasters, shared by every environment on that map and padding."""

    pad: int
    base: np.ndarray  # uint8 padded raster, WATER / LAND
    land: np.ndarray  # bool padded, True on land and outside the map
    dland: np.ndarray  # float64 padded distance to the nearest land pixel, degrees
    water_flat: np.ndarray  # flat indices (into geomap.land) of water pixels


_MAP_DATA: weakref.WeakKeyDictionary[GeoMap, dict[int, MapData]] = weakref.WeakKeyDictionary()
#: prepared planners by (map, planner name + parameters); a few, most recent last
_PLANNERS: collections.OrderedDict[tuple[int, str], tuple[GeoMap, PathPlanner]] = collections.OrderedDict()
_PLANNER_CACHE_SIZE = 8
_NAMED_MAPS: dict[str, GeoMap] = {}


def map_data(geomap: GeoMap, pad: int) -> MapData:
    """The padded rasters of ``geomap`` (cached per map and padding)."""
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
        data = per_map[pad] = MapData(pad, base, land, dland, water_flat)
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


def resolve_plugin(kind: str, obj: Any, params: dict[str, Any] | None, base: type) -> Any:
    """A plugin object of ``kind`` (``"planner"``, ``"simplifier"``) from a plugin name and
    its parameters, or ``obj`` itself when it already is a ``base``."""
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


def _prepared_planner(geomap: GeoMap, planner: str | PathPlanner, planner_params: dict[str, Any] | None,
                      planner_obj: PathPlanner) -> PathPlanner:
    if isinstance(planner, str):  # prepared planners are shared by envs on the same map
        pkey = (id(geomap), _key(planner, planner_params or {}))
        hit = _PLANNERS.get(pkey)
        if hit is None or hit[0] is not geomap:
            hit = (geomap, planner_obj.prepare(geomap) or planner_obj)
            _PLANNERS[pkey] = hit
            while len(_PLANNERS) > _PLANNER_CACHE_SIZE:
                _PLANNERS.popitem(last=False)
        _PLANNERS.move_to_end(pkey)
        return hit[1]
    return planner_obj.prepare(geomap) or planner_obj


class NavCore:
    """One map, planner, simplifier and obstacle source as the navigation envs use them.

    Built from checked :class:`NavSettings` (available as :attr:`settings`) and the map,
    planner, simplifier and AIS arguments of ``harness/VesselNav-v0``. Read-only attributes:

    ``geomap``, ``planner`` (prepared), ``planner_name``, ``simplifier``, ``ais`` (an
    :class:`~harness.ais.AISData` or None) and ``ais_positions`` (its positions on water);
    ``resolution``; ``pad`` (pixels of land around the raster: half the view + the largest
    move); ``md`` (:class:`MapData`); ``lon_min``, ``lat_max``, ``inv_res`` (the pixel
    transform); ``r_goal_contact``, ``r_obs_contact`` (contact radii, px), ``r_goal_draw``,
    ``r_obs_draw`` (drawn radii, px); ``goal_box_deg`` (half side of the intermediate-goal
    box, degrees); ``near_k``, ``near_offsets`` (the "near an obstacle" square around each
    obstacle pixel, as flat offsets); ``observation_space``, ``action_space``,
    ``action_directions`` and ``deltas`` (the discrete moves in degrees, empty for
    continuous actions).
    """

    def __init__(self, settings: NavSettings, *, map: str | GeoMap | MapSource = "halifax",
                 map_params: dict[str, Any] | None = None, planner: str | PathPlanner = "floyd",
                 planner_params: dict[str, Any] | None = None,
                 simplifier: str | Simplifier = "rdp",
                 simplifier_params: dict[str, Any] | None = None, ais: Any = None):
        self.settings = s = settings
        self.half, self.view_size = s.half, s.view_size
        # -- map, planner, simplifier ----------------------------------------------------
        self.geomap = resolve_map(map, map_params)
        self.planner_name = planner if isinstance(planner, str) else getattr(planner, "name", "")
        planner_obj = resolve_plugin("planner", planner, planner_params, PathPlanner)
        self.simplifier = resolve_plugin("simplifier", simplifier, simplifier_params, Simplifier)
        self.planner = _prepared_planner(self.geomap, planner, planner_params, planner_obj)

        res = self.resolution = self.geomap.resolution
        check_step_pixels(s.velocity, res, self.geomap.name)  # the raster is padded by a step
        step_px = s.velocity / res * math.sqrt(2.0)
        self.pad = s.half + 2 + math.ceil(step_px)
        self.md = map_data(self.geomap, self.pad)
        self.lon_min, self.lat_max = self.geomap.bbox[0], self.geomap.bbox[3]
        self.map_w = self.geomap.width
        self.inv_res = 1.0 / res
        # radii in pixels
        self.r_goal_contact = (s.agent_radius + s.goal_radius) / res
        self.r_obs_contact = (s.agent_radius + s.obstacle_radius) / res
        self.r_goal_draw = max(s.goal_radius * s.goal_draw_scale / res, 1e-9)
        self.r_obs_draw = max(s.obstacle_radius / res, 1e-9)
        self.goal_box_deg = view_half_box_deg(res, s.goal_box)
        # the "near an obstacle" square: (2k+1)^2 pixels around each obstacle's pixel. A move
        # that comes closer than the contact radius R to an obstacle passes through a pixel
        # at most ceil(R) rows / columns from the obstacle's; the step's fast path looks at
        # the move's pixel box grown by 1, so k = ceil(R) - 1 suffices (+1 for safety)
        self.near_k = k = math.ceil(self.r_obs_contact)
        wp = self.md.base.shape[1]
        self.near_offsets = ((np.arange(-k, k + 1) * wp)[:, None] + np.arange(-k, k + 1)).ravel()

        # -- obstacle source -------------------------------------------------------------
        self.ais = None
        self.ais_positions = np.zeros((0, 2))
        if ais is not None:
            from harness.ais.readers import load_ais

            self.ais = load_ais(ais)
            pos = self.ais.positions
            self.ais_positions = pos[~self.geomap.is_land(pos[:, 0], pos[:, 1])]
            if s.n_obstacles and not len(self.ais_positions):
                raise ConfigError(f"none of the {len(pos)} AIS positions of {self.ais.source} lies "
                                  f"on water inside map {self.geomap.name!r} {self.geomap.bbox}")

        # -- spaces ----------------------------------------------------------------------
        n_ch = 1 if s.view_channels == "single" else 3
        self.observation_space = spaces.Box(0, 255, (n_ch, s.view_size, s.view_size), np.uint8)
        if s.action_type == "discrete":
            self.action_space: spaces.Space = spaces.Discrete(len(ACTION_DIRECTIONS))
            self.action_directions: np.ndarray | None = ACTION_DIRECTIONS.copy()
            self.deltas = [(float(e) * s.velocity, float(n) * s.velocity)
                           for e, n in ACTION_DIRECTIONS]
            self._rot_table: np.ndarray | None = rotation_table(ACTION_DIRECTIONS)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
            self.action_directions = None
            self.deltas = []
            self._rot_table = None

    # -- coordinates ------------------------------------------------------------------
    def to_px(self, lon: Any, lat: Any) -> tuple[Any, Any]:
        """Continuous padded-pixel ``(y, x)`` of lon/lat (scalars or arrays)."""
        return ((self.lat_max - lat) * self.inv_res + self.pad,
                (lon - self.lon_min) * self.inv_res + self.pad)

    def check_in_raster(self, lonlat: tuple[float, float], what: str) -> tuple[float, float]:
        """The padded pixel of ``lonlat``; ValueError when a view there would leave the raster."""
        y, x = self.to_px(*lonlat)
        h, w = self.md.base.shape
        m = self.half + 1
        if not (m <= y < h - m and m <= x < w - m):
            raise ValueError(f"{what} {lonlat} is too far outside map {self.geomap.name!r}")
        return y, x

    def check_point(self, what: str, p: Any) -> tuple[float, float]:
        """``p`` as a finite ``(lon, lat)`` on water; :class:`ConfigError` otherwise."""
        try:
            lon, lat = (float(v) for v in p)
        except (TypeError, ValueError):
            raise ConfigError(f"{what} must be a (lon, lat) pair, got {p!r}") from None
        if not (math.isfinite(lon) and math.isfinite(lat)):
            raise ConfigError(f"{what} must be finite, got {p!r}")
        if bool(self.geomap.is_land(lon, lat)):
            raise ConfigError(f"{what} {p!r} is on land or outside map {self.geomap.name!r}")
        return lon, lat

    def water_points(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform on the map's water, ``(n, 2)`` lon/lat."""
        flat = self.md.water_flat
        u = rng.random((n, 3))
        r, c = np.divmod(flat[(u[:, 0] * len(flat)).astype(np.intp)], self.map_w)
        return np.column_stack([self.lon_min + (c + u[:, 2]) * self.resolution,
                                self.lat_max - (r + u[:, 1]) * self.resolution])

    def on_water(self, pts: np.ndarray) -> np.ndarray:
        """Whether each ``(..., 2)`` lon/lat point lies on the map's water."""
        rows = np.floor((self.lat_max - pts[..., 1]) * self.inv_res).astype(np.intp)
        cols = np.floor((pts[..., 0] - self.lon_min) * self.inv_res).astype(np.intp)
        h, w = self.geomap.shape
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        ok = np.zeros(rows.shape, bool)
        ok[inside] = ~self.geomap.land[rows[inside], cols[inside]]
        return ok

    def clearances(self) -> tuple[float, float]:
        """Obstacle centres stay this far from the origin (the vessel's first move cannot
        touch them) and from the destination (its circle stays free)."""
        s = self.settings
        return (s.agent_radius + s.obstacle_radius + 2 * self.resolution,
                s.goal_radius + s.obstacle_radius)

    # -- actions ------------------------------------------------------------------------
    def rotate_action(self, action: Any, k: int) -> Any:
        """The action that matches ``action`` on the map turned by ``k`` quarter turns
        counter-clockwise (see :meth:`VesselNavEnv.rotate_action`)."""
        k = int(k) % 4
        if self._rot_table is not None:
            out = self._rot_table[k][np.asarray(action, dtype=np.int64)]
            return int(out) if np.ndim(out) == 0 else out
        return rotate_vectors(action, k)

    def action_delta(self, action: Any) -> tuple[float, float]:
        """``(dlon, dlat)`` of one action; ValueError for an invalid one."""
        if self.deltas:
            return self.deltas[discrete_action(action, ACTION_NAMES)]
        try:
            arr = real_array(action)
        except ValueError:
            raise ValueError(f"invalid action {action!r}: expected 2 real numbers (v_east, "
                             "v_north) in [-1, 1]") from None
        if arr.shape != (2,):
            raise ValueError(f"invalid action of shape {arr.shape}: expected (2,) = "
                             "(v_east, v_north) in [-1, 1]")
        e, n = float(arr[0]), float(arr[1])
        if not (-ACTION_TOL <= e <= ACTION_TOL and -ACTION_TOL <= n <= ACTION_TOL):
            raise ValueError(f"invalid action {arr.tolist()}: each component must be a finite "
                             "number in [-1, 1]")  # NaN fails the comparison too
        v = self.settings.velocity
        return min(max(e, -1.0), 1.0) * v, min(max(n, -1.0), 1.0) * v

    # -- drawing ------------------------------------------------------------------------
    def obstacle_pixels(self, obstacles: np.ndarray) -> tuple[Any, ...]:
        """``(drawn, near, oy, ox)``: drawn pixels (flat padded, water only), "near" squares
        and pixel centres of the ``(K, 2)`` lon/lat obstacles (those too far outside the
        raster to matter are left out)."""
        h, w = self.md.base.shape
        oy, ox = self.to_px(obstacles[:, 0], obstacles[:, 1])
        m = max(self.near_k, math.ceil(self.r_obs_draw)) + 1
        ok = (oy >= m) & (oy < h - m) & (ox >= m) & (ox < w - m)  # others cannot matter
        oy, ox = oy[ok], ox[ok]
        r, c, _ = disc_pixels_many(oy, ox, self.r_obs_draw)
        drawn = r * w + c
        drawn = drawn[self.md.base.reshape(-1)[drawn] == WATER]
        near = (self.near_offsets[None, :]
                + (oy.astype(np.intp) * w + ox.astype(np.intp))[:, None]).ravel()
        return drawn, near, oy, ox

    def goal_stamp(self, goal: tuple[float, float]) -> np.ndarray:
        """Flat padded indices of the goal disc (only its water pixels are painted)."""
        gy, gx = self.to_px(*goal)
        h, w = self.md.base.shape
        k = self.r_goal_draw + 2
        if not (k <= gy < h - k and k <= gx < w - k):
            return np.zeros(0, np.intp)
        return disc_stamp_flat(gy, gx, self.r_goal_draw, w)

    def goal_in_view(self, position: tuple[float, float], goal: tuple[float, float]) -> bool:
        """Whether ``goal``'s pixel lies inside the view centred on ``position``."""
        y, x = self.to_px(float(position[0]), float(position[1]))
        gy, gx = self.to_px(float(goal[0]), float(goal[1]))
        return (abs(math.floor(gy) - math.floor(y)) <= self.half
                and abs(math.floor(gx) - math.floor(x)) <= self.half)


#: what a goal pixel becomes over each raster value: water -> goal, the rest unchanged
GOAL_PAINT = np.arange(256, dtype=np.uint8)
GOAL_PAINT[WATER] = GOAL


def layers(view: np.ndarray) -> np.ndarray:
    """A single-channel view as three 0/255 channels: land, obstacles, goal."""
    out = np.empty((3,) + view.shape, dtype=np.uint8)
    np.multiply(view == LAND, 255, out=out[0], casting="unsafe")
    np.multiply(view == OBSTACLE, 255, out=out[1], casting="unsafe")
    np.multiply(view == GOAL, 255, out=out[2], casting="unsafe")
    return out


def layers_batch(views: np.ndarray) -> np.ndarray:
    """:func:`layers` of a ``(N, H, W)`` batch of views, ``(N, 3, H, W)``."""
    out = np.empty((views.shape[0], 3) + views.shape[1:], np.uint8)
    np.multiply(views == LAND, 255, out=out[:, 0], casting="unsafe")
    np.multiply(views == OBSTACLE, 255, out=out[:, 1], casting="unsafe")
    np.multiply(views == GOAL, 255, out=out[:, 2], casting="unsafe")
    return out


def rotation_table(dirs: np.ndarray) -> np.ndarray:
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
