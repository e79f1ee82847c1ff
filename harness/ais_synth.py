"""SYNTHETIC AIS traffic for maps without AIS: vessels sailing planner paths between random
water points (:func:`synthetic_traffic`; never real vessels, MMSIs from 900000001)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.ais_data import (
    MAX_RESAMPLED_POINTS,
    SYNTHETIC_EPOCH,
    SYNTHETIC_MMSI,
    AISData,
    LoadReport,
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


def synthetic_traffic(geomap: Any, vessels: int = 50, duration: float = 3600.0, *, seed: int = 0,
                      speed_kn: tuple[float, float] = (5.0, 15.0), report_interval: float = 10.0,
                      planner: Any = "floyd", planner_params: dict[str, Any] | None = None,
                      max_tries: int = 200) -> AISData:
    """SYNTHETIC traffic: ``vessels`` vessels that sail planner paths between random water
    points of ``geomap`` for ``duration`` seconds, reporting every ``report_interval`` s.

    Each vessel starts at a random water point; per leg it draws a destination on water
    that the planner connects and a speed uniform in ``speed_kn`` knots, sails the path at
    that speed (distances in nautical miles, see the module docstring) and starts the next
    leg where it arrived. ``sog`` is the leg's speed, ``cog`` the course (degrees clockwise
    from north). MMSIs are ``900000001, ...``; the clock starts at 2020-01-01T00:00:00Z.
    ``planner`` is a planner plugin name or a prepared :class:`~harness.planning.PathPlanner`.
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
    lo, hi = (float(v) for v in speed_kn)
    if not 0 < lo <= hi:
        raise ConfigError(f"speed_kn must be (min, max) knots with 0 < min <= max, got {speed_kn!r}")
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
    for v in range(vessels):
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
    name = f"synthetic:{geomap.name or 'map'}:{vessels}x{duration:g}s:seed{seed}"
    report = LoadReport(source=name, format="synthetic", rows=len(a), kept=len(a),
                        vessels=len(cols), time_span=(float(a[:, 1].min()), float(a[:, 1].max())),
                        notes=["SYNTHETIC traffic (planner paths between random water points)"])
    return AISData(mmsi=a[:, 0].astype(np.int64), time=a[:, 1], lon=a[:, 2], lat=a[:, 3],
                   sog=a[:, 4], cog=a[:, 5], source=name, dropped=0,
                   meta={"synthetic": True, "format": "synthetic"}, report=report)
