"""The generalisation gap per harbour of a cross-map suite (suites/generalization-world*.yaml;
``harness gaps DIR``).

For every agent x augmentation x training condition it takes, per seed, the RATD on the
training set — the train map itself, or for a ``mix`` the mean over its component maps (all
of which must be test maps) — and, per test map, that seed's test RATD; the gap is
**train-set RATD minus test-map RATD** (positive: worse on the unseen harbour), with its mean
over seeds and a 95 % percentile-bootstrap CI paired by seed (2,000 resamples, fixed seed:
``harness.runner.stats.bootstrap_mean_ci``). Maps of the training set get a gap too (for a
mix: how each component compares with the mix's mean). :func:`gaps` is one row per agent
condition and test map (the command's CSV); :func:`markdown` and :func:`held_out_markdown`
the tables of docs/results.md, which :func:`write_doc` replaces between :data:`BEGIN` and
:data:`END`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from harness.errors import ConfigError
from harness.runner.leaderboard import build_leaderboard
from harness.runner.stats import bootstrap_mean_ci

__all__ = ["BEGIN", "END", "doc_block", "gaps", "held_out", "held_out_markdown", "markdown",
           "training_sets", "write_doc"]

CONDITION = ["label", "augmentation", "train_map"]


def training_sets(results_dir: Path) -> dict[str, list[str]]:
    """Train-map label -> the maps it trains on (a mix: its components). A damaged cell is
    left out here (the leaderboard warns about it)."""
    out: dict[str, list[str]] = {}
    for path in sorted(Path(results_dir).glob("cells/*/result.json")):
        try:
            tm = json.loads(path.read_text())["config"]["train_map"]
            label = tm.get("label") or tm["name"]
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue
        if tm["name"] == "mix":
            out[label] = list((tm.get("params") or {}).get("maps", []))
        else:
            out[label] = [label]
    return out


def gaps(results_dir: Path) -> pd.DataFrame:
    board = build_leaderboard(results_dir)
    sets = training_sets(results_dir)
    rows = []
    for key, part in board.groupby(CONDITION, sort=True):
        label, aug, train = key
        members = sets.get(train, [train])
        wide = part.pivot_table(index="seed", columns="test_map", values="ratd")
        if not set(members) <= set(wide.columns):
            continue  # the training set is not among the test maps: no gap
        train_ratd = wide[members].mean(axis=1)
        for test_map in wide.columns:
            both = wide[test_map].notna() & train_ratd.notna()
            diff = (train_ratd[both] - wide.loc[both, test_map]).to_numpy(float)
            mean, lo, hi = bootstrap_mean_ci(diff)
            rows.append({"label": label, "augmentation": aug, "train_map": train,
                         "training_set": "+".join(members), "test_map": test_map,
                         "seeds": int(both.sum()), "train_ratd": float(train_ratd[both].mean()),
                         "test_ratd": float(wide.loc[both, test_map].mean()),
                         "gap": mean, "gap_ci_low": lo, "gap_ci_high": hi,
                         "in_training_set": test_map in members})
    return pd.DataFrame(rows)


def held_out(results_dir: Path, reps: int = 2000, seed: int = 0) -> pd.DataFrame:
    """Per agent x augmentation: the mean RATD over the test maps that no training condition
    trained on, per training condition (mean over seeds, 95 % bootstrap CI over seeds), and
    the difference between the two conditions (independent bootstrap of the seed means)."""
    board = build_leaderboard(results_dir)
    sets = training_sets(results_dir)
    seen = {m for members in sets.values() for m in members}
    unseen = sorted(set(board["test_map"]) - seen)
    part = board[board["test_map"].isin(unseen)]
    rows = []
    rng = np.random.default_rng(seed)
    for (label, aug), grp in part.groupby(["label", "augmentation"], sort=True):
        per = {t: g.groupby("seed")["ratd"].mean().to_numpy(float)
               for t, g in grp.groupby("train_map", sort=True)}
        if len(per) < 2:
            continue
        (ta, xa), (tb, xb) = sorted(per.items())[:2]
        ma, la, ha = bootstrap_mean_ci(xa)
        mb, lb, hb = bootstrap_mean_ci(xb)
        diffs = (xb[rng.integers(0, len(xb), (reps, len(xb)))].mean(1)
                 - xa[rng.integers(0, len(xa), (reps, len(xa)))].mean(1))
        rows.append({"label": label, "augmentation": aug, "maps": len(unseen),
                     "a": ta, "a_ratd": ma, "a_low": la, "a_high": ha,
                     "b": tb, "b_ratd": mb, "b_low": lb, "b_high": hb, "b_minus_a": mb - ma,
                     "diff_low": float(np.quantile(diffs, 0.025)),
                     "diff_high": float(np.quantile(diffs, 0.975))})
    return pd.DataFrame(rows)


def held_out_markdown(df: pd.DataFrame) -> str:
    if df.empty:
        return "(no agent trained under two conditions)"
    a, b = df["a"].iloc[0], df["b"].iloc[0]
    head = f"| agent × augmentation | trained on {a} | trained on {b} | {b} − {a} |"
    lines = [head, "| --- | --- | --- | --- |"]
    for r in df.itertuples():
        name = f"`{r.label}`" + (" + SAR" if r.augmentation == "sar" else "")
        lines.append(f"| {name} | {r.a_ratd:.1f} [{r.a_low:.1f}, {r.a_high:.1f}] | "
                     f"{r.b_ratd:.1f} [{r.b_low:.1f}, {r.b_high:.1f}] | "
                     f"{r.b_minus_a:+.1f} [{r.diff_low:+.1f}, {r.diff_high:+.1f}] |")
    return "\n".join(lines)


def markdown(df: pd.DataFrame, train_map: str) -> str:
    """Test maps x learned conditions trained on ``train_map``: gap [CI] (test RATD)."""
    part = df[(df["train_map"] == train_map)]
    conds = sorted({(r.label, r.augmentation) for r in part.itertuples()},
                   key=lambda c: (c[0] == "greedy", c))
    head = ["test map"] + [f"`{a}`" + (" + SAR" if g == "sar" else "") for a, g in conds]
    lines = ["| " + " | ".join(head) + " |", "| " + " | ".join(["---"] * len(head)) + " |"]
    order = part.groupby("test_map")["test_ratd"].mean().sort_values(ascending=False).index
    for tm in order:
        cells = [tm + (" (train)" if part[part["test_map"] == tm]["in_training_set"].any() else "")]
        for a, g in conds:
            r = part[(part["label"] == a) & (part["augmentation"] == g) & (part["test_map"] == tm)]
            if r.empty:
                cells.append("—")
                continue
            r = r.iloc[0]
            cells.append(f"{r.gap:+.1f} [{r.gap_ci_low:+.1f}, {r.gap_ci_high:+.1f}] ({r.test_ratd:.1f})")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


BEGIN, END = "<!-- generalisation-gap:begin -->", "<!-- generalisation-gap:end -->"


def doc_block(results_dir: Path) -> str:
    """The tables of docs/results.md's cross-harbour section (between BEGIN and END)."""
    df = gaps(results_dir)
    if df.empty:
        raise ConfigError(f"{results_dir}: no agent condition has its training set among the test "
                          "maps, so there is no generalisation gap to tabulate")
    parts = [BEGIN]
    for train in sorted(df["train_map"].unique()):
        members = df[df["train_map"] == train]["training_set"].iloc[0]
        parts += ["", f"Trained on **{train}**" + (f" ({members.replace('+', ', ')})"
                                                   if members != train else "")
                  + ": gap = training-set RATD − test-map RATD, mean over seeds [95 % CI paired "
                  "by seed] (test-map RATD); maps sorted by mean test RATD.", "",
                  markdown(df, train)]
    parts += ["", "Held-out harbours (in no training set), mean RATD over them per seed, mean "
              "over seeds [95 % bootstrap CI]:", "", held_out_markdown(held_out(results_dir)),
              "", END]
    return "\n".join(parts)


def write_doc(results_dir: Path, doc: Path) -> bool:
    """Replace the block in ``doc``; True when it changed."""
    doc = Path(doc)
    text = doc.read_text()
    if BEGIN not in text or END not in text:
        raise ConfigError(f"{doc} has no {BEGIN} ... {END} block to replace")
    a, b = text.index(BEGIN), text.index(END) + len(END)
    new = text[:a] + doc_block(results_dir) + text[b:]
    if new != text:
        doc.write_text(new)
    return new != text
