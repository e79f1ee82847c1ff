"""RGB frames of the environments (``render_mode="rgb_array"``).

Rendering depends on the view constants (:mod:`harness.envs.views`) and on the environments'
*public* attributes only (geomap, plan, position, goal, local_view, ...): no env module is
imported here, so the env modules import this one without a cycle. The README's figures are
written by ``harness figures`` (:mod:`harness.cli.figures`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.envs.views import GOAL, GRID_AGENT, GRID_TARGET, GRID_WALL, LAND, OBSTACLE, WATER

# colours (RGB)
C_WATER = (166, 206, 227)
C_LAND = (222, 203, 164)
C_OBSTACLE = (240, 190, 0)
C_GOAL = (20, 160, 40)
C_VESSEL = (215, 25, 28)
C_PATH = (31, 70, 180)
C_DEST = (120, 40, 160)
C_TRACK = (160, 20, 20)
C_BOX = (60, 60, 60)
C_MOVING = (227, 119, 194)  # VesselNav's moving traffic on the map panels
C_BG = (250, 250, 250)

_VIEW_COLOURS = {WATER: C_WATER, LAND: C_LAND, OBSTACLE: C_OBSTACLE, GOAL: C_GOAL}


def view_to_rgb(view: np.ndarray) -> np.ndarray:
    """A single-channel ``(1, n, n)`` or ``(n, n)`` view (or a 3-layer view) as RGB."""
    v = np.asarray(view)
    if v.ndim == 3 and v.shape[0] == 3:  # layers: land, obstacle, goal
        single = np.full(v.shape[1:], WATER, np.uint8)
        single[v[0] > 0] = LAND
        single[v[1] > 0] = OBSTACLE
        single[v[2] > 0] = GOAL
        v = single
    elif v.ndim == 3:
        v = v[0]
    out = np.zeros(v.shape + (3,), np.uint8)
    for value, colour in _VIEW_COLOURS.items():
        out[v == value] = colour
    return out


def map_background(geomap: Any, region: tuple[int, int, int, int], height: int
                   ) -> tuple[np.ndarray, float]:
    """Land and water of map rows ``r0:r1``, columns ``c0:c1`` scaled to ``height`` px (RGB),
    and the scale (panel px per map px)."""
    import cv2

    r0, r1, c0, c1 = region
    land = geomap.land[r0:r1, c0:c1]
    base = np.where(land[..., None], np.array(C_LAND, np.uint8), np.array(C_WATER, np.uint8))
    scale = height / land.shape[0]
    width = max(1, round(land.shape[1] * scale))
    interp = cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA
    return np.ascontiguousarray(cv2.resize(base, (width, height), interpolation=interp)), scale


def _map_panel(env: Any, region: tuple[int, int, int, int], height: int) -> np.ndarray:
    """The map rows ``r0:r1``, columns ``c0:c1`` scaled to ``height`` px, with the plan drawn."""
    import cv2

    gm = env.geomap
    r0, r1, c0, c1 = region
    img, scale = map_background(gm, region, height)

    def px(lon: Any, lat: Any) -> np.ndarray:
        r, c = gm.lonlat_to_pixel(lon, lat)
        return np.stack([(np.asarray(c) - c0) * scale, (np.asarray(r) - r0) * scale], axis=-1)

    def pt(p: np.ndarray) -> tuple[int, int]:
        return int(round(float(p[0]))), int(round(float(p[1])))

    def rad(deg: float, minimum: int) -> int:
        return max(minimum, int(round(deg / gm.resolution * scale)))

    plan = env.plan
    if plan is None:
        return img
    thick = 2 if scale >= 2 else 1
    path = px(plan.path[:, 0], plan.path[:, 1]).astype(np.int32)
    if len(path) >= 2:
        cv2.polylines(img, [path.reshape(-1, 1, 2)], False, C_PATH, thick, cv2.LINE_AA)
    for p in px(plan.waypoints[:, 0], plan.waypoints[:, 1]):
        cv2.circle(img, pt(p), 2 + thick, C_PATH, -1, cv2.LINE_AA)
    for p in px(plan.obstacles[:, 0], plan.obstacles[:, 1]):
        cv2.circle(img, pt(p), rad(env.obstacle_radius, 3), C_OBSTACLE, -1, cv2.LINE_AA)
    moving = env.traffic_positions() if callable(getattr(env, "traffic_positions", None)) else []
    for p in (px(moving[:, 0], moving[:, 1]) if len(moving) else []):
        cv2.circle(img, pt(p), rad(env.obstacle_radius, 3), C_MOVING, -1, cv2.LINE_AA)
    cv2.circle(img, pt(px(*plan.destination)), rad(env.goal_radius, 4), C_DEST, thick, cv2.LINE_AA)
    track = env.trajectory
    if len(track) >= 2:
        t = np.asarray(track)
        cv2.polylines(img, [px(t[:, 0], t[:, 1]).astype(np.int32).reshape(-1, 1, 2)], False,
                      C_TRACK, thick, cv2.LINE_AA)
    cv2.circle(img, pt(px(*env.goal)), rad(env.goal_radius * env.goal_draw_scale, 3), C_GOAL, -1,
               cv2.LINE_AA)
    h = (env.half + 0.5) * gm.resolution
    lon, lat = env.position
    cv2.rectangle(img, pt(px(lon - h, lat + h)), pt(px(lon + h, lat - h)), C_BOX, 1, cv2.LINE_AA)
    cv2.circle(img, pt(px(*env.position)), max(4, rad(env.agent_radius, 4)), C_VESSEL, -1,
               cv2.LINE_AA)
    return img


def _plan_region(env: Any, margin: int = 40) -> tuple[int, int, int, int]:
    gm = env.geomap
    assert env.plan is not None
    pts = np.vstack([env.plan.path, [env.position], [env.plan.destination]])
    r, c = gm.lonlat_to_index(pts[:, 0], pts[:, 1])
    half = max(int(r.max() - r.min()), int(c.max() - c.min())) // 2 + margin
    rc, cc = int(r.min() + r.max()) // 2, int(c.min() + c.max()) // 2
    r0, c0 = max(rc - half, 0), max(cc - half, 0)
    return r0, min(r0 + 2 * half, gm.height), c0, min(c0 + 2 * half, gm.width)


def render_vessel_frame(env: Any, height: int = 480) -> np.ndarray:
    """Three panels: the global map (vessel, obstacles, planned path, goal, destination,
    track and view box), the same zoomed on the plan, and the local view."""
    import cv2

    gm = env.geomap
    panels = [_map_panel(env, (0, gm.height, 0, gm.width), height)]
    titles = [f"{gm.name or 'map'}  plan {env.plan.plan_id if env.plan else '-'}"]
    if env.plan is not None:
        panels.append(_map_panel(env, _plan_region(env), height))
        titles.append("plan")
        view = env.local_view(env.position, env.goal)
        view = view[:3 if getattr(env, "view_channels", "single") == "layers" else 1]  # frame 0
    else:
        view = np.full((1, env.view_size, env.view_size), LAND, np.uint8)
    v = view_to_rgb(view)
    v[env.half, env.half] = C_VESSEL
    panels.append(cv2.resize(v, (height, height), interpolation=cv2.INTER_NEAREST))
    titles.append("local view (observation)")
    return compose_panels(panels, titles)


def compose_panels(panels: list[np.ndarray], titles: list[str], gap: int = 10) -> np.ndarray:
    """Panels of one height side by side, ``gap`` px apart, each titled in a bar above."""
    import cv2

    height = panels[0].shape[0]
    spacer = np.full((height, gap, 3), C_BG, np.uint8)
    parts: list[np.ndarray] = []
    xs: list[int] = []
    x = 0
    for i, p in enumerate(panels):
        if i:
            parts.append(spacer)
            x += gap
        xs.append(x)
        parts.append(p)
        x += p.shape[1]
    frame = np.concatenate(parts, axis=1)
    bar = np.full((26, frame.shape[1], 3), C_BG, np.uint8)
    for x0, title in zip(xs, titles):
        cv2.putText(bar, title, (x0 + 4, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (30, 30, 30), 1,
                    cv2.LINE_AA)
    return np.ascontiguousarray(np.concatenate([bar, frame], axis=0))


def render_grid_frame(env: Any, cell: int = 20) -> np.ndarray:
    """The grid world: free (water colour), walls (land colour), agent red, target green."""
    obs = env.local_view(env.position, env.goal)[0]
    out = np.zeros(obs.shape + (3,), np.uint8)
    out[...] = C_WATER
    out[obs == GRID_WALL] = C_LAND
    out[obs == GRID_TARGET] = C_GOAL
    out[obs == GRID_AGENT] = C_VESSEL
    return np.ascontiguousarray(np.repeat(np.repeat(out, cell, axis=0), cell, axis=1))


C_TRAFFIC = (240, 190, 0)
C_TRAFFIC_TAIL = (200, 150, 0)
_EGO_COLOURS = [(215, 25, 28), (44, 123, 182), (0, 150, 80), (150, 60, 170), (230, 110, 0),
                (120, 70, 40)]


def _multi_panel(env: Any, region: tuple[int, int, int, int], height: int,
                 tail: int) -> np.ndarray:
    """Map rows ``r0:r1``, columns ``c0:c1`` scaled to ``height`` px with every vessel."""
    import cv2

    gm = env.geomap
    r0, r1, c0, c1 = region
    img, scale = map_background(gm, region, height)
    big = scale >= 1.5

    def px(p: np.ndarray) -> np.ndarray:
        r, c = gm.lonlat_to_pixel(p[..., 0], p[..., 1])
        return np.stack([(c - c0) * scale, (r - r0) * scale], axis=-1)

    def pt(p: np.ndarray) -> tuple[int, int]:
        return int(round(float(p[0]))), int(round(float(p[1])))

    def rad(deg: float, minimum: int) -> int:
        return max(minimum, int(round(deg / gm.resolution * scale)))

    positions = env.positions
    tr = env.traffic
    s = env.record_step
    if tr is not None and len(env.scripted_traffic):
        for i in tr.present(s, env.scripted_traffic):
            o, st = int(tr.offset[i]), int(tr.start[i])
            seg = tr.lonlat[o + max(st, s - tail) - st:o + s - st + 1]
            if len(seg) >= 2:
                cv2.polylines(img, [px(seg).astype(np.int32).reshape(-1, 1, 2)], False,
                              C_TRAFFIC_TAIL, 1, cv2.LINE_AA)
            r = rad(env.obstacle_radius, 4)
            cv2.circle(img, pt(px(seg[-1])), r, C_TRAFFIC, -1, cv2.LINE_AA)
            cv2.circle(img, pt(px(seg[-1])), r, (90, 70, 0), 1, cv2.LINE_AA)
    for sx, sy in zip(*gm.lonlat_to_pixel(env.static_obstacles[:, 0], env.static_obstacles[:, 1])):
        cv2.circle(img, (int((sy - c0) * scale), int((sx - r0) * scale)),
                   rad(env.obstacle_radius, 3), C_TRAFFIC, -1, cv2.LINE_AA)
    for v in env.vessels.values():
        col = _EGO_COLOURS[v.index % len(_EGO_COLOURS)]
        path = px(v.plan.path).astype(np.int32)
        if len(path) >= 2:
            cv2.polylines(img, [path.reshape(-1, 1, 2)], False, col, 1, cv2.LINE_AA)
        cv2.circle(img, pt(px(np.asarray(v.plan.destination))), rad(env.goal_radius, 5), C_DEST,
                   2, cv2.LINE_AA)
        if v.trajectory and len(v.trajectory) >= 2:
            t = px(np.asarray(v.trajectory)).astype(np.int32)
            cv2.polylines(img, [t.reshape(-1, 1, 2)], False, col, 2, cv2.LINE_AA)
        if v.alive:
            cv2.circle(img, pt(px(np.asarray(v.goal))),
                       rad(env.goal_radius * env.goal_draw_scale, 3), C_GOAL, -1, cv2.LINE_AA)
        p = pt(px(positions[v.index]))
        cv2.circle(img, p, rad(env.agent_radius, 6 if v.alive else 4), col,
                   -1 if v.alive else 2, cv2.LINE_AA)
        if big and v.alive:
            h = (env.half + 0.5) * gm.resolution
            lon, lat = positions[v.index]
            cv2.rectangle(img, pt(px(np.array([lon - h, lat + h]))),
                          pt(px(np.array([lon + h, lat - h]))), col, 1, cv2.LINE_AA)
        cv2.putText(img, v.name, (p[0] + 7, p[1] - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.4, col, 1,
                    cv2.LINE_AA)
    return img


def render_multi_frame(env: Any, height: int = 520, tail: int = 15,
                       views: int = 4) -> np.ndarray:
    """Three panels: the whole map (traffic yellow with a tail of its last ``tail`` steps,
    every controlled vessel in its colour with its planned path, goal and destination), the
    same zoomed on the live agents (with their view boxes), and the local views (the
    observations) of up to ``views`` agents."""
    import cv2

    gm = env.geomap
    positions = env.positions
    panels = [_multi_panel(env, (0, gm.height, 0, gm.width), height, tail)]
    titles = [f"{gm.name or 'map'}  t={env.time} ({env.time * env.time_step:g} s)  "
              f"{len(env.vessel_positions())} vessels"
              + ("  [SYNTHETIC traffic]" if env.traffic is not None and env.traffic.synthetic
                 else "")]
    shown = [v for v in env.vessels.values() if v.alive][:views] or list(env.vessels.values())[:views]
    if shown:
        pts = np.array([positions[v.index] for v in shown])
        r, c = gm.lonlat_to_index(pts[:, 0], pts[:, 1])
        half = max(int(r.max() - r.min()), int(c.max() - c.min())) // 2 + env.half + 10
        rc, cc = int(r.min() + r.max()) // 2, int(c.min() + c.max()) // 2
        r0, c0 = max(rc - half, 0), max(cc - half, 0)
        region = (r0, min(r0 + 2 * half, gm.height), c0, min(c0 + 2 * half, gm.width))
        panels.append(_multi_panel(env, region, height, tail))
        titles.append("agents (view boxes)")
        side = height // 2 if len(shown) > 1 else height
        tiles = []
        for v in shown:
            obs = env.agent_env(v.name).local_view(tuple(positions[v.index]), v.goal)
            rgb = view_to_rgb(obs)
            rgb[env.half, env.half] = _EGO_COLOURS[v.index % len(_EGO_COLOURS)]
            tile = np.ascontiguousarray(cv2.resize(rgb, (side, side),
                                                   interpolation=cv2.INTER_NEAREST))
            cv2.rectangle(tile, (0, 0), (side - 1, side - 1),
                          _EGO_COLOURS[v.index % len(_EGO_COLOURS)], 2)
            cv2.putText(tile, v.name, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (20, 20, 20), 1,
                        cv2.LINE_AA)
            tiles.append(tile)
        if len(tiles) == 1:
            grid = tiles[0]
        else:
            while len(tiles) < 4:
                tiles.append(np.full_like(tiles[0], 250))
            gap_v = np.full((side, 4, 3), 250, np.uint8)
            top = np.concatenate([tiles[0], gap_v, tiles[1]], axis=1)
            bottom = np.concatenate([tiles[2], gap_v, tiles[3]], axis=1)
            grid = np.concatenate([top, np.full((height - 2 * side, top.shape[1], 3), 250,
                                                np.uint8), bottom], axis=0)
        panels.append(grid)
        titles.append("local views (observations)")
    return compose_panels(panels, titles)
