"""Regenerate the claims tables of docs/results.md from the committed results.

Each block between ``<!-- claims: results/reference/NAME -->`` and ``<!-- /claims -->`` is
replaced by ``harness claims results/reference/NAME --markdown`` (the suite's claims file
under suites/). tests/test_docs.py fails when a block is not what this script writes.

    .venv/bin/python scripts/update_results_doc.py [--check]
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "results.md"
BLOCK = re.compile(r"(<!-- claims: (results/reference/[\w.-]+) -->\n)(.*?)(<!-- /claims -->)", re.S)


def claims_markdown(folder: str) -> str:
    from harness.runner.compare import (
        default_claims_file,
        evaluate_claims,
        format_claims,
        load_claims,
    )

    path = REPO / folder
    claims = load_claims(default_claims_file(path, REPO / "suites"))
    return format_claims(evaluate_claims(path, claims), markdown=True) + "\n"


def regenerate(text: str) -> str:
    return BLOCK.sub(lambda m: m.group(1) + claims_markdown(m.group(2)) + m.group(4), text)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the doc is not current")
    args = parser.parse_args()
    text = DOC.read_text()
    new = regenerate(text)
    if args.check:
        if new != text:
            print(f"{DOC} is out of date: run scripts/update_results_doc.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(new)
    print(f"{DOC}: {len(BLOCK.findall(new))} claims tables")
    return 0


if __name__ == "__main__":
    sys.exit(main())
