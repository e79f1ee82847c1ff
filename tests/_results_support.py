"""A results folder in the JSON layout of harness 0.x, made from one in the Parquet layout:
what `harness results migrate` reads, and the reader path the benchmarks compare with."""

from __future__ import annotations

import json
from pathlib import Path

from harness.runner.records import RECORDS_NAME, RecordsIndex, attach
from harness.runner.results import read_result


def to_json_layout(folder: Path) -> None:
    """Rewrite ``folder`` in place: per-plan records back in every (indented) result.json, no
    plans.parquet."""
    results = [read_result(p)[0] for p in sorted(folder.glob("cells/*/result.json"))]
    attach(results, RecordsIndex(folder))
    for res in results:
        for ev in res["evaluation"].values():
            ev.pop("recorded", None)
        (folder / "cells" / res["dirname"] / "result.json").write_text(json.dumps(res, indent=2))
    for p in [folder / RECORDS_NAME, *folder.glob(f"cells/*/{RECORDS_NAME}")]:
        p.unlink(missing_ok=True)
