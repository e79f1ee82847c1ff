"""The answer a results folder gives, first: per test map and condition, the best learned
agent and how it compares with the strongest baseline (the best of the agents that do not learn:
``random``, ``greedy``, ``avoid``), decided as ``harness compare`` decides (the IQM
difference's 95 % interval, :mod:`harness.runner.compare`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from harness.runner.compare import Comparison, Side, compare_sides
from harness.runner.plots import agent_key, as_text, natural_key, varying

__all__ = ["BASELINES", "Answer", "answers", "claims_of"]

#: agents that do not learn: the bars a learned agent must clear
BASELINES = ("random", "greedy", "avoid")


@dataclass
class Answer:
    condition: str  # the values of the factors the suite varies, e.g. "traffic synthetic:50"
    test_map: str
    best: str  # the learned agent key with the highest IQM RATD (any agent when none learns)
    baseline: str | None  # the strongest baseline's key (None: the suite has none)
    comparison: Comparison | None  # B = best, A = baseline; None when best is the baseline


def _side(part: pd.DataFrame, key: str, tmap: str) -> Side:
    rows = part[part["agent_key"] == key].sort_values("seed")
    return Side({"agent": key}, {}, [tmap], [int(s) for s in rows["seed"]],
                [[float(v)] for v in rows["ratd"]])


def answers(board: pd.DataFrame, summary: pd.DataFrame, reps: int = 2000) -> list[Answer]:
    """One :class:`Answer` per condition and test map of a folder's leaderboard."""
    board = board.assign(agent_key=agent_key(board), pair=board["planner"] + "+" + board["simplifier"])
    summary = summary.assign(agent_key=agent_key(summary),
                             pair=summary["planner"] + "+" + summary["simplifier"])
    blank = {"", "nan", "None", "<NA>"}  # a factor an agent does not set (e.g. greedy's velocity)
    text_of = {c: as_text(summary[c]) for c in varying(summary)}
    factors = [c for c, col in text_of.items() if col[~col.isin(blank)].nunique() > 1]
    out = []
    conds = (summary[factors].apply(as_text)[lambda d: ~d.isin(blank).any(axis=1)].drop_duplicates()
             if factors else pd.DataFrame([{}]))

    def matches(df: pd.DataFrame, cond: dict[str, str]) -> pd.Series:
        keep = pd.Series(True, index=df.index)
        for c, v in cond.items():
            col = as_text(df[c])
            keep &= (col == v) | col.isin(blank)
        return keep

    for (_, crow), tmap in ((c, m) for c in conds.iterrows() for m in sorted(set(summary["test_map"]))):
        cond = dict(crow)
        part = summary[(summary["test_map"] == tmap) & matches(summary, cond)]
        if part.empty:
            continue
        learned = part[~part["agent"].isin(BASELINES)]
        best = str((learned if len(learned) else part).sort_values(
            "ratd_iqm", ascending=False)["agent_key"].iloc[0])
        base = part[part["agent"].isin(BASELINES)].sort_values("ratd_iqm", ascending=False)
        baseline = str(base["agent_key"].iloc[0]) if len(base) else None
        cells = board[(board["test_map"] == tmap) & matches(board, cond)]
        comp = None
        if baseline is not None and baseline != best and \
                (cells["agent_key"] == best).any() and (cells["agent_key"] == baseline).any():
            comp = compare_sides(_side(cells, baseline, tmap), _side(cells, best, tmap), "ratd", reps=reps)
        text = ", ".join(f"{'train' if c == 'train_map' else c} {v}" for c, v in cond.items())
        out.append(Answer(text, tmap, best, baseline, comp))
    return sorted(out, key=lambda a: (natural_key(a.condition), a.test_map))


def claims_of(folder: Path, suites_dir: Path = Path("suites")) -> list[Any] | None:
    """The folder's claims decided (its suite's claims file under ``suites_dir``), or None
    when the suite has none."""
    from harness.errors import ConfigError
    from harness.runner.compare import default_claims_file, evaluate_claims, load_claims

    try:
        return evaluate_claims(folder, load_claims(default_claims_file(folder, suites_dir)))
    except ConfigError:
        return None
