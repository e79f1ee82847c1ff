"""Regenerate the claims tables and the d_max table of docs/results.md (and README.md's
headline claims table) from the committed results.

    .venv/bin/python -m harness.runner.docs_tables [--check]     # in the checkout's root

Each block between ``<!-- claims: results/reference/NAME -->`` and ``<!-- /claims -->`` is
replaced by ``harness claims results/reference/NAME --markdown`` (the suite's claims file
under suites/); each block between ``<!-- dmax-table: results/reference/NAME -->`` and
``<!-- /dmax-table -->`` by a table of RATD against d_max: per label the IQM over seeds with
its 95 % stratified-bootstrap interval (summary.csv) and, for learning agents, the RATD of
each seed (leaderboard.csv); each block between ``<!-- dynamics-table: results/reference/NAME
-->`` and ``<!-- /dynamics-table -->`` by the RATD IQM [95 % CI] per vessel model x test map
(rows) and label (columns, in the suite's order); each block between ``<!-- iqm-table:
results/reference/NAME by=COL,COL -->`` and ``<!-- /iqm-table -->`` by the same table with
rows by those summary.csv columns; each block between ``<!-- metric-table: results/reference/NAME
by=COL,COL metrics=M,M -->`` and ``<!-- /metric-table -->`` by a row per group with each
metric's IQM [95 % CI]. tests/test_docs.py fails when a block is not
what this module writes. A maintainer's tool, so no ``harness`` sub-command; the
cross-harbour tables of the same page come from ``harness gaps ... --write-doc``.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from harness.errors import HarnessError

__all__ = ["BLOCK", "BRIEF_BLOCK", "CLI_BLOCK", "SCHEMA_BLOCK", "cli_markdown", "schema_markdown", "DMAX_BLOCK", "DOC", "DYN_BLOCK", "IQM_BLOCK", "METRIC_BLOCK", "PAGES", "metric_markdown", "RULES_BLOCK", "iqm_markdown", "rule_table_markdown", "main", "regenerate"]

#: the page, relative to the checkout's root
DOC = Path("docs") / "results.md"
BLOCK = re.compile(r"(<!-- claims: (results/reference/[\w.-]+) -->\n)(.*?)(<!-- /claims -->)", re.S)
DMAX_BLOCK = re.compile(r"(<!-- dmax-table: (results/reference/[\w.-]+) -->\n)(.*?)(<!-- /dmax-table -->)", re.S)
DYN_BLOCK = re.compile(r"(<!-- dynamics-table: (results/reference/[\w.-]+) -->\n)(.*?)(<!-- /dynamics-table -->)", re.S)
IQM_BLOCK = re.compile(r"(<!-- iqm-table: (results/reference/[\w.-]+) by=([\w,]+) -->\n)(.*?)(<!-- /iqm-table -->)", re.S)
METRIC_BLOCK = re.compile(r"(<!-- metric-table: (results/reference/[\w.-]+) by=([\w,]+) metrics=([\w,]+) -->\n)(.*?)(<!-- /metric-table -->)", re.S)
#: README.md's headline table: the claims of several folders, one short row each
BRIEF_BLOCK = re.compile(r"(<!-- claims-brief: ([\w./ -]+?) -->\n)(.*?)(<!-- /claims-brief -->)", re.S)
#: docs/reference/cli.md: every command's --help, generated from the parser
CLI_BLOCK = re.compile(r"(<!-- cli-help -->\n)(.*?)(<!-- /cli-help -->)", re.S)
#: docs/reference/suites.md: the suite file's fields, generated from its pydantic schema
RULES_BLOCK = re.compile(r"(<!-- rule-table -->\n)(.*?)(<!-- /rule-table -->)", re.S)
SCHEMA_BLOCK = re.compile(r"(<!-- suite-schema -->\n)(.*?)(<!-- /suite-schema -->)", re.S)
PAGES = (DOC, Path("README.md"), Path("docs") / "reference" / "cli.md",
         Path("docs") / "reference" / "suites.md", Path("docs") / "reference" / "colregs.md",
         Path("docs") / "agents.md", Path("docs") / "datasets.md")


def claims_markdown(folder: str, root: Path = Path(".")) -> str:
    """``harness claims ROOT/FOLDER --markdown`` with the suite's claims file under ROOT/suites."""
    from harness.runner.compare import (
        default_claims_file,
        evaluate_claims,
        format_claims,
        load_claims,
    )

    path = Path(root) / folder
    claims = load_claims(default_claims_file(path, Path(root) / "suites"))
    return format_claims(evaluate_claims(path, claims), markdown=True) + "\n"


def brief_markdown(folders: str, root: Path = Path(".")) -> str:
    """One table of the claims of every folder named (space-separated): the statement, the
    IQM difference B - A with its 95 % interval, the seeds and the verdict."""
    from harness.runner.compare import (
        FINAL_SEEDS,
        default_claims_file,
        evaluate_claims,
        load_claims,
    )

    lines = ["| claim | B - A, IQM RATD points [95 % CI] | seeds | verdict |", "| --- | --- | --- | --- |"]
    for folder in folders.split():
        path = Path(root) / folder
        for r in evaluate_claims(path, load_claims(default_claims_file(path, Path(root) / "suites"))):
            c = r.comparison
            diff = (f"{c.iqm_diff[0]:+.1f} [{c.iqm_diff[1]:+.1f}, {c.iqm_diff[2]:+.1f}]" if c else "")
            seeds = str(min(len(c.a.seeds), len(c.b.seeds))) if c else ""
            note = ""
            if r.status == "undecided" and c is not None and c.bound is not None:
                final = min(len(c.a.seeds), len(c.b.seeds)) >= FINAL_SEEDS
                note = f", within ±{c.bound:.1f}" + ("" if final else " so far")
            lines.append(f"| {r.claim.text.replace('|', '/')} | {diff} | {seeds} | **{r.status}**{note} |")
    return "\n".join(lines) + "\n"


def cli_markdown() -> str:
    """Every command's ``--help`` (100 columns wide), in the order ``harness --help`` lists them."""
    import argparse
    import os

    from harness.cli import build_parser

    def walk(parser: argparse.ArgumentParser, path: tuple[str, ...]):
        yield path, parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                seen: set[int] = set()
                for name, sub in action.choices.items():
                    if id(sub) not in seen:
                        seen.add(id(sub))
                        yield from walk(sub, (*path, name))

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        parts = []
        for path, parser in walk(build_parser(), ("harness",)):
            parts.append(f"### `{' '.join(path)}`\n\n```text\n{parser.format_help().rstrip()}\n```\n")
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(parts)


def rule_table_markdown() -> str:
    """harness.colregs.RULE_TABLE: every entry, its value and what it decides; then the
    settings of the rule-following targets (harness.reactive.ColregParams) with their
    defaults and the comment beside each in the source."""
    import inspect
    from dataclasses import fields

    from harness.colregs import RULE_TABLE, RULE_TABLE_DOC
    from harness.reactive import ColregParams

    lines = ["| entry | value | what it decides |", "| --- | --- | --- |"]
    for f in fields(RULE_TABLE):
        v = getattr(RULE_TABLE, f.name)
        lines.append(f"| `{f.name}` | `{v}` | {RULE_TABLE_DOC[f.name]} |")
    notes = {}
    for ln in inspect.getsource(ColregParams).splitlines():
        m = re.match(r"\s+(\w+): float = [^#]+# (.+)", ln)
        if m:
            notes[m.group(1)] = m.group(2).strip()
    lines += ["", "`traffic_behaviour_params` (the rule-following targets, "
              "`harness.reactive.ColregParams`):", "",
              "| setting | default | meaning |", "| --- | --- | --- |"]
    for f in fields(ColregParams):
        if f.name in ("domain_m", "horizon_s"):
            continue  # the env's risk_domain and risk_horizon
        lines.append(f"| `{f.name}` | `{f.default}` | {notes.get(f.name, '')} |")
    return "\n".join(lines) + "\n"


def schema_markdown() -> str:
    """One table per model of the suite file (``harness.suite.schema.Suite`` and what it
    holds): field, type, default and constraints, from the pydantic JSON schema."""
    import json

    from harness.suite.schema import Suite

    schema = Suite.model_json_schema()
    defs = schema.get("$defs", {})

    def kind(p: dict[str, Any]) -> str:
        if "$ref" in p:
            return p["$ref"].rsplit("/", 1)[-1]
        if "anyOf" in p:
            return " or ".join(kind(q) for q in p["anyOf"])
        if p.get("type") == "array":
            return f"list of {kind(p.get('items', {}))}"
        if p.get("type") == "object":
            return "mapping"
        return str(p.get("type", "any")).replace("null", "none")

    def limits(p: dict[str, Any]) -> str:
        keys = {"minItems": "at least {} items", "maxLength": "at most {} characters",
                "minimum": "≥ {}", "maximum": "≤ {}", "exclusiveMinimum": "> {}",
                "exclusiveMaximum": "< {}", "pattern": "matches `{}`", "enum": "one of {}"}
        out = [text.format(p[k]) for k, text in keys.items() if k in p]
        for q in p.get("anyOf", []):
            out += [text.format(q[k]) for k, text in keys.items() if k in q]
        return "; ".join(out)

    parts = []
    for title, model in [("Suite", schema), *sorted(defs.items())]:
        required = set(model.get("required", []))
        rows = ["| field | type | default | constraints |", "| --- | --- | --- | --- |"]
        for name, p in model.get("properties", {}).items():
            default = "required" if name in required else (
                f"`{json.dumps(p['default'])}`" if "default" in p else "")
            rows.append(f"| `{name}` | {kind(p)} | {default} | {limits(p).replace('|', '/')} |")
        parts.append(f"#### {title}\n\n" + "\n".join(rows) + "\n")
    return "\n".join(parts)


def dmax_markdown(folder: str, root: Path = Path(".")) -> str:
    """RATD against d_max: a row per d_max, per label (in the suite's order) the IQM [95 % CI]
    and, for agents that learn, the RATD of each seed."""
    import pandas as pd

    from harness.registry import get_registry

    path = Path(root) / folder
    board, summary = pd.read_csv(path / "leaderboard.csv"), pd.read_csv(path / "summary.csv")
    labels = suite_labels(path, board["label"])
    agent_of = dict(zip(board["label"], board["agent"]))
    reg = get_registry()
    learns = {lab: bool(reg.info("agent", agent_of[lab]).capabilities.get("learns", False))
              for lab in labels}
    seeds = sorted(board["seed"].unique())
    span = f"{seeds[0]} – {seeds[-1]}" if len(seeds) > 1 else f"{seeds[0]}"
    head = ["d_max"]
    for lab in labels:
        head.append(f"{lab} IQM [95 % CI]")
        if learns[lab]:
            head.append(f"{lab} per seed {span}")
    lines = ["| " + " | ".join(head) + " |",
             "| " + " | ".join("---:" if "IQM" in h or h == "d_max" else "---" for h in head) + " |"]
    for d_max in sorted(summary["d_max"].unique()):
        row = [f"{d_max:g}"]
        for lab in labels:
            s = summary[(summary["label"] == lab) & (summary["d_max"] == d_max)].iloc[0]
            row.append(f"{s.ratd_iqm:.1f} [{s.ratd_iqm_low:.1f}, {s.ratd_iqm_high:.1f}]")
            if learns[lab]:
                cells = board[(board["label"] == lab) & (board["d_max"] == d_max)].sort_values("seed")
                row.append(" / ".join(f"{v:g}" for v in cells["ratd"]))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def suite_labels(path: Path, labels: Any) -> list[str]:
    """The labels of a results folder in its suite's agent order."""
    import yaml

    suite = yaml.safe_load((path / "suite.yaml").read_text())
    order = [a.get("label") or a["name"] for a in suite.get("agents", [])]
    return sorted(dict.fromkeys(labels), key=lambda lab: order.index(lab) if lab in order else len(order))


def dynamics_markdown(folder: str, root: Path = Path(".")) -> str:
    """RATD IQM [95 % CI] per (vessel model, test map) row and label column (summary.csv)."""
    return iqm_markdown(folder, ("dynamics", "test_map"), root,
                        heads=("vessel model", "test map"), code_first=True)


def iqm_markdown(folder: str, by: Sequence[str], root: Path = Path("."), *,
                 heads: Sequence[str] | None = None, code_first: bool = False) -> str:
    """RATD IQM [95 % CI] over seeds per row of the summary.csv columns ``by`` and per label
    column, labels in the suite's order."""
    import pandas as pd

    path = Path(root) / folder
    summary = pd.read_csv(path / "summary.csv")
    missing = [c for c in by if c not in summary.columns]
    if missing:
        raise HarnessError(f"{folder}/summary.csv has no column(s) {missing} (iqm-table by=)")
    labels = suite_labels(path, summary["label"])
    # a column per label, or per label + augmentation where a label has several
    import yaml

    aug_order = list(yaml.safe_load((path / "suite.yaml").read_text()).get("augmentations") or [])
    augs = {lab: sorted(dict.fromkeys(summary.loc[summary["label"] == lab, "augmentation"]),
                        key=lambda a: aug_order.index(a) if a in aug_order else len(aug_order))
            for lab in labels}
    columns = [(lab, a) for lab in labels for a in (augs[lab] if len(augs[lab]) > 1 else [None])]
    names = [f"`{lab}`" if a is None else f"`{lab}` + {a}" for lab, a in columns]
    heads = list(heads or [c.replace("_", " ") for c in by])
    lines = ["| " + " | ".join(heads) + " | " + " | ".join(names) + " |",
             "| " + " | ".join("---" for _ in heads) + " | " + " | ".join("---" for _ in names) + " |"]
    for key, rows in summary.groupby(list(by), sort=True):
        key = key if isinstance(key, tuple) else (key,)
        row = [f"`{k}`" if code_first and i == 0 else str(k) for i, k in enumerate(key)]
        for lab, a in columns:
            hit = rows[(rows["label"] == lab) & ((rows["augmentation"] == a) if a else True)]
            if hit.empty:  # a label not tested on this row's setting
                row.append("—")
                continue
            r = hit.iloc[0]
            row.append(f"{r.ratd_iqm:.1f} [{r.ratd_iqm_low:.1f}, {r.ratd_iqm_high:.1f}]")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def metric_markdown(folder: str, by: Sequence[str], metrics: Sequence[str],
                    root: Path = Path(".")) -> str:
    """Per row of the summary.csv columns ``by``: each metric's IQM [95 % CI] over seeds
    (``METRIC_iqm`` columns; "—" where a metric is not measured) and the seeds."""
    import pandas as pd

    path = Path(root) / folder
    summary = pd.read_csv(path / "summary.csv")
    missing = [c for c in [*by, *(f"{m}_iqm" for m in metrics)] if c not in summary.columns]
    if missing:
        raise HarnessError(f"{folder}/summary.csv has no column(s) {missing} (metric-table)")
    labels = suite_labels(path, summary["label"]) if "label" in by else []
    order = {lab: i for i, lab in enumerate(labels)}
    rows = summary.sort_values(list(by), key=lambda c: c.map(order) if c.name == "label" else c,
                               kind="mergesort")
    lines = ["| " + " | ".join([*(c.replace("_", " ") for c in by), *metrics, "seeds"]) + " |",
             "| " + " | ".join(["---"] * len(by) + ["---:"] * (len(metrics) + 1)) + " |"]
    for _, r in rows.iterrows():
        cells = [str(r[c]) for c in by]
        for m in metrics:
            v, lo, hi = r[f"{m}_iqm"], r[f"{m}_iqm_low"], r[f"{m}_iqm_high"]
            cells.append("—" if pd.isna(v) else f"{v:.1f} [{lo:.1f}, {hi:.1f}]")
        cells.append(str(int(r["seeds"])))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def regenerate(text: str, root: Path = Path(".")) -> str:
    """``text`` (docs/results.md) with every generated block rewritten from the committed
    results under ``root`` (the checkout)."""
    text = BLOCK.sub(lambda m: m.group(1) + claims_markdown(m.group(2), root) + m.group(4), text)
    text = BRIEF_BLOCK.sub(lambda m: m.group(1) + brief_markdown(m.group(2), root) + m.group(4), text)
    if SCHEMA_BLOCK.search(text):
        text = SCHEMA_BLOCK.sub(lambda m: m.group(1) + schema_markdown() + m.group(3), text)
    if RULES_BLOCK.search(text):
        text = RULES_BLOCK.sub(lambda m: m.group(1) + rule_table_markdown() + m.group(3), text)
    if CLI_BLOCK.search(text):
        text = CLI_BLOCK.sub(lambda m: m.group(1) + cli_markdown() + m.group(3), text)
    text = DYN_BLOCK.sub(lambda m: m.group(1) + dynamics_markdown(m.group(2), root) + m.group(4), text)
    text = IQM_BLOCK.sub(lambda m: m.group(1) + iqm_markdown(m.group(2), m.group(3).split(","), root)
                         + m.group(5), text)
    text = METRIC_BLOCK.sub(lambda m: m.group(1) + metric_markdown(
        m.group(2), m.group(3).split(","), m.group(4).split(","), root) + m.group(6), text)
    return DMAX_BLOCK.sub(lambda m: m.group(1) + dmax_markdown(m.group(2), root) + m.group(4), text)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m harness.runner.docs_tables", description=__doc__.splitlines()[0],
        epilog="example: .venv/bin/python -m harness.runner.docs_tables --check")
    parser.add_argument("--check", action="store_true", help="exit 1 if the doc is not current")
    parser.add_argument("--root", type=Path, default=Path("."),
                        help="the checkout (default: the current folder)")
    args = parser.parse_args(argv)
    stale = []
    for page in PAGES:
        doc = args.root / page
        try:
            text = doc.read_text()
            new = regenerate(text, args.root)
        except HarnessError as exc:
            print(f"docs_tables: error: {exc}", file=sys.stderr)
            return 2
        except OSError as exc:  # run outside the checkout, or a results file missing
            print(f"docs_tables: error: {exc.strerror or exc}: {exc.filename} (run it in the "
                  "checkout's root, or give --root)", file=sys.stderr)
            return 2
        if args.check:
            if new != text:
                stale.append(str(doc))
            continue
        doc.write_text(new)
        print(f"{doc}: {len(BLOCK.findall(new)) + len(BRIEF_BLOCK.findall(new))} claims tables, "
              f"{len(DMAX_BLOCK.findall(new))} d_max table(s), "
              f"{len(DYN_BLOCK.findall(new))} vessel-model table(s)")
    if stale:
        print(f"{', '.join(stale)} out of date: run python -m harness.runner.docs_tables", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
