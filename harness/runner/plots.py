"""Figures of a results directory (matplotlib, Agg): generalisation, d_max, planners, curves."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd

from harness.cache import atomic_write_bytes
from harness.runner.leaderboard import build_leaderboard, build_summary, read_results


def _save(fig, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    atomic_write_bytes(path, buf.getvalue())
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _agent_key(df: pd.DataFrame) -> pd.Series:
    return df["label"].astype(str) + np.where(df["augmentation"] == "none", "", "+" + df["augmentation"])


def _bars(ax, summary: pd.DataFrame, group_col: str, hue_col: str) -> None:
    groups = list(dict.fromkeys(summary[group_col]))
    hues = list(dict.fromkeys(summary[hue_col]))
    width = 0.8 / max(1, len(hues))
    for j, hue in enumerate(hues):
        part = summary[summary[hue_col] == hue].set_index(group_col).reindex(groups)
        x = np.arange(len(groups)) + (j - (len(hues) - 1) / 2) * width
        err = np.vstack([part["ratd_mean"] - part["ratd_ci_low"], part["ratd_ci_high"] - part["ratd_mean"]])
        ax.bar(x, part["ratd_mean"], width, yerr=np.nan_to_num(err), capsize=3, label=str(hue))
    ax.set_xticks(np.arange(len(groups)), groups, rotation=30, ha="right")
    ax.set_ylabel("RATD (%)")
    ax.set_ylim(0, 100)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(title=hue_col, fontsize=8)


def write_figures(out_dir: str | Path, fig_dir: str | Path | None = None) -> list[Path]:
    """The figures of results folder ``out_dir``, written to ``fig_dir`` (default
    ``out_dir/figures``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    fig_dir = Path(fig_dir) if fig_dir is not None else out_dir / "figures"
    from harness.runner.reference import refuse_reference

    refuse_reference(fig_dir, "--out DIR")
    fig_dir.mkdir(parents=True, exist_ok=True)
    board = build_leaderboard(out_dir)
    if board.empty:
        return []
    summary = build_summary(board)
    summary["agent_key"] = _agent_key(summary)
    written: list[Path] = []

    # 1. generalisation: RATD per agent on each test map
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * summary["agent_key"].nunique() + 3), 4))
    gen = summary.groupby(["agent_key", "test_map"], sort=False, as_index=False)[
        ["ratd_mean", "ratd_ci_low", "ratd_ci_high"]].mean()
    _bars(ax, gen, "agent_key", "test_map")
    ax.set_title(f"{board['suite'].iloc[0]}: RATD per agent and test map (95 % CI over seeds)")
    written.append(_save(fig, fig_dir / "ratd_by_map.png"))

    # 2. RATD against d_max
    if board["d_max"].nunique() > 1:
        fig, ax = plt.subplots(figsize=(6, 4))
        for (key, tmap), part in summary.groupby(["agent_key", "test_map"], sort=False):
            part = part.sort_values("d_max")
            ax.errorbar(part["d_max"].astype(float), part["ratd_mean"],
                        yerr=[part["ratd_mean"] - part["ratd_ci_low"], part["ratd_ci_high"] - part["ratd_mean"]],
                        marker="o", capsize=3, label=f"{key} on {tmap}")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("d_max (degrees)")
        ax.set_ylabel("RATD (%)")
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title("RATD against origin-destination distance")
        written.append(_save(fig, fig_dir / "ratd_vs_dmax.png"))

    # 3. planner ablation
    if (board["planner"] + board["simplifier"]).nunique() > 1:
        summary["pair"] = summary["planner"] + " + " + summary["simplifier"]
        fig, ax = plt.subplots(figsize=(7, 4))
        abl = summary.groupby(["pair", "agent_key"], sort=False, as_index=False)[
            ["ratd_mean", "ratd_ci_low", "ratd_ci_high"]].mean()
        _bars(ax, abl, "pair", "agent_key")
        ax.set_title("Planner ablation")
        written.append(_save(fig, fig_dir / "planner_ablation.png"))

    # 4. rliable's views per test map: IQM with its stratified-bootstrap CI, performance profiles
    written += _iqm_and_profiles(board, summary, fig_dir, plt)

    # 5. training curves (test RATD after each batch)
    curves = [r for r in read_results(out_dir) if r.get("status") == "ok" and r.get("training_curve")]
    if curves:
        fig, ax = plt.subplots(figsize=(7, 4))
        for res in curves:
            curve = res["training_curve"]
            cfg = res["config"]
            label = f"{cfg['agent']['display']}+{cfg['augmentation']['name']} s{cfg['seed']}"
            ax.plot([c["train_plans"] for c in curve], [c["test_ratd"] for c in curve], marker=".",
                    label=label)
        ax.set_xlabel("training plans")
        ax.set_ylabel("test RATD (%)")
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
        if len(curves) <= 16:
            ax.legend(fontsize=7)
        ax.set_title("Training curves")
        written.append(_save(fig, fig_dir / "training_curves.png"))
    return written


def _iqm_and_profiles(board: pd.DataFrame, summary: pd.DataFrame, fig_dir: Path, plt) -> list[Path]:
    """``iqm_by_map.png``: per test map, each configuration's IQM RATD with its 95 % CI;
    ``performance_profiles.png``: per test map, the fraction of runs above each RATD."""
    from harness.runner.stats import performance_profile

    maps = list(dict.fromkeys(summary["test_map"]))
    board = board.copy()
    board["agent_key"] = _agent_key(board)
    extra = [c for c in ("planner", "simplifier", "d_max") if board[c].nunique() > 1]
    if extra:
        suffix = board[extra].astype(str).agg(" ".join, axis=1)
        board["agent_key"] = board["agent_key"] + " " + suffix
        summary = summary.copy()
        summary["agent_key"] = summary["agent_key"] + " " + summary[extra].astype(str).agg(" ".join, axis=1)
    written = []
    n = len(maps)
    rows = summary.groupby("test_map", sort=False)
    height = max(2.5, 0.28 * max(len(part) for _, part in rows) + 1.2)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, height), squeeze=False)
    for ax, tmap in zip(axes[0], maps):
        part = summary[summary["test_map"] == tmap].sort_values("ratd_iqm")
        y = np.arange(len(part))
        err = np.vstack([part["ratd_iqm"] - part["ratd_iqm_low"], part["ratd_iqm_high"] - part["ratd_iqm"]])
        colours = np.where(part["few_seeds"].astype(bool), "#bbbbbb", "#1f77b4")
        ax.barh(y, part["ratd_iqm"], xerr=np.nan_to_num(err), color=colours, capsize=2)
        ax.set_yticks(y, part["agent_key"], fontsize=7)
        ax.set_xlim(0, 100)
        ax.set_xlabel("IQM RATD (%)")
        ax.set_title(f"{tmap}", fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("IQM over seeds with 95 % stratified bootstrap CI (grey: fewer than 5 seeds)",
                 fontsize=9)
    written.append(_save(fig, fig_dir / "iqm_by_map.png"))

    taus = np.linspace(0, 100, 101)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.4), squeeze=False)
    for ax, tmap in zip(axes[0], maps):
        part = board[board["test_map"] == tmap]
        for key, runs in part.groupby("agent_key", sort=False):
            ax.plot(taus, performance_profile(runs["ratd"].to_numpy(float), taus), label=key)
        ax.set_xlabel("RATD threshold τ (%)")
        ax.set_ylabel("fraction of runs with RATD > τ")
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.set_title(tmap, fontsize=9)
    if board["agent_key"].nunique() <= 16:
        axes[0][-1].legend(fontsize=6, loc="upper right")
    fig.suptitle("Performance profiles (rliable): runs above each RATD threshold", fontsize=9)
    written.append(_save(fig, fig_dir / "performance_profiles.png"))
    return written
