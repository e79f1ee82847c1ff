"""``harness figures``: the environment pictures of the README and the docs, in one place.

``harness figures vesselnav --out results/figures/vesselnav-frame.png`` (a VesselNav-v0 frame
on Halifax: the global map with vessel, obstacles, path and goal beside the local view) and
``harness figures multivessel --out results/figures/multivessel-frame.png`` (MultiVesselNav-v0
egos among synthetic traffic) and ``harness figures harbours`` (the harbour catalogue, one
panel per map, ``results/figures/harbours.png``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("figures", help="write the README's environment figures (PNG)",
                       description="Draw the environment figures of the README and the docs: a "
                                   "VesselNav frame, a MultiVesselNav frame, or the harbour sheet.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness figures vesselnav\n  harness figures harbours --out harbours.png")
    p.add_argument("which", choices=["vesselnav", "multivessel", "harbours"], help="which figure")
    p.add_argument("--out", default=None,
                   help="PNG to write (default results/figures/<which>-frame.png; "
                        "harbours: results/figures/harbours.png)")
    p.add_argument("--map", default="halifax")
    p.add_argument("--seed", type=int, default=None, help="reset seed (default: the README's)")
    p.add_argument("--steps", type=int, default=None, help="steps before the frame")
    p.add_argument("--vessels", type=int, default=40, help="multivessel: synthetic traffic vessels")
    p.set_defaults(func=run)


def _save(frame: np.ndarray, out: str) -> str:
    import cv2

    Path(out).parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(out, cv2.cvtColor(frame, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {out}")
    return out


def _towards_goal(directions: np.ndarray, position: Any, goal: Any) -> int:
    """The compass move closest to the goal's direction."""
    g = np.asarray(goal, float) - np.asarray(position, float)
    return int(np.argmax(directions @ g / np.linalg.norm(directions, axis=1)))


def write_vessel_frame(out: str, *, seed: int = 172, steps: int = 1, **env_kwargs: Any) -> str:
    """Run a short greedy episode on VesselNav-v0 and save one frame as PNG."""
    from harness.envs.nav.env import VesselNavEnv

    kwargs = {"map": "halifax", "obstacles": 30, "render_mode": "rgb_array", **env_kwargs}
    env = VesselNavEnv(**kwargs)
    env.reset(seed=seed)
    for _ in range(steps):  # head for the goal, so the frame shows a track
        _, _, term, trunc, _ = env.step(_towards_goal(env.action_directions, env.position, env.goal))
        if term or trunc:
            break
    frame = env.render()
    assert frame is not None
    return _save(frame, out)


def write_multi_frame(out: str, *, seed: int = 4, steps: int = 60, min_seen: int = 2,
                      min_steps: int = 6, **env_kwargs: Any) -> str:
    """Greedy egos among synthetic traffic on Halifax: save the first frame after
    ``min_steps`` steps (within ``steps``, else the last) in which at least ``min_seen`` live
    agents have another vessel in their local view, as PNG (the README figure)."""
    from harness.envs.multi.env import MultiVesselNavEnv
    from harness.envs.views import OBSTACLE

    kwargs = {"map": "halifax", "ego": 4, "traffic": "synthetic", "traffic_vessels": 40,
              "render_mode": "rgb_array", **env_kwargs}
    env = MultiVesselNavEnv(**kwargs)
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        seen = sum(bool((o == OBSTACLE).any()) for o in obs.values())
        if seen >= min(min_seen, len(env.agents)) and env.time >= min_steps:
            break
        if not env.agents:
            break
        positions = env.positions
        actions = {a: _towards_goal(env.action_directions, positions[env.vessels[a].index],
                                    env.vessels[a].goal) for a in env.agents}
        obs, *_ = env.step(actions)
        obs = {a: obs[a] for a in env.agents}
    frame = env.render()
    assert frame is not None
    return _save(frame, out)


def write_harbour_sheet(out: str, names: list[str] | None = None, dpi: int = 110) -> str:
    """One panel per catalogue harbour (and halifax, montreal): water and land, drawn with a
    cos(latitude) aspect, titled with the name and the water share."""
    import math

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from harness.cli.maps import draw_map
    from harness.maps import load_map
    from harness_plugins.maps.harbours import HARBOURS

    names = names or ["halifax", "montreal", *(h.name for h in HARBOURS)]
    cols = 5
    rows = math.ceil(len(names) / cols)
    fig = Figure(figsize=(3.2 * cols, 2.6 * rows))
    for i, name in enumerate(names):
        m = load_map(name)
        ax = fig.add_subplot(rows, cols, i + 1)
        draw_map(ax, m)
        ax.set_title(f"{name} ({100 * m.water_fraction:.0f} % water)", fontsize=9)
        ax.tick_params(labelsize=6)
        ax.ticklabel_format(useOffset=False, style="plain")
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


def run(args: argparse.Namespace) -> int:
    if args.which == "harbours":
        print(write_harbour_sheet(args.out or "results/figures/harbours.png"))
        return 0
    out = args.out or f"results/figures/{args.which}-frame.png"
    if args.which == "vesselnav":
        print(write_vessel_frame(out, seed=172 if args.seed is None else args.seed,
                                 steps=1 if args.steps is None else args.steps, map=args.map))
    else:
        print(write_multi_frame(out, seed=4 if args.seed is None else args.seed,
                                steps=60 if args.steps is None else args.steps, map=args.map,
                                traffic_vessels=args.vessels))
    return 0
