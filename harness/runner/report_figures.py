"""The report's figures drawn from the cells themselves: each cell's learning curve and, per
agent and test map, where failed plans ended on the real map."""

from __future__ import annotations

import io
import math
from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["MAX_CURVE_PANELS", "MAX_FAILURE_PANELS", "OUTCOME_COLOURS", "SUCCESS_COLOUR",
           "cell_name", "failure_map_panels", "fig_png", "learning_curves_png"]


#: outcome -> colour of its end points on the failure maps
OUTCOME_COLOURS = {
    "hit_land": "#d62728", "hit_obstacle": "#ff7f0e", "hit_vessel": "#e377c2",
    "vanish_target": "#1f77b4", "timeout": "#9467bd", "arrive_target": "#8c564b",
}


SUCCESS_COLOUR = "#2ca02c"


#: failure-map panels drawn at most (one per agent x augmentation x planner x setting x map)
MAX_FAILURE_PANELS = 48


#: learning-curve panels drawn at most
MAX_CURVE_PANELS = 60


def fig_png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def cell_name(res: dict[str, Any]) -> str:
    cfg = res["config"]
    aug = cfg["augmentation"]["name"]
    return f"{cfg['agent']['display']}{'' if aug == 'none' else '+' + aug} s{cfg['seed']}"


def learning_curves_png(results: list[dict[str, Any]]) -> bytes | None:
    """Small multiples: test RATD after each training batch, the kept (best) batch starred."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with_curves = [r for r in results if r.get("training_curve")][:MAX_CURVE_PANELS]
    if not with_curves:
        return None
    n = len(with_curves)
    ncol = min(6, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.4 * ncol, 1.9 * nrow), squeeze=False,
                             sharey=True)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, res in zip(axes.flat, with_curves):
        curve = res["training_curve"]
        x = [c["train_plans"] for c in curve]
        y = [c["test_ratd"] for c in curve]
        ax.plot(x, y, marker=".", color="#1f77b4")
        best = int(np.argmax(y))  # the runner keeps the first best batch
        ax.plot([x[best]], [y[best]], marker="*", markersize=12, color="#d62728",
                label="kept batch")
        ax.set_title(cell_name(res), fontsize=8)
        ax.set_ylim(-2, 102)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes.flat[0].set_ylabel("test RATD (%)", fontsize=8)
    axes.flat[0].legend(fontsize=6, loc="lower right")
    fig.suptitle("Learning curves: test RATD after each batch (x: training plans; * kept batch)",
                 fontsize=9)
    return fig_png(fig)


def _group_key(res: dict[str, Any]) -> tuple[str, ...]:
    cfg = res["config"]
    aug = cfg["augmentation"]["name"]
    env = cfg.get("env", {}) if cfg.get("env_kind") != "grid" else {}
    setting = ",".join(f"{k}={v}" for k, v in sorted(env.items())
                       if k in ("d_max", "velocity", "obstacles"))
    return (cfg["agent"]["display"] + ("" if aug == "none" else "+" + aug),
            f"{cfg['planners']['planner']}+{cfg['planners']['simplifier']}", setting)


def _test_map_refs(results: Iterable[dict[str, Any]]) -> dict[str, tuple[str, dict[str, Any]]]:
    """Shown map name (label or name) -> (plugin name, parameters)."""
    out: dict[str, tuple[str, dict[str, Any]]] = {}
    for res in results:
        for ref in res["config"].get("test_maps", []):
            out.setdefault(ref.get("label") or ref["name"], (ref["name"], ref.get("params") or {}))
    return out


def _to_pixels(geomap: Any, points: list[list[float]], grid: bool) -> tuple[np.ndarray, np.ndarray]:
    """Raster ``(row, col)`` of env positions: lon/lat on real maps, (row, col) on the grid."""
    a = np.asarray(points, dtype=float).reshape(-1, 2)
    if grid:
        return a[:, 0], a[:, 1]
    r, c = geomap.lonlat_to_pixel(a[:, 0], a[:, 1])
    return np.asarray(r, float), np.asarray(c, float)


def failure_map_panels(results: list[dict[str, Any]]) -> tuple[list[tuple[str, bytes]], list[str]]:
    """For each agent (x augmentation x planner x setting) and test map: the map with the end
    points of failed plans coloured by outcome and successful destinations in green, over all
    seeds. Returns the panels and notes on what could not be drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from harness.maps import load_map

    notes: list[str] = []
    groups: dict[tuple[tuple[str, ...], str], list[dict[str, Any]]] = {}
    grid_maps: set[str] = set()
    without = 0
    for res in results:
        for tmap, ev in res["evaluation"].items():
            rec = ev.get("plan_records")
            if not rec or not rec.get("end"):
                without += 1
                continue
            groups.setdefault((_group_key(res), tmap), []).append(rec)
            if res["config"].get("env_kind") == "grid":  # GridWorld reports (row, col)
                grid_maps.add(tmap)
    if without:
        notes.append(f"{without} cell x map evaluation(s) hold no per-plan records (results written "
                     "before harness 0.x recorded them, or the multi-vessel env): not drawn")
    map_refs = _test_map_refs(results)
    maps: dict[str, Any] = {}
    panels = []
    for i, ((key, tmap), recs) in enumerate(sorted(groups.items())):
        if i >= MAX_FAILURE_PANELS:
            notes.append(f"{len(groups) - MAX_FAILURE_PANELS} more failure maps not drawn "
                         f"(at most {MAX_FAILURE_PANELS})")
            break
        if tmap not in maps:
            try:
                name, params = map_refs.get(tmap, (tmap, {}))
                maps[tmap] = load_map(name, **params)
            except Exception as exc:  # a map plugin that is gone or broken: say so
                maps[tmap] = None
                notes.append(f"map {tmap!r} could not be loaded ({exc}); its failure maps are not drawn")
        geomap = maps[tmap]
        if geomap is None:
            continue
        grid = tmap in grid_maps

        h, w = geomap.shape
        fig, ax = plt.subplots(figsize=(5.2, 5.2 * h / w if w else 4))
        ax.imshow(np.where(geomap.land, 0.55, 1.0), cmap="gray", vmin=0, vmax=1,
                  interpolation="nearest")
        counts: dict[str, int] = {}
        ends = [e for rec in recs for e in rec["end"]]
        dests = [d for rec in recs for d in rec["destination"]]
        outs = [o for rec in recs for o in rec["outcome"]]
        succ = np.asarray([s for rec in recs for s in rec["success"]], dtype=bool)
        er, ec = _to_pixels(geomap, ends, grid)
        dr, dc = _to_pixels(geomap, dests, grid)
        jitter = (np.random.default_rng(0).uniform(-0.25, 0.25, size=(2, len(ends)))
                  if grid else np.zeros((2, len(ends))))
        if succ.any():
            ax.scatter(dc[succ] + jitter[1][succ], dr[succ] + jitter[0][succ], s=9,
                       c=SUCCESS_COLOUR, alpha=0.6, linewidths=0)
        outs_arr = np.asarray(outs)
        for outcome in sorted(set(outs_arr[~succ])):
            m = (~succ) & (outs_arr == outcome)
            counts[outcome] = int(m.sum())
            ax.scatter(ec[m] + jitter[1][m], er[m] + jitter[0][m], s=14, marker="x",
                       c=OUTCOME_COLOURS.get(outcome, "#000000"), linewidths=1.0)
        handles = [Line2D([], [], ls="", marker="o", color=SUCCESS_COLOUR,
                          label=f"destination reached ({int(succ.sum())})")]
        handles += [Line2D([], [], ls="", marker="x", color=OUTCOME_COLOURS.get(o, "#000000"),
                           label=f"{o} ({n})") for o, n in sorted(counts.items())]
        ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.85)
        ax.set_xlim(-0.5, w - 0.5)
        ax.set_ylim(h - 0.5, -0.5)
        ax.set_xticks([])
        ax.set_yticks([])
        label, pair, setting = key
        ax.set_title(f"{label} on {tmap} ({len(recs)} seed{'s' * (len(recs) != 1)}, "
                     f"{len(ends)} plans)\n{pair} {setting}", fontsize=8)
        panels.append((f"{label} on {tmap} {pair} {setting}", fig_png(fig)))
    return panels, notes
