"""RGB frames of the environments (``render_mode="rgb_array"``) and the README figure.

``python -m harness.envs.render --out results/figures/vesselnav-frame.png`` writes a
VesselNav-v0 frame on Halifax (global map with vessel, obstacles, path and goal, beside
the local view).
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

import numpy as np

from harness.envs.views import GOAL, LAND, OBSTACLE, WATER

if TYPE_CHECKING:  # pragma: no cover
    from harness.envs.grid_world import GridWorldEnv
    from harness.envs.vessel_nav import VesselNavEnv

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


def _map_panel(env: VesselNavEnv, region: tuple[int, int, int, int], height: int) -> np.ndarray:
    """The map rows ``r0:r1``, columns ``c0:c1`` scaled to ``height`` px, with the plan drawn."""
    import cv2

    gm = env.geomap
    r0, r1, c0, c1 = region
    land = gm.land[r0:r1, c0:c1]
    base = np.where(land[..., None], np.array(C_LAND, np.uint8), np.array(C_WATER, np.uint8))
    scale = height / land.shape[0]
    width = max(1, round(land.shape[1] * scale))
    interp = cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA
    img = np.ascontiguousarray(cv2.resize(base, (width, height), interpolation=interp))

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


def _plan_region(env: VesselNavEnv, margin: int = 40) -> tuple[int, int, int, int]:
    gm = env.geomap
    assert env.plan is not None
    pts = np.vstack([env.plan.path, [env.position], [env.plan.destination]])
    r, c = gm.lonlat_to_index(pts[:, 0], pts[:, 1])
    half = max(int(r.max() - r.min()), int(c.max() - c.min())) // 2 + margin
    rc, cc = int(r.min() + r.max()) // 2, int(c.min() + c.max()) // 2
    r0, c0 = max(rc - half, 0), max(cc - half, 0)
    return r0, min(r0 + 2 * half, gm.height), c0, min(c0 + 2 * half, gm.width)


def render_vessel_frame(env: VesselNavEnv, height: int = 480) -> np.ndarray:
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
    else:
        view = np.full((1, env.view_size, env.view_size), LAND, np.uint8)
    v = view_to_rgb(view)
    v[env.half, env.half] = C_VESSEL
    panels.append(cv2.resize(v, (height, height), interpolation=cv2.INTER_NEAREST))
    titles.append("local view (observation)")
    gap = np.full((height, 10, 3), C_BG, np.uint8)
    parts: list[np.ndarray] = []
    xs: list[int] = []
    x = 0
    for i, p in enumerate(panels):
        if i:
            parts.append(gap)
            x += gap.shape[1]
        xs.append(x)
        parts.append(p)
        x += p.shape[1]
    frame = np.concatenate(parts, axis=1)
    bar = np.full((26, frame.shape[1], 3), C_BG, np.uint8)
    for x0, title in zip(xs, titles):
        cv2.putText(bar, title, (x0 + 4, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (30, 30, 30), 1,
                    cv2.LINE_AA)
    return np.ascontiguousarray(np.concatenate([bar, frame], axis=0))


def render_grid_frame(env: GridWorldEnv, cell: int = 20) -> np.ndarray:
    """The grid world: free (water colour), walls (land colour), agent red, target green."""
    from harness.envs.grid_world import AGENT, TARGET, WALL

    obs = env.local_view(env.position, env.goal)[0]
    out = np.zeros(obs.shape + (3,), np.uint8)
    out[...] = C_WATER
    out[obs == WALL] = C_LAND
    out[obs == TARGET] = C_GOAL
    out[obs == AGENT] = C_VESSEL
    return np.ascontiguousarray(np.repeat(np.repeat(out, cell, axis=0), cell, axis=1))


def write_vessel_frame(out: str, *, seed: int = 172, steps: int = 1, **env_kwargs: Any) -> str:
    """Run a short greedy episode on VesselNav-v0 and save one frame as PNG."""
    import cv2

    from harness.envs.vessel_nav import VesselNavEnv

    kwargs = {"map": "halifax", "obstacles": 30, "render_mode": "rgb_array", **env_kwargs}
    env = VesselNavEnv(**kwargs)
    env.reset(seed=seed)
    dirs = env.action_directions
    for _ in range(steps):  # head for the goal, so the frame shows a track
        lon, lat = env.position
        g = np.array(env.goal) - (lon, lat)
        a = int(np.argmax(dirs @ g / np.linalg.norm(dirs, axis=1)))
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    frame = env.render()
    assert frame is not None
    from pathlib import Path

    Path(out).parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(out, cv2.cvtColor(frame, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {out}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write a VesselNav-v0 frame as PNG.")
    parser.add_argument("--out", default="results/figures/vesselnav-frame.png")
    parser.add_argument("--map", default="halifax")
    parser.add_argument("--seed", type=int, default=172)
    parser.add_argument("--steps", type=int, default=1)
    args = parser.parse_args(argv)
    print(write_vessel_frame(args.out, seed=args.seed, steps=args.steps, map=args.map))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
