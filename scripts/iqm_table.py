"""Per-seed RATD, IQM and its 95 % bootstrap interval from a results folder's leaderboard.csv.

    .venv/bin/python scripts/iqm_table.py results/reference/defaults-halifax [--markdown]

Groups the leaderboard rows by (label, augmentation, train map, test map) and prints, for
each, the RATD of every seed, the interquartile mean (``harness.runner.stats.iqm``, rliable's
IQM) with a percentile-bootstrap 95 % interval over seeds (``bootstrap_iqm_ci``, 2,000
resamples, RNG seed 0), the mean, and how many seeds are above 40 %. Writes ``iqm.csv`` next
to the leaderboard.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from harness.runner.stats import bootstrap_iqm_ci  # noqa: E402

KEY = ("label", "augmentation", "train_map", "test_map")


def table(folder: Path) -> list[dict[str, object]]:
    rows = list(csv.DictReader((folder / "leaderboard.csv").open()))
    groups: dict[tuple[str, ...], dict[int, float]] = defaultdict(dict)
    for r in rows:
        groups[tuple(r[k] for k in KEY)][int(r["seed"])] = float(r["ratd"])
    out = []
    for key, by_seed in sorted(groups.items()):
        seeds = sorted(by_seed)
        vals = [by_seed[s] for s in seeds]
        point, lo, hi = bootstrap_iqm_ci(vals, n_boot=2000, seed=0)
        out.append({**dict(zip(KEY, key)), "seeds": " ".join(map(str, seeds)),
                    "ratd_per_seed": " ".join(f"{v:g}" for v in vals),
                    "iqm": round(point, 1), "iqm_ci_low": round(lo, 1), "iqm_ci_high": round(hi, 1),
                    "mean": round(sum(vals) / len(vals), 1),
                    "seeds_above_40": sum(v > 40 for v in vals), "n_seeds": len(vals)})
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folder", type=Path)
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    a = p.parse_args(argv)
    rows = table(a.folder)
    if not rows:
        print("no rows", file=sys.stderr)
        return 1
    with (a.folder / "iqm.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if a.markdown:
        print("| agent | aug | train | test | RATD per seed | IQM [95 % CI] | mean | seeds > 40 % |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for r in rows:
            print(f"| {r['label']} | {r['augmentation']} | {r['train_map']} | {r['test_map']} | "
                  f"{r['ratd_per_seed'].replace(' ', ' / ')} | **{r['iqm']}** [{r['iqm_ci_low']}, "
                  f"{r['iqm_ci_high']}] | {r['mean']} | {r['seeds_above_40']}/{r['n_seeds']} |")
    else:
        for r in rows:
            print(f"{r['label']:<14} {r['augmentation']:<5} {r['train_map']:<15} {r['test_map']:<15} "
                  f"seeds {r['ratd_per_seed']:<24} IQM {r['iqm']:5.1f} [{r['iqm_ci_low']:5.1f}, "
                  f"{r['iqm_ci_high']:5.1f}]  mean {r['mean']:5.1f}  >40 %: "
                  f"{r['seeds_above_40']}/{r['n_seeds']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
