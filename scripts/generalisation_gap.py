"""The generalisation gap per harbour of a cross-map suite (suites/generalization-world*.yaml).

    .venv/bin/python scripts/generalisation_gap.py RESULTS_DIR [--out gaps.csv] [--markdown]

For every agent x augmentation x training condition it takes, per seed, the RATD on the
training set — the train map itself, or for a ``mix`` the mean over its component maps (all
of which must be test maps) — and, per test map, that seed's test RATD; the gap is
**train-set RATD minus test-map RATD** (positive: worse on the unseen harbour), with its mean
over seeds and a 95 % percentile-bootstrap CI paired by seed (2,000 resamples, fixed seed:
``harness.runner.stats.bootstrap_mean_ci``). Maps of the training set get a gap too (for a
mix: how each component compares with the mix's mean). Writes a CSV with one row per agent
condition and test map; ``--markdown`` prints the table of docs/results.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from harness.runner.leaderboard import build_leaderboard  # noqa: E402
from harness.runner.stats import bootstrap_mean_ci  # noqa: E402

CONDITION = ["label", "augmentation", "train_map"]


def training_sets(results_dir: Path) -> dict[str, list[str]]:
    """Train-map label -> the maps it trains on (a mix: its components)."""
    out: dict[str, list[str]] = {}
    for path in sorted(results_dir.glob("cells/*/result.json")):
        cfg = json.loads(path.read_text())["config"]
        tm = cfg["train_map"]
        label = tm.get("label") or tm["name"]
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="CSV (default RESULTS/gaps.csv)")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    df = gaps(args.results)
    out = args.out or args.results / "gaps.csv"
    df.to_csv(out, index=False, float_format="%.4g")
    print(f"{len(df)} rows -> {out}")
    if args.markdown:
        for train in sorted(df["train_map"].unique()):
            print(f"\ntrained on {train}:\n")
            print(markdown(df, train))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
