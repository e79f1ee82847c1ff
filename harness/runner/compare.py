"""Comparisons between rows of a results folder, the way rliable makes them.

``harness compare DIR A B``: A and B are filters (``A2`` is ``label=A2``; ``label=A1,
augmentation=sar``), each matching one configuration; their scores form (seeds x test maps)
matrices, the test maps being the strata. Reported: the IQM of each with its stratified
bootstrap CI, the IQM difference B - A with its CI, and the probability of improvement
P(B better than A) with its CI. One rule decides, for ``compare`` and ``claims`` alike: the
95 % interval of the IQM difference. B is better when it lies wholly on B's side of 0 (above
for RATD and SPL, below for collision, timeout and near-miss rates), A is better when it
lies wholly on A's side, and otherwise the two are not distinguishable, the interval then
bounding how large the difference can be (``Comparison.bound``: |B - A| below the larger
end). P(B better than A) is reported beside it (how often B's run beats A's), not used to
decide. ``harness claims DIR`` evaluates a suite's claims file: agree when B is better,
disagree when A is, undecided otherwise; an undecided claim is final at :data:`FINAL_SEEDS`
seeds, with its bound.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from harness.errors import ConfigError
from harness.runner.leaderboard import GROUP_COLUMNS, MIN_SEEDS
from harness.runner.stats import (
    aggregate_iqm,
    independent_bootstrap_ci,
    iqm_difference,
    probability_of_improvement,
    stratified_bootstrap_ci,
)

#: metric -> (leaderboard column, higher is better); every rate is in % in the leaderboard
METRICS: dict[str, tuple[str, bool]] = {
    "ratd": ("ratd", True), "spl": ("spl", True), "collision": ("collision", False),
    "timeout": ("timeout", False), "near_miss": ("near_miss", False),
    # the share of encounters that kept each COLREG rule (harness.colregs.score_encounter)
    **{f"rule_{r}": (f"rule_{r}", True) for r in (8, 13, 14, 15, 16, 17)},
}
FILTER_KEYS = [c for c in GROUP_COLUMNS if c not in ("suite", "test_map")] + ["agent"]
REPS = 2000


def parse_filter(text: str | dict[str, Any]) -> dict[str, str]:
    """``"A2"`` -> ``{"label": "A2"}``; ``"label=A1,augmentation=sar"`` -> both keys."""
    if isinstance(text, dict):
        items = {str(k): str(v) for k, v in text.items()}
    else:
        items = {}
        for part in (p.strip() for p in str(text).split(",") if p.strip()):
            key, sep, value = part.partition("=")
            if not sep:
                key, value = "label", part
            items[key.strip()] = value.strip()
    unknown = sorted(set(items) - set(FILTER_KEYS))
    if unknown or not items:
        raise ConfigError(f"filter {text!r}: unknown key {unknown[0]!r}; use "
                          f"{', '.join(FILTER_KEYS)} (e.g. label=A1,augmentation=sar)"
                          if unknown else f"filter {text!r} is empty; e.g. A1 or label=A1,augmentation=sar")
    return items


def _value_matches(column: pd.Series, value: str) -> pd.Series:
    as_text = column.astype(object).where(column.notna(), "").astype(str)
    try:
        number = float(value)
    except ValueError:
        return as_text == value
    numeric = pd.to_numeric(column, errors="coerce")
    return (as_text == value) | np.isclose(numeric.fillna(np.inf), number)


@dataclass
class Side:
    """One side of a comparison: its filter, the configuration it matched, its scores."""

    filter: dict[str, str]
    config: dict[str, Any]
    maps: list[str]
    seeds: list[int]
    scores: list[list[float]]  # seeds x maps

    @property
    def name(self) -> str:
        return ",".join(f"{k}={v}" for k, v in self.filter.items())


def select(board: pd.DataFrame, filt: dict[str, str], metric: str, maps: list[str] | None,
           what: str) -> Side:
    """The (seeds x test maps) scores of the one configuration ``filt`` matches."""
    column, _ = METRICS[metric]
    mask = pd.Series(True, index=board.index)
    for key, value in filt.items():
        mask &= _value_matches(board[key], value)
    part = board[mask]
    if maps:
        part = part[part["test_map"].isin(maps)]
    if part.empty:
        labels = ", ".join(sorted(board["label"].astype(str).unique())[:12])
        raise ConfigError(f"{what} ({','.join(f'{k}={v}' for k, v in filt.items())}) matches no "
                          f"finished cell{' on ' + ','.join(maps) if maps else ''}; labels here: {labels}")
    config_cols = [c for c in GROUP_COLUMNS if c not in ("suite", "test_map")]
    configs = part[config_cols].astype(object).where(part[config_cols].notna(), None).drop_duplicates()
    if len(configs) > 1:
        varying = [c for c in config_cols if configs[c].map(repr).nunique() > 1]
        raise ConfigError(f"{what} matches {len(configs)} configurations that differ in "
                          f"{', '.join(varying)}; add e.g. {varying[0]}="
                          f"{configs[varying[0]].astype(str).iloc[0]} to the filter")
    if part[column].isna().all():
        raise ConfigError(f"{what}: {metric} is not recorded in these results (per-plan records "
                          "came with harness 0.1's result.json; rerun the cells to get it)")
    table = part.pivot_table(index="seed", columns="test_map", values=column, aggfunc="first")
    table = table.dropna()  # a seed missing a map is left out (strata need every map)
    if table.empty:
        raise ConfigError(f"{what}: no seed has a result on every test map "
                          f"({', '.join(sorted(part['test_map'].unique()))}); pick one with --map")
    return Side(filt, {k: _plain(v) for k, v in configs.iloc[0].items()},
                [str(m) for m in table.columns], [int(s) for s in table.index],
                table.to_numpy(dtype=float).tolist())


def _plain(v: Any) -> Any:
    if isinstance(v, (np.floating, float)) and np.isnan(v):
        return None
    return v.item() if hasattr(v, "item") else v


@dataclass
class Comparison:
    metric: str
    higher_is_better: bool
    maps: list[str]
    a: Side
    b: Side
    iqm_a: tuple[float, float, float]
    iqm_b: tuple[float, float, float]
    iqm_diff: tuple[float, float, float]  # B - A
    p_b_better: tuple[float, float, float]
    verdict: str
    few_seeds: bool

    @property
    def bound(self) -> float | None:
        """When not distinguishable, |B - A| lies below this with 95 % confidence (the larger
        end of the difference's interval); ``None`` when one side is better."""
        if self.verdict != "not distinguishable":
            return None
        return float(max(abs(self.iqm_diff[1]), abs(self.iqm_diff[2])))

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "bound": self.bound}


def compare_sides(a: Side, b: Side, metric: str, reps: int = REPS, seed: int = 0) -> Comparison:
    maps = [m for m in a.maps if m in b.maps]
    if not maps:
        raise ConfigError(f"A is on {', '.join(a.maps)} and B on {', '.join(b.maps)}: no test map "
                          "in common to compare on")
    xa = np.asarray(a.scores)[:, [a.maps.index(m) for m in maps]]
    xb = np.asarray(b.scores)[:, [b.maps.index(m) for m in maps]]
    higher = METRICS[metric][1]
    sign = 1.0 if higher else -1.0
    iqm_a = stratified_bootstrap_ci(xa, aggregate_iqm, reps=reps, seed=seed)
    iqm_b = stratified_bootstrap_ci(xb, aggregate_iqm, reps=reps, seed=seed)
    diff = independent_bootstrap_ci(xa, xb, iqm_difference, reps=reps, seed=seed)
    # P(B better than A): P(B > A) for RATD and SPL, P(B < A) for collision and timeout rates
    poi = independent_bootstrap_ci(sign * xb, sign * xa, probability_of_improvement, reps=reps, seed=seed)
    lo, hi = sign * diff[1], sign * diff[2]  # on the side where "B better" is positive
    lo, hi = min(lo, hi), max(lo, hi)
    if lo > 0:
        verdict = "B is better than A"
    elif hi < 0:
        verdict = "A is better than B"
    else:
        verdict = "not distinguishable"
    few = min(len(a.seeds), len(b.seeds)) < MIN_SEEDS
    return Comparison(metric, higher, maps, a, b, iqm_a, iqm_b, diff, poi, verdict, few)


def _fmt3(v: tuple[float, float, float], digits: int = 1) -> str:
    return f"{v[0]:.{digits}f} [{v[1]:.{digits}f}, {v[2]:.{digits}f}]"


def format_comparison(c: Comparison) -> str:
    better = ">" if c.higher_is_better else "<"
    lines = [
        f"metric: {c.metric} (%; {'higher' if c.higher_is_better else 'lower'} is better) on "
        f"{', '.join(c.maps)} (strata); 95 % stratified bootstrap intervals, {REPS} resamples",
        f"A {c.a.name}: {len(c.a.seeds)} seeds, IQM {_fmt3(c.iqm_a)}",
        f"B {c.b.name}: {len(c.b.seeds)} seeds, IQM {_fmt3(c.iqm_b)}",
        f"IQM difference B - A: {c.iqm_diff[0]:+.1f} [{c.iqm_diff[1]:+.1f}, {c.iqm_diff[2]:+.1f}]",
        f"P(B {better} A) = {_fmt3(c.p_b_better, 2)}",
        f"verdict: {c.verdict}"
        + (f": |B - A| < {c.bound:.1f} points with 95 % confidence" if c.bound is not None else "")
        + (f" (fewer than {MIN_SEEDS} seeds: treat as provisional)" if c.few_seeds else ""),
    ]
    return "\n".join(lines)


def load_board(path: str | Path) -> pd.DataFrame:
    from harness.runner.leaderboard import build_leaderboard

    out = Path(path)
    if not (out / "cells").is_dir():
        raise ConfigError(f"{out} is not a results folder of `harness run` (no cells/ folder)")
    board = build_leaderboard(out)
    if board.empty:
        raise ConfigError(f"{out} has no finished cells to compare")
    return board


def check_seeds(side: Side, what: str, min_seeds: int) -> None:
    if len(side.seeds) < min_seeds:
        raise ConfigError(f"{what} ({side.name}) has {len(side.seeds)} seed(s); a comparison needs "
                          f"at least {min_seeds} (run the suite with more seeds, or pass "
                          f"--min-seeds {len(side.seeds)} to compare anyway)")


def compare(path: str | Path, a: str, b: str, metric: str = "ratd", maps: list[str] | None = None,
            min_seeds: int = MIN_SEEDS) -> Comparison:
    if metric not in METRICS:
        raise ConfigError(f"unknown metric {metric!r}; use one of {', '.join(METRICS)}")
    board = load_board(path)
    known = set(board["test_map"])
    for m in maps or []:
        if m not in known:
            raise ConfigError(f"--map {m!r} is not a test map of {path}; test maps: "
                              f"{', '.join(sorted(known))}")
    side_a = select(board, parse_filter(a), metric, maps, "A")
    side_b = select(board, parse_filter(b), metric, maps, "B")
    check_seeds(side_a, "A", min_seeds)
    check_seeds(side_b, "B", min_seeds)
    return compare_sides(side_a, side_b, metric)


# -- claims -------------------------------------------------------------------------------------
@dataclass
class Claim:
    id: str
    text: str
    a: dict[str, str]
    b: dict[str, str]
    map: str | None = None
    metric: str = "ratd"
    paper: str | None = None


def load_claims(path: str | Path) -> list[Claim]:
    from harness.files import read_bounded
    from harness.suite.load import MAX_SUITE_BYTES

    path = Path(path)
    raw = read_bounded(path, MAX_SUITE_BYTES, "claims file")  # not a FIFO, not /dev/zero
    try:
        data = yaml.safe_load(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ConfigError(f"claims file {path} is not UTF-8 text (byte {exc.start})") from None
    except (yaml.YAMLError, RecursionError) as exc:
        raise ConfigError(f"{path}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    items = data.get("claims") if isinstance(data, dict) else None
    if not isinstance(items, list) or not items:
        raise ConfigError(f"{path}: expected a mapping with a non-empty list `claims:` of "
                          "{id, text, a, b, map?, metric?, paper?}")
    claims = []
    for i, item in enumerate(items):
        if not isinstance(item, dict) or not {"id", "text", "a", "b"} <= set(item):
            raise ConfigError(f"{path}: claim {i + 1} needs id, text, a and b")
        extra = set(item) - {"id", "text", "a", "b", "map", "metric", "paper"}
        if extra:
            raise ConfigError(f"{path}: claim {item['id']!r} has unknown key {sorted(extra)[0]!r}")
        metric = str(item.get("metric", "ratd"))
        if metric not in METRICS:
            raise ConfigError(f"{path}: claim {item['id']!r}: unknown metric {metric!r}")
        claims.append(Claim(str(item["id"]), str(item["text"]), parse_filter(item["a"]),
                            parse_filter(item["b"]), item.get("map"), metric, item.get("paper")))
    return claims


def default_claims_file(results: str | Path, suites_dir: str | Path = "suites") -> Path:
    """``suites/<suite name>.claims.yaml`` (a ``-small`` copy uses its full suite's claims)."""
    board = load_board(results)
    name = str(board["suite"].iloc[0])
    for candidate in (name, name.removesuffix("-small")):
        path = Path(suites_dir) / f"{candidate}.claims.yaml"
        if path.is_file():
            return path
    raise ConfigError(f"no claims file for suite {name!r} (looked for {Path(suites_dir)}/{name}"
                      ".claims.yaml); give one with --claims FILE")


@dataclass
class ClaimResult:
    claim: Claim
    status: str  # agree | disagree | undecided | not evaluated
    comparison: Comparison | None
    note: str = ""


#: an undecided claim with this many seeds is reported as final, with its bound
FINAL_SEEDS = 20

#: the decision rule, printed with every claims table
RULE = ("verdict: the 95 % stratified-bootstrap interval of the IQM difference B - A decides: "
        f"agree above 0, disagree below 0, undecided when it holds 0 (|B - A| then below its "
        f"larger end); fewer than {MIN_SEEDS} seeds: undecided; undecided is final at "
        f"{FINAL_SEEDS} seeds")


def evaluate_claims(results: str | Path, claims: list[Claim],
                    min_seeds: int = MIN_SEEDS) -> list[ClaimResult]:
    """Each claim "B better than A": agree when the IQM difference's 95 % CI lies on B's side
    of 0, disagree on A's side, undecided otherwise, and undecided with fewer than
    ``min_seeds`` seeds (the module says why)."""
    board = load_board(results)
    out = []
    for claim in claims:
        maps = [claim.map] if claim.map else None
        try:
            a = select(board, claim.a, claim.metric, maps, "A")
            b = select(board, claim.b, claim.metric, maps, "B")
            comp = compare_sides(a, b, claim.metric)
        except ConfigError as exc:
            out.append(ClaimResult(claim, "not evaluated", None, str(exc)))
            continue
        status = {"B is better than A": "agree", "A is better than B": "disagree"}.get(
            comp.verdict, "undecided")
        note = f"B - A within ±{comp.bound:.1f}" if comp.bound is not None else ""
        n = min(len(a.seeds), len(b.seeds))
        if n < min_seeds:
            note = f"{n} seeds < {min_seeds}"
            status = "undecided"
        elif status == "undecided" and n < FINAL_SEEDS:
            note += f"; {n} seeds < {FINAL_SEEDS}: more may decide"
        out.append(ClaimResult(claim, status, comp, note))
    return out


def format_claims(results: list[ClaimResult], markdown: bool = False) -> str:
    rows = []
    for r in results:
        c = r.comparison
        est = (f"{c.iqm_a[0]:.1f} → {c.iqm_b[0]:.1f}", f"{c.iqm_diff[0]:+.1f} [{c.iqm_diff[1]:+.1f}, "
               f"{c.iqm_diff[2]:+.1f}]", f"{c.p_b_better[0]:.2f} [{c.p_b_better[1]:.2f}, "
               f"{c.p_b_better[2]:.2f}]", str(min(len(c.a.seeds), len(c.b.seeds)))) if c else ("", "", "", "")
        status = r.status + (f" ({r.note})" if r.note else "")
        rows.append((r.claim.id, r.claim.text, r.claim.map or "all test maps", r.claim.metric, *est,
                     r.claim.paper or "", status))
    header = ("claim", "statement", "map", "metric", "IQM A → B", "IQM B - A [95 % CI]",
              "P(B better) [95 % CI]", "seeds", "paper", "verdict")
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
        lines += ["| " + " | ".join(str(v).replace("|", "/") for v in row) + " |" for row in rows]
        return "\n".join(lines)
    return RULE + "\n" + "\n".join(
        f"{row[0]}: {row[1]} [{row[2]}, {row[3]}]\n  IQM A → B {row[4]}; B - A "
        f"{row[5]}; P(B better) {row[6]}; seeds {row[7]}"
        + (f"; paper: {row[8]}" if row[8] else "") + f"\n  → {row[9]}" for row in rows)


def claims_json(results: list[ClaimResult]) -> str:
    return json.dumps([{"claim": asdict(r.claim), "status": r.status, "note": r.note,
                        "comparison": r.comparison.as_dict() if r.comparison else None}
                       for r in results], indent=2)
