"""Leaderboards rebuilt from the cells' ``result.json`` files (so they can always be regenerated)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from harness.cache import atomic_write_text
from harness.runner.stats import bootstrap_mean_ci, wilson_interval

LEADERBOARD_COLUMNS = [
    "suite", "agent", "label", "augmentation", "planner", "simplifier", "train_map", "test_map",
    "env_kind", "d_max", "velocity", "obstacles", "env", "ego", "traffic", "seed", "plans", "ratd",
    "ratd_low", "ratd_high", "hit_land", "hit_obstacle", "hit_vessel", "vanish", "timeout",
    "train_steps", "wall_s", "cell",
]
GROUP_COLUMNS = ["suite", "agent", "label", "augmentation", "planner", "simplifier", "train_map",
                 "test_map", "env_kind", "d_max", "velocity", "obstacles", "env", "ego", "traffic"]


def _env_mode(env: dict[str, Any]) -> dict[str, Any]:
    """``env`` "single" (VesselNav / GridWorld) or "multi" (MultiVesselNav, with its number
    of ego vessels and kind of traffic)."""
    if env.get("kind") != "multi":
        return {"env": "single", "ego": None, "traffic": None}
    traffic = env.get("traffic") or ("ais" if env.get("ais") else "synthetic")
    return {"env": "multi", "ego": env.get("ego", 4), "traffic": traffic}


def read_results(out_dir: str | Path) -> list[dict[str, Any]]:
    results = []
    for path in sorted(Path(out_dir).glob("cells/*/result.json")):
        try:
            results.append(json.loads(path.read_text()))
        except (OSError, json.JSONDecodeError):
            continue  # never trust a damaged file; --resume reruns that cell
    return results


def leaderboard_rows(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    rows = []
    for res in results:
        if res.get("status") != "ok":
            continue
        cfg = res["config"]
        env = cfg.get("env", {}) if cfg.get("env_kind", "nav") != "grid" else {}  # real-map settings only
        for test_map, ev in res["evaluation"].items():
            n = int(ev["plans"])
            succ = int(ev["successes"])
            low, high = wilson_interval(succ, n)
            counts = ev.get("outcomes", {})
            rows.append({
                "suite": cfg["suite"], "agent": cfg["agent"]["name"], "label": cfg["agent"]["display"],
                "augmentation": cfg["augmentation"]["name"], "planner": cfg["planners"]["planner"],
                "simplifier": cfg["planners"]["simplifier"], "train_map": cfg["train_map"]["name"],
                "test_map": test_map, "env_kind": cfg.get("env_kind", "nav"),
                "d_max": env.get("d_max"), "velocity": env.get("velocity"),
                "obstacles": env.get("obstacles"), **_env_mode(env), "seed": cfg["seed"], "plans": n,
                "ratd": 100.0 * succ / n if n else float("nan"), "ratd_low": low, "ratd_high": high,
                "hit_land": counts.get("hit_land", 0) / n, "hit_obstacle": counts.get("hit_obstacle", 0) / n,
                "hit_vessel": counts.get("hit_vessel", 0) / n,
                "vanish": counts.get("vanish_target", 0) / n, "timeout": counts.get("timeout", 0) / n,
                "train_steps": res.get("train_steps", 0), "wall_s": round(res.get("wall_s", 0.0), 2),
                "cell": res["cell"],
            })
    return rows


def build_leaderboard(out_dir: str | Path) -> pd.DataFrame:
    df = pd.DataFrame(leaderboard_rows(read_results(out_dir)), columns=LEADERBOARD_COLUMNS)
    if not df.empty:
        df = df.sort_values(["ratd", "label", "test_map", "seed"], ascending=[False, True, True, True],
                            kind="mergesort").reset_index(drop=True)
    return df


def build_summary(board: pd.DataFrame) -> pd.DataFrame:
    """Mean RATD over seeds with a bootstrap 95 % CI, and the generalisation gap."""
    cols = GROUP_COLUMNS + ["seeds", "ratd_mean", "ratd_ci_low", "ratd_ci_high", "train_map_ratd",
                            "generalisation_gap"]
    if board.empty:
        return pd.DataFrame(columns=cols)
    keys = [c for c in GROUP_COLUMNS]
    rows = []
    filled = board.astype({k: object for k in keys}).fillna({k: "" for k in keys})
    for group, part in filled.groupby(keys, sort=True, dropna=False):
        mean, lo, hi = bootstrap_mean_ci(part["ratd"].to_numpy())
        rows.append({**dict(zip(keys, group)), "seeds": len(part), "ratd_mean": mean,
                     "ratd_ci_low": lo, "ratd_ci_high": hi})
    summary = pd.DataFrame(rows)
    own = summary[summary["test_map"] == summary["train_map"]]
    ref_keys = [k for k in keys if k != "test_map"]
    ref = own[ref_keys + ["ratd_mean"]].rename(columns={"ratd_mean": "train_map_ratd"})
    summary = summary.merge(ref, on=ref_keys, how="left")
    summary["generalisation_gap"] = summary["ratd_mean"] - summary["train_map_ratd"]
    summary = summary.sort_values(["ratd_mean", "label", "test_map"], ascending=[False, True, True],
                                  kind="mergesort").reset_index(drop=True)
    return summary[cols]


def write_tables(out_dir: str | Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Rebuild ``leaderboard.csv`` and ``summary.csv`` from the result files, atomically."""
    out_dir = Path(out_dir)
    board = build_leaderboard(out_dir)
    summary = build_summary(board)
    atomic_write_text(out_dir / "leaderboard.csv", board.to_csv(index=False, float_format="%.4g"))
    atomic_write_text(out_dir / "summary.csv", summary.to_csv(index=False, float_format="%.4g"))
    return board, summary


def format_board(board: pd.DataFrame, max_rows: int = 40) -> str:
    if board.empty:
        return "(no finished cells)"
    multi = bool((board["env"] == "multi").any())
    cols = ["label", "augmentation", "planner", "simplifier", "train_map", "test_map", "d_max",
            *(["env", "traffic"] if multi else []), "seed", "plans", "ratd", "ratd_low",
            "ratd_high", "hit_land", "hit_obstacle", *(["hit_vessel"] if multi else []), "vanish",
            "timeout"]
    view = board[cols].head(max_rows).copy()
    for c in ("ratd", "ratd_low", "ratd_high"):
        view[c] = view[c].map(lambda v: f"{v:.1f}")
    for c in ("hit_land", "hit_obstacle", "hit_vessel", "vanish", "timeout"):
        if c not in view:
            continue
        view[c] = view[c].map(lambda v: f"{v:.2f}")
    return view.to_string(index=False)
