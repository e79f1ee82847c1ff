"""Figures of a results folder (``harness plot DIR``): what a paper can use.

Every figure of a folder follows the same rules:

* one colour per agent (label, with ``+augmentation`` when it is not ``none``), the same in
  every figure of the folder (:func:`agent_colours`);
* one legend per figure, below the panels, naming every series drawn;
* one panel per test map, and one row of panels per combination of the other factors the
  suite varies (:data:`FACTORS`: train map, planner pair, d_max, traffic, dynamics, ...), so
  no factor is averaged away; the panel of a cell's own train map says ``(train)`` and is
  shaded;
* intervals drawn (95 %: bootstrap over seeds for means, stratified bootstrap for IQMs);
  configurations with fewer than 5 seeds are hatched.

``tests/runner/test_plots.py`` renders each kind and checks that no two texts overlap and that
every series has a legend entry.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.cache import atomic_write_bytes
from harness.runner.leaderboard import build_summary, env_mode, read_results

#: columns that, when they vary in a folder, make a row of panels (test maps are the columns)
FACTORS = ["train_map", "pair", "d_max", "traffic", "dynamics", "velocity", "obstacles", "env", "ego"]
FORMATS = ("png", "svg", "pdf")
#: panels per row of a figure (more test maps wrap onto the next row)
MAX_COLUMNS = 5
_TRAIN_SHADE = "#f2f2f2"


def agent_key(df: pd.DataFrame) -> pd.Series:
    """The series name of a row: its label, with ``+augmentation`` unless ``none``."""
    return df["label"].astype(str) + np.where(df["augmentation"] == "none", "", "+" + df["augmentation"])


def agent_colours(keys: Sequence[str]) -> dict[str, Any]:
    """One colour per agent key, stable for a folder (keys in sorted order on tab10, then tab20)."""
    import matplotlib

    keys = sorted(set(keys))
    cmap = matplotlib.colormaps["tab10" if len(keys) <= 10 else "tab20"]
    return {k: cmap(i % cmap.N) for i, k in enumerate(keys)}


def _prepare(df: pd.DataFrame) -> pd.DataFrame:
    df = df.copy()
    df["agent_key"] = agent_key(df)
    df["pair"] = df["planner"].astype(str) + "+" + df["simplifier"].astype(str)
    return df


def varying(df: pd.DataFrame, exclude: Sequence[str] = ()) -> list[str]:
    """The :data:`FACTORS` that take more than one value in ``df``."""
    return [c for c in FACTORS if c in df and c not in exclude
            and df[c].astype(str).nunique(dropna=False) > 1]


def natural_key(text: str) -> tuple[Any, ...]:
    """Sort key that puts ``synthetic:50`` before ``synthetic:200``."""
    import re

    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", str(text)))


def as_text(col: pd.Series) -> pd.Series:
    """A column as text, a missing value as "" (pandas 3's ``astype(str)`` keeps NaN, which
    equals nothing: a factor an agent does not set would match no panel)."""
    return col.astype(object).where(col.notna(), "").astype(str)


def _conditions(df: pd.DataFrame, factors: Sequence[str]) -> pd.DataFrame:
    """The distinct combinations of ``factors`` in ``df`` (as text), in natural order."""
    if not factors:
        return pd.DataFrame([{}])
    conds = df[list(factors)].apply(as_text).drop_duplicates()
    return conds.sort_values(list(factors), key=lambda col: col.map(natural_key)).reset_index(drop=True)


def _condition(row: Any, factors: Sequence[str]) -> str:
    # a factor a cell does not set (greedy has no velocity override) reads "default", not blank
    return ", ".join(f"{'train' if c == 'train_map' else c} "
                     f"{row[c] if str(row[c]) not in ('', 'nan', 'None') else 'default'}"
                     for c in factors)


class _Grid:
    """Panels: one per (condition, test map), test maps wrapping at :data:`MAX_COLUMNS`."""

    def __init__(self, plt, df: pd.DataFrame, factors: Sequence[str], panel_w: float = 3.3,
                 panel_h: float = 2.6, sharey: bool = True):
        self.maps = list(dict.fromkeys(df["test_map"]))
        conds = _conditions(df, factors)
        self.conditions = [dict(r) for _, r in conds.iterrows()]
        self.factors = list(factors)
        one_map = len(self.maps) == 1  # then the conditions flow along the rows
        ncol = min(MAX_COLUMNS, len(self.conditions) if one_map else len(self.maps))
        rows_per_cond = -(-len(self.maps) // ncol)
        nrow = -(-len(self.conditions) // ncol) if one_map else rows_per_cond * len(self.conditions)
        self.ncol = ncol
        self.fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol, panel_h * nrow + 1.2),
                                      squeeze=False, sharey=sharey, layout="constrained")
        self.panels: list[tuple[dict[str, str], str, Any]] = []
        for ci, cond in enumerate(self.conditions):
            for mi, tmap in enumerate(self.maps):
                r, c = ((ci // ncol, ci % ncol) if one_map
                        else (ci * rows_per_cond + mi // ncol, mi % ncol))
                self.panels.append((cond, tmap, axes[r][c]))
        self.first_column = [ax for _, _, ax in self.panels if ax.get_subplotspec().is_first_col()]
        used = {id(ax) for _, _, ax in self.panels}
        for ax in axes.flat:
            if id(ax) not in used:
                ax.set_visible(False)

    def finish(self, ylabel: str, title: str, colours: dict[str, Any], keys: Sequence[str],
               kind: str = "patch", few: bool = False):
        """The y label on the first column, the wrapped title and the one legend."""
        for ax in self.first_column:
            ax.set_ylabel(ylabel, fontsize=8)
        _suptitle(self.fig, title)
        _legend(self.fig, colours, keys, kind=kind, few=few)
        return self.fig

    def select(self, df: pd.DataFrame, cond: dict[str, str], tmap: str) -> pd.DataFrame:
        mask = df["test_map"] == tmap
        for c, v in cond.items():
            mask &= as_text(df[c]) == v
        return df[mask]

    def title(self, ax, cond: dict[str, str], tmap: str, part: pd.DataFrame) -> None:
        train = bool(len(part)) and bool((part["train_map"].astype(str) == tmap).all())
        text = tmap + (" (train)" if train else "")
        if cond:
            text += "\n" + _condition(cond, self.factors)
        ax.set_title(text, fontsize=8)
        if train:
            ax.set_facecolor(_TRAIN_SHADE)


def _suptitle(fig, text: str) -> None:
    """A figure title wrapped to the figure's width (never wider than the panels)."""
    import textwrap

    width = max(30, int(fig.get_figwidth() * 13))
    fig.suptitle(textwrap.fill(text, width), fontsize=9)


def _legend(fig, colours: dict[str, Any], keys: Sequence[str], kind: str = "patch",
            few: bool = False) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=colours[k], label=k) if kind == "patch"
               else Line2D([], [], color=colours[k], marker="o" if kind == "marker" else None, label=k)
               for k in keys]
    if few:
        handles.append(Patch(facecolor="white", edgecolor="0.4", hatch="///",
                             label="hatched: fewer than 5 seeds"))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(4, len(handles)), fontsize=7,
               frameon=False)


def _save(fig, path: Path, fmt: str) -> Path:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=100)
    plt.close(fig)
    data = buf.getvalue()
    if fmt == "png":  # a palette of 256 colours: a third of the size, no visible change for plots
        from PIL import Image

        img = Image.open(io.BytesIO(data)).convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT)
        out = io.BytesIO()
        img.save(out, format="png", optimize=True)
        data = out.getvalue()
    atomic_write_bytes(path, data)
    return path


def _bars(ax, part: pd.DataFrame, keys: Sequence[str], colours: dict[str, Any], value: str,
          low: str, high: str, x0: float = 0.0, width: float = 0.8) -> None:
    """One bar per agent key present, in ``keys`` order, at ``x0`` (a group ``width`` wide)."""
    present = [k for k in keys if k in set(part["agent_key"])]
    w = width / max(1, len(present))
    for j, key in enumerate(present):
        row = part[part["agent_key"] == key].iloc[0]
        x = x0 + (j - (len(present) - 1) / 2) * w
        err = np.array([[row[value] - row[low]], [row[high] - row[value]]])
        ax.bar(x, row[value], w * 0.9, yerr=np.nan_to_num(err), capsize=2, color=colours[key],
               hatch="///" if bool(row.get("few_seeds", False)) else None, edgecolor="0.3",
               linewidth=0.4, error_kw={"elinewidth": 0.8}, label=key)


def _bar_figure(plt, summary: pd.DataFrame, colours, keys, value: str, low: str, high: str,
                ylabel: str, title: str, factors: Sequence[str]):
    grid = _Grid(plt, summary, factors)
    for cond, tmap, ax in grid.panels:
        part = grid.select(summary, cond, tmap)
        _bars(ax, part, keys, colours, value, low, high)
        grid.title(ax, cond, tmap, part)
        ax.set_xticks([])
        ax.set_ylim(0, 100)
        ax.grid(axis="y", alpha=0.3)
    return grid.finish(ylabel, title, colours, keys, few=bool(summary["few_seeds"].astype(bool).any()))


def figure_kinds(board: pd.DataFrame) -> list[str]:
    """The figures a folder gets (file stems), given its leaderboard."""
    b = _prepare(board)
    kinds = ["ratd_by_map", "iqm_by_map", "performance_profiles"]
    if b["d_max"].nunique() > 1:
        kinds.append("ratd_vs_dmax")
    if b["pair"].nunique() > 1:
        kinds.append("planner_ablation")
    return kinds


def write_figures(out_dir: str | Path, fig_dir: str | Path | None = None,
                  fmt: str = "png") -> list[Path]:
    """The figures of results folder ``out_dir``, written to ``fig_dir`` (default
    ``out_dir/figures``) as ``fmt`` (png, svg or pdf)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from harness.errors import ConfigError
    from harness.runner.reference import refuse_reference

    if fmt not in FORMATS:
        raise ConfigError(f"unknown figure format {fmt!r}; use one of {', '.join(FORMATS)}")
    out_dir = Path(out_dir)
    fig_dir = Path(fig_dir) if fig_dir is not None else out_dir / "figures"
    refuse_reference(fig_dir, "--out DIR")
    fig_dir.mkdir(parents=True, exist_ok=True)
    results = read_results(out_dir)
    from harness.runner.leaderboard import board_from_results, folder_suite

    board = board_from_results(results, folder_suite(out_dir))
    if board.empty:
        return []
    figures = make_figures(board, build_summary(board), results, plt)
    return [_save(fig, fig_dir / f"{name}.{fmt}", fmt) for name, fig in figures.items()]


def make_figures(board: pd.DataFrame, summary: pd.DataFrame, results: list[dict[str, Any]],
                 plt) -> dict[str, Any]:
    """Every figure of a folder as matplotlib figures, by file stem (not saved)."""
    from harness.runner.stats import performance_profile

    board, summary = _prepare(board), _prepare(summary)
    keys = sorted(set(board["agent_key"]))
    colours = agent_colours(keys)
    suite = str(board["suite"].iloc[0])
    factors = varying(summary)
    out: dict[str, Any] = {}
    out["ratd_by_map"] = _bar_figure(plt, summary, colours, keys, "ratd_mean", "ratd_ci_low",
                                     "ratd_ci_high", "RATD (%)",
                                     f"{suite}: mean RATD over seeds, 95 % bootstrap CI", factors)
    out["iqm_by_map"] = _bar_figure(plt, summary, colours, keys, "ratd_iqm", "ratd_iqm_low",
                                    "ratd_iqm_high", "IQM RATD (%)",
                                    f"{suite}: IQM RATD over seeds, 95 % stratified bootstrap CI",
                                    factors)
    # performance profiles: the fraction of runs (cells) above each RATD threshold
    taus = np.linspace(0, 100, 101)
    grid = _Grid(plt, board, varying(board))
    for cond, tmap, ax in grid.panels:
        part = grid.select(board, cond, tmap)
        for key in keys:
            runs = part[part["agent_key"] == key]
            if len(runs):
                ax.plot(taus, performance_profile(runs["ratd"].to_numpy(float), taus),
                        color=colours[key], label=key, linewidth=1.2)
        grid.title(ax, cond, tmap, part)
        ax.set_ylim(0, 1.02)
        ax.set_xlim(0, 100)
        ax.grid(alpha=0.3)
        ax.set_xlabel("RATD τ (%)", fontsize=8)
    out["performance_profiles"] = grid.finish(
        "runs with RATD > τ", f"{suite}: performance profiles (rliable), one run per seed",
        colours, keys, kind="line")

    if "ratd_vs_dmax" in figure_kinds(board):
        grid = _Grid(plt, summary, varying(summary, exclude=["d_max"]))
        for cond, tmap, ax in grid.panels:
            part = grid.select(summary, cond, tmap)
            for key in keys:
                s = part[part["agent_key"] == key].sort_values("d_max")
                if len(s):
                    ax.errorbar(s["d_max"].astype(float), s["ratd_mean"],
                                yerr=[s["ratd_mean"] - s["ratd_ci_low"], s["ratd_ci_high"] - s["ratd_mean"]],
                                marker="o", markersize=3, capsize=2, color=colours[key], label=key)
            grid.title(ax, cond, tmap, part)
            ax.set_xscale("log", base=2)
            dmaxes = sorted(set(summary["d_max"].astype(float)))
            ax.set_xticks(dmaxes, [f"{v:g}" for v in dmaxes], fontsize=7)
            ax.minorticks_off()
            ax.set_ylim(0, 100)
            ax.grid(alpha=0.3)
            ax.set_xlabel("d_max (degrees)", fontsize=8)
        out["ratd_vs_dmax"] = grid.finish(
            "RATD (%)", f"{suite}: RATD against origin-destination distance (95 % CI)", colours,
            keys, kind="marker")

    if "planner_ablation" in figure_kinds(board):
        pairs = sorted(set(summary["pair"]))
        grid = _Grid(plt, summary, varying(summary, exclude=["pair"]), panel_w=0.9 * len(pairs) + 1.5)
        for cond, tmap, ax in grid.panels:
            part = grid.select(summary, cond, tmap)
            for i, pair in enumerate(pairs):
                _bars(ax, part[part["pair"] == pair], keys, colours, "ratd_mean", "ratd_ci_low",
                      "ratd_ci_high", x0=float(i))
            grid.title(ax, cond, tmap, part)
            ax.set_xticks(range(len(pairs)), [p.replace("+", "\n") for p in pairs], fontsize=7)
            ax.set_ylim(0, 100)
            ax.grid(axis="y", alpha=0.3)
        out["planner_ablation"] = grid.finish(
            "RATD (%)", f"{suite}: planner pairs (planner, simplifier), mean RATD, 95 % CI",
            colours, keys, few=bool(summary["few_seeds"].astype(bool).any()))

    curves = _curves(results)
    if not curves.empty:
        out["training_curves"] = _curve_figure(plt, curves, colours, suite)
    return out


def _curves(results: list[dict[str, Any]]) -> pd.DataFrame:
    """One row per cell and batch: test RATD after that many training plans."""
    rows = []
    for res in results:
        if res.get("status") != "ok":
            continue
        cfg = res["config"]
        for c in res.get("training_curve") or []:
            rows.append({"label": cfg["agent"]["display"], "augmentation": cfg["augmentation"]["name"],
                         "train_map": cfg["train_map"].get("label") or cfg["train_map"]["name"],
                         "planner": cfg["planners"]["planner"], "simplifier": cfg["planners"]["simplifier"],
                         "d_max": (cfg.get("env") or {}).get("d_max"), "seed": cfg["seed"],
                         **{k: v for k, v in env_mode(cfg.get("env") or {}).items() if k != "env"},
                         "train_plans": c["train_plans"], "test_ratd": c["test_ratd"]})
    return _prepare(pd.DataFrame(rows)) if rows else pd.DataFrame()


def _curve_figure(plt, curves: pd.DataFrame, colours: dict[str, Any], suite: str):
    """Per condition: each agent's IQM test RATD over seeds after each batch, with a 95 %
    bootstrap band (a line per agent, not per cell)."""
    from harness.runner.stats import aggregate_iqm, stratified_bootstrap_ci

    factors = varying(curves)
    conds = _conditions(curves, factors)
    n = len(conds)
    ncol = min(MAX_COLUMNS, n)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.8 * nrow + 1.2), squeeze=False,
                             sharey=True, layout="constrained")
    keys = sorted(set(curves["agent_key"]))
    for i, (_, cond) in enumerate(conds.iterrows()):
        ax = axes[i // ncol][i % ncol]
        mask = np.ones(len(curves), bool)
        for c in factors:
            mask &= as_text(curves[c]) == cond[c]
        part = curves[mask]
        for key in keys:
            k = part[part["agent_key"] == key]
            if k.empty:
                continue
            pts = []
            for plans, g in k.groupby("train_plans"):
                vals = g["test_ratd"].to_numpy(float)
                point, lo, hi = stratified_bootstrap_ci(vals, aggregate_iqm, reps=500)
                pts.append((plans, point, lo, hi))
            x, y, lo, hi = map(np.array, zip(*pts))
            ax.plot(x, y, color=colours[key], marker=".", label=key)
            ax.fill_between(x, lo, hi, color=colours[key], alpha=0.2, linewidth=0)
        ax.set_title(_condition(cond, factors) if factors else "all cells", fontsize=8)
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
        ax.set_xlabel("training plans", fontsize=8)
        if i % ncol == 0:
            ax.set_ylabel("test RATD (%)", fontsize=8)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    _suptitle(fig, f"{suite}: training curves, IQM over seeds with 95 % bootstrap band")
    _legend(fig, colours, keys, kind="line")
    return fig
