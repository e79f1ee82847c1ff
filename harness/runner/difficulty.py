"""How hard is each harbour? Plan geometry per map, joined with greedy/avoid/random RATD
(``harness difficulty``; the table of docs/maps.md, ``results/reference/harbours/difficulty.csv``).

For every real-map plugin of the catalogue (and halifax, montreal) :func:`geometry` draws
``plans`` plans with the environment's defaults (d_max 0.02, 30 obstacles, Floyd + RDP,
seed 0) and reports, per map: the raster size and water share, the planned path length (km,
on the planner's path), its tortuosity (planned length / straight-line distance), and the
share of plans whose planned path passes within ``near_px`` pixels of land. With a results
folder of ``suites/harbours.yaml`` (``greedy``, ``avoid`` and ``random`` on every harbour, 5
seeds) :func:`difficulty_table` adds their RATD IQM and 95 % stratified-bootstrap interval
over seeds from that folder's ``summary.csv``.
"""

from __future__ import annotations

import csv
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import ConfigError

__all__ = ["catalogue", "difficulty_table", "geometry", "markdown", "path_km", "ratd_columns",
           "write_csv"]

EARTH_KM_PER_DEG = 111.32
#: the agents whose RATD the table shows, when the results folder has them
LABELS = ("greedy", "avoid", "random")


def catalogue() -> list[str]:
    from harness_plugins.maps.harbours import HARBOURS

    return ["halifax", "montreal", *(h.name for h in HARBOURS)]


def path_km(points: np.ndarray) -> float:
    """Length of a lon/lat polyline in km (equirectangular at each segment's latitude)."""
    if len(points) < 2:
        return 0.0
    d = np.diff(points, axis=0)
    lat = np.radians((points[1:, 1] + points[:-1, 1]) / 2)
    dx = d[:, 0] * np.cos(lat)
    return float(np.hypot(dx, d[:, 1]).sum() * EARTH_KM_PER_DEG)


def geometry(name: str, plans: int, near_px: float, seed: int = 0) -> dict[str, Any]:
    """The plan geometry of map ``name`` over ``plans`` plans of the env's defaults."""
    from harness.envs.nav.env import VesselNavEnv

    env = VesselNavEnv(map=name)
    core, sampler = env.core, env.plan_sampler
    sampler.reseed(seed)
    geomap = core.geomap
    lengths, tortuosity, near = [], [], 0
    for i in range(plans):
        plan, _ = sampler.make_plan(i)
        length = path_km(plan.path)
        straight = path_km(np.array([plan.origin, plan.destination]))
        lengths.append(length)
        tortuosity.append(length / straight if straight > 0 else 1.0)
        y, x = core.to_px(plan.path[:, 0], plan.path[:, 1])
        dland = core.md.dland[np.clip(np.round(y).astype(int), 0, core.md.dland.shape[0] - 1),
                              np.clip(np.round(x).astype(int), 0, core.md.dland.shape[1] - 1)]
        near += bool((dland / geomap.resolution <= near_px).any())
    env.close()
    h, w = geomap.shape
    return {"map": name, "pixels": f"{w} x {h}", "water": round(geomap.water_fraction, 2),
            "plans": plans, "path_km_median": round(float(np.median(lengths)), 2),
            "tortuosity_mean": round(float(np.mean(tortuosity)), 3),
            "tortuosity_p90": round(float(np.percentile(tortuosity, 90)), 3),
            f"near_land_{near_px:g}px": round(near / plans, 2)}


def ratd_columns(results: Path) -> dict[tuple[str, str], tuple[float, float, float, int]]:
    """(label, test map) -> (IQM, CI low, CI high, seeds) from a results folder's summary."""
    path = Path(results) / "summary.csv"
    if not path.is_file():
        raise ConfigError(f"{results} has no summary.csv; give a results folder of "
                          "suites/harbours.yaml (or rebuild its tables with "
                          "`harness leaderboard DIR --write`)")
    out = {}
    with path.open() as fh:
        for r in csv.DictReader(fh):
            out[(r["label"], r["test_map"])] = (float(r["ratd_iqm"]), float(r["ratd_iqm_low"]),
                                                float(r["ratd_iqm_high"]), int(r["seeds"]))
    return out


def difficulty_table(maps: Sequence[str] | None = None, plans: int = 200, near_px: float = 5.0,
                     results: Path | None = None,
                     progress: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """One row per map (default: the catalogue), sorted by ``greedy`` IQM (highest first)
    when ``results`` gives it; ``progress`` sees each row as it is made."""
    if plans < 1:
        raise ConfigError("--plans must be at least 1")
    ratd = ratd_columns(results) if results else {}
    rows = []
    for name in maps or catalogue():
        row = geometry(name, plans, near_px)
        for label in LABELS:
            if (label, name) in ratd:
                point, lo, hi, n = ratd[(label, name)]
                row[f"{label}_iqm"] = round(point, 1)
                row[f"{label}_ci"] = f"[{lo:.1f}, {hi:.1f}]"
                row["seeds"] = n
        rows.append(row)
        if progress is not None:
            progress(row)
    if rows and "greedy_iqm" in rows[0]:
        rows.sort(key=lambda r: -math.inf if "greedy_iqm" not in r else -float(r["greedy_iqm"]))
    return rows


def columns(rows: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(k for r in rows for k in r))


def write_csv(rows: list[dict[str, Any]], out: Path) -> None:
    with Path(out).open("w", newline="") as f:
        w = csv.DictWriter(f, columns(rows))
        w.writeheader()
        w.writerows(rows)


def markdown(rows: list[dict[str, Any]]) -> str:
    cols = columns(rows)
    lines = ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
    lines += ["| " + " | ".join(str(r.get(c, "")) for c in cols) + " |" for r in rows]
    return "\n".join(lines)


def print_row(row: dict[str, Any]) -> None:
    """The progress line of the command (stderr)."""
    print(row, file=sys.stderr)
