"""How hard is each harbour? Plan geometry per map, joined with greedy/avoid/random RATD.

    .venv/bin/python scripts/harbour_difficulty.py [--plans 200] [--near-px 5]
        [--results results/reference/harbours] [--markdown] [--out FILE.csv]

For every real-map plugin of the catalogue (and halifax, montreal) it draws ``--plans``
plans with the environment's defaults (d_max 0.02, 30 obstacles, Floyd + RDP, seed 0) and
reports, per map: the raster size and water share, the planned path length (km, on the
planner's path), its tortuosity (planned length / straight-line distance), and the share of
plans whose planned path passes within ``--near-px`` pixels of land. With ``--results`` (a
results folder of ``suites/harbours.yaml``: ``greedy``, ``avoid`` and ``random`` on every
harbour, 5 seeds) it adds their RATD IQM and 95 % stratified-bootstrap interval over seeds from that
folder's ``summary.csv``.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from harness.envs.nav.env import VesselNavEnv  # noqa: E402

EARTH_KM_PER_DEG = 111.32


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


def geometry(name: str, plans: int, near_px: float, seed: int = 0) -> dict[str, object]:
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
    out = {}
    for r in csv.DictReader((results / "summary.csv").open()):
        out[(r["label"], r["test_map"])] = (float(r["ratd_iqm"]), float(r["ratd_iqm_low"]),
                                            float(r["ratd_iqm_high"]), int(r["seeds"]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plans", type=int, default=200)
    ap.add_argument("--near-px", type=float, default=5.0)
    ap.add_argument("--maps", nargs="*", default=None, help="default: the catalogue")
    ap.add_argument("--results", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=None, help="write the table as CSV")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    ratd = ratd_columns(args.results) if args.results else {}
    rows = []
    for name in args.maps or catalogue():
        row = geometry(name, args.plans, args.near_px)
        for label in ("greedy", "avoid", "random"):
            if (label, name) in ratd:
                point, lo, hi, n = ratd[(label, name)]
                row[f"{label}_iqm"] = round(point, 1)
                row[f"{label}_ci"] = f"[{lo:.1f}, {hi:.1f}]"
                row["seeds"] = n
        rows.append(row)
        print(row, file=sys.stderr)
    if "greedy_iqm" in rows[0]:
        rows.sort(key=lambda r: -math.inf if "greedy_iqm" not in r else -float(r["greedy_iqm"]))
    cols = list(dict.fromkeys(k for r in rows for k in r))
    if args.out:
        with args.out.open("w", newline="") as f:
            w = csv.DictWriter(f, cols)
            w.writeheader()
            w.writerows(rows)
    if args.markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + " --- |" * len(cols))
        for r in rows:
            print("| " + " | ".join(str(r.get(c, "")) for c in cols) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
