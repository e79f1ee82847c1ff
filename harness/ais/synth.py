"""SYNTHETIC AIS traffic for maps without AIS: vessels sailing planner paths between random
water points (:func:`synthetic_traffic`; never real vessels, MMSIs from 900000001)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.ais.data import (
    MAX_RESAMPLED_POINTS,
    SYNTHETIC_EPOCH,
    SYNTHETIC_MMSI,
    AISData,
    LoadReport,
    check_speed_range,
    distance_nm,
)
from harness.errors import ConfigError


def _polyline_at(path: np.ndarray, cum_nm: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and segment indices at distances ``s`` (nm) along a polyline."""
    seg = np.clip(np.searchsorted(cum_nm, s, side="right") - 1, 0, len(path) - 2)
    span = cum_nm[seg + 1] - cum_nm[seg]
    f = np.where(span > 0, (s - cum_nm[seg]) / np.where(span > 0, span, 1.0), 0.0)
    f = np.clip(f, 0.0, 1.0)[:, None]
    return path[seg] + f * (path[seg + 1] - path[seg]), seg


#: synthetic traffic patterns (:func:`synthetic_traffic`)
PATTERNS = ("random", "lanes", "head-on", "crossing")


def synthetic_traffic(geomap: Any, vessels: int = 50, duration: float = 3600.0, *, seed: int = 0,
                      speed_kn: tuple[float, float] = (5.0, 15.0), report_interval: float = 10.0,
                      planner: Any = "floyd", planner_params: dict[str, Any] | None = None,
                      max_tries: int = 200, pattern: str = "random", lanes: int = 3) -> AISData:
    """SYNTHETIC traffic: ``vessels`` vessels that sail planner paths of ``geomap`` for
    ``duration`` seconds, reporting every ``report_interval`` s.

    ``pattern="random"``: each vessel starts at a random water point; per leg it draws a
    destination on water that the planner connects and a speed uniform in ``speed_kn``
    knots, sails the path at that speed (distances in nautical miles, see the module
    docstring) and starts the next leg where it arrived. The other patterns are *flows* on
    fixed lanes (planner paths between two water points at least a third of the map's
    diagonal apart), each vessel on one lane in one direction, starting at a random point
    along it, turning back at each end (so a lane carries two-way traffic), at one speed:
    ``"lanes"`` — ``lanes`` lanes between random points (vessels assigned in turn);
    ``"head-on"`` — one lane through the middle of the map's water, half the vessels each
    way (head-on and overtaking encounters); ``"crossing"`` — two lanes through one water
    point near the middle, at right angles as far as the water allows (crossing encounters).
    ``sog`` is the leg's speed, ``cog`` the course (degrees clockwise from north). MMSIs are
    ``900000001, ...``; the clock starts at 2020-01-01T00:00:00Z. ``planner`` is a planner
    plugin name or a prepared :class:`~harness.planning.PathPlanner`. ``meta["lanes"]``: the
    flows' lanes (lon/lat polylines; vessel ``v`` sails lane ``v % len(lanes)``).
    """
    from harness.planning import PathPlanner

    vessels = int(vessels)
    if vessels < 1:
        raise ConfigError(f"synthetic traffic needs at least one vessel, got {vessels}")
    if not (duration > 0 and report_interval > 0 and math.isfinite(duration)
            and math.isfinite(report_interval)):
        raise ConfigError(f"duration and report_interval must be finite numbers > 0 seconds, got "
                          f"{duration!r} and {report_interval!r}")
    reports = vessels * (duration / report_interval + 1)
    if reports > MAX_RESAMPLED_POINTS:
        raise ConfigError(f"{vessels} vessels for {duration:g} s, reporting every "
                          f"{report_interval:g} s, make {reports:,.0f} reports (limit "
                          f"{MAX_RESAMPLED_POINTS:,}); shorten the duration or report less often")
    if pattern not in PATTERNS:
        raise ConfigError(f"traffic pattern must be one of {', '.join(map(repr, PATTERNS))}, "
                          f"got {pattern!r}")
    lo, hi = check_speed_range("speed_kn", speed_kn)  # a leg per report at most: no hang
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(planner, PathPlanner):
        plan = planner
    else:
        from harness.registry import get_registry

        plan = get_registry().create("planner", planner, **(planner_params or {}))
        plan = plan.prepare(geomap) or plan
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(0x5A15,)))
    water = np.flatnonzero(~geomap.land)
    if not water.size:
        raise ConfigError(f"map {geomap.name!r} has no water for synthetic traffic")
    lon_min, _, _, lat_max = geomap.bbox
    res, w = geomap.resolution, geomap.width

    def water_point() -> np.ndarray:
        r, c = divmod(int(water[rng.integers(water.size)]), w)
        u = rng.random(2)
        return np.array([lon_min + (c + u[0]) * res, lat_max - (r + u[1]) * res])

    times = np.arange(0.0, float(duration) + 1e-9, float(report_interval))
    cols: list[np.ndarray] = []
    flows: list[np.ndarray] = []
    if pattern != "random":
        flows = _lanes(geomap, plan, rng, water_point, pattern, int(lanes))
        for v in range(vessels):
            path = flows[v % len(flows)]
            # head-on: every other vessel the other way; otherwise a random direction
            reverse = (v // len(flows)) % 2 == 1 if pattern == "head-on" else rng.random() < 0.5
            path = path[::-1] if reverse else path
            cols.append(_lane_vessel(path, times, float(rng.uniform(lo, hi)), rng,
                                     SYNTHETIC_MMSI + v))
    for v in range(vessels if pattern == "random" else 0):
        pos = water_point()
        t_leg, out_pos, out_sog, out_cog, filled = 0.0, [], [], [], 0
        tries = 0
        while filled < len(times) and tries < max_tries:
            dest = water_point()
            res_plan = plan.plan((float(pos[0]), float(pos[1])), (float(dest[0]), float(dest[1])))
            path = np.asarray(res_plan.path, dtype=float).reshape(-1, 2)
            if not res_plan.reachable or len(path) < 2:
                tries += 1
                if tries % 20 == 0:  # stuck in a tiny basin: start somewhere else
                    pos = water_point()
                continue
            tries = 0
            seg_nm = distance_nm(path[:-1, 0], path[:-1, 1], path[1:, 0], path[1:, 1])
            cum = np.concatenate([[0.0], np.cumsum(seg_nm)])
            if cum[-1] <= 0:
                continue
            speed = float(rng.uniform(lo, hi))
            t_end = t_leg + cum[-1] / speed * 3600.0
            sel = times[filled:]
            sel = sel[sel < t_end] if t_end < times[-1] else sel
            if sel.size:
                p, seg = _polyline_at(path, cum, (sel - t_leg) * speed / 3600.0)
                d = path[seg + 1] - path[seg]
                course = np.degrees(np.arctan2(d[:, 0] * np.cos(np.radians(p[:, 1])), d[:, 1])) % 360
                out_pos.append(p)
                out_sog.append(np.full(sel.size, speed))
                out_cog.append(course)
                filled += sel.size
            pos, t_leg = path[-1].copy(), t_end
        if not filled:
            continue
        p = np.concatenate(out_pos)
        n = len(p)
        cols.append(np.column_stack([np.full(n, SYNTHETIC_MMSI + v, dtype=float),
                                     SYNTHETIC_EPOCH + times[:n], p, np.concatenate(out_sog),
                                     np.concatenate(out_cog)]))
    if not cols:
        raise ConfigError(f"no synthetic vessel could sail on map {geomap.name!r}: the planner "
                          "connects no two water points")
    a = np.concatenate(cols)
    kind = "" if pattern == "random" else f":{pattern}"
    name = f"synthetic:{geomap.name or 'map'}:{vessels}x{duration:g}s:seed{seed}{kind}"
    how = ("planner paths between random water points" if pattern == "random"
           else f"{pattern} flows on fixed planner lanes")
    report = LoadReport(source=name, format="synthetic", rows=len(a), kept=len(a),
                        vessels=len(cols), time_span=(float(a[:, 1].min()), float(a[:, 1].max())),
                        notes=[f"SYNTHETIC traffic ({how})"])
    return AISData(mmsi=a[:, 0].astype(np.int64), time=a[:, 1], lon=a[:, 2], lat=a[:, 3],
                   sog=a[:, 4], cog=a[:, 5], source=name, dropped=0,
                   meta={"synthetic": True, "format": "synthetic", "pattern": pattern,
                         "lanes": [f.tolist() for f in flows]}, report=report)


def _lanes(geomap: Any, plan: Any, rng: np.random.Generator, water_point: Any, pattern: str,
           n_lanes: int) -> list[np.ndarray]:
    """The fixed lanes of a flow pattern: planner paths (lon/lat) at least a third of the
    map's diagonal long."""
    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    diag = math.hypot(lon_max - lon_min, lat_max - lat_min)
    min_len = diag / 3.0
    water = np.flatnonzero(~geomap.land)
    rows, cols = np.divmod(water, geomap.width)
    res = geomap.resolution

    def nearest_water(lon: float, lat: float) -> np.ndarray:
        r, c = (lat_max - lat) / res, (lon - lon_min) / res
        k = int(np.argmin((rows - r) ** 2 + (cols - c) ** 2))
        return np.array([lon_min + (cols[k] + 0.5) * res, lat_max - (rows[k] + 0.5) * res])

    def connect(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        if math.hypot(*(b - a)) < min_len:
            return None
        r = plan.plan((float(a[0]), float(a[1])), (float(b[0]), float(b[1])))
        path = np.asarray(r.path, dtype=float).reshape(-1, 2)
        return path if r.reachable and len(path) >= 2 else None

    out: list[np.ndarray] = []
    tries = 0
    if pattern == "lanes":
        while len(out) < max(n_lanes, 1) and tries < 400:
            tries += 1
            path = connect(water_point(), water_point())
            if path is not None:
                out.append(path)
    else:
        # through the water point nearest the map's middle: one lane (head-on) or two at
        # right angles (crossing), each end the water point nearest a point half a diagonal away
        centre = nearest_water(0.5 * (lon_min + lon_max), 0.5 * (lat_min + lat_max))
        while not out and tries < 200:
            tries += 1
            ang = rng.uniform(0, math.pi)
            dirs = [ang] if pattern == "head-on" else [ang, ang + math.pi / 2]
            lanes = []
            for a in dirs:
                u = np.array([math.cos(a), math.sin(a)]) * 0.5 * diag * rng.uniform(0.6, 1.0)
                ends = [nearest_water(*(centre + u)), nearest_water(*(centre - u))]
                path = connect(*ends)
                if path is None:
                    break
                lanes.append(path)
            if len(lanes) == len(dirs):
                out = lanes
    if not out:
        raise ConfigError(f"map {geomap.name!r}: no {pattern} lane at least a third of the map "
                          "long connects two water points; use pattern 'random'")
    return out


def _lane_vessel(path: np.ndarray, times: np.ndarray, speed: float, rng: np.random.Generator,
                 mmsi: int) -> np.ndarray:
    """One vessel sailing ``path`` back and forth at ``speed`` knots from a random point of it:
    rows ``mmsi, time, lon, lat, sog, cog`` at ``times``."""
    seg_nm = distance_nm(path[:-1, 0], path[:-1, 1], path[1:, 0], path[1:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg_nm)])
    length = float(cum[-1])
    s = rng.uniform(0, length) + times * speed / 3600.0  # distance sailed, nm
    k = np.floor(s / length) if length > 0 else np.zeros_like(s)
    along = s - k * length
    back = (k % 2) == 1
    along = np.where(back, length - along, along)
    p, seg = _polyline_at(path, cum, along)
    d = path[seg + 1] - path[seg]
    d = np.where(back[:, None], -d, d)
    course = np.degrees(np.arctan2(d[:, 0] * np.cos(np.radians(p[:, 1])), d[:, 1])) % 360
    n = len(times)
    return np.column_stack([np.full(n, mmsi, dtype=float), SYNTHETIC_EPOCH + times, p,
                            np.full(n, speed), course])
