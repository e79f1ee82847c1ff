"""``harness results migrate DIR``: a results folder of the JSON layout (per-plan records
inside every ``result.json``, indented) rewritten in the Parquet layout
(:mod:`harness.runner.records`: one ``plans.parquet``, compact ``result.json``).

The folder is migrated as a copy beside it (files other than ``result.json`` hard-linked, so
checkpoints cost nothing), its tables rebuilt from the copy and compared with those rebuilt
from the original, and only then swapped in: a killed migration leaves the original whole,
one whose tables would differ changes nothing. Migrating a migrated folder changes nothing.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from harness.cache import atomic_write_text
from harness.errors import ConfigError, HarnessError

__all__ = ["MigrateSummary", "migrate"]


@dataclass
class MigrateSummary:
    folder: Path
    cells: int = 0  # result.json files rewritten
    rows: int = 0  # per-plan rows in plans.parquet
    bytes_before: int = 0
    bytes_after: int = 0


def _size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and p.suffix != ".pt")


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _migrate_cells(folder: Path) -> int:
    from harness.runner.records import write_cell_records
    from harness.runner.results import read_result

    n = 0
    for path in sorted(folder.glob("cells/*/result.json")):
        res, _ = read_result(path)
        if res is None:
            continue  # damaged: left as it is (the readers name it, --resume reruns it)
        text = path.read_text()
        if res.get("status") == "ok":
            write_cell_records(path.parent, res["cell"], res["evaluation"])
        compact = json.dumps(res, separators=(",", ":"), default=str)
        if compact != text:
            atomic_write_text(path, compact)
            n += 1
    return n


def migrate(folder: str | Path, allow_reference: bool = False) -> MigrateSummary:
    """Migrate ``folder`` in place (see the module); refused while a ``harness run`` holds
    its lock, and for a committed reference folder unless ``allow_reference``."""
    from harness.runner.folder import LOCK_NAME, FolderLock
    from harness.runner.leaderboard import table_texts
    from harness.runner.records import RECORDS_NAME, pack
    from harness.runner.reference import refuse_reference

    folder = Path(folder)
    if not (folder / "cells").is_dir():
        raise ConfigError(f"{folder} is not a results folder of `harness run` (no cells/ "
                          "folder); give the --out DIR of a run")
    if not allow_reference:
        refuse_reference(folder, fix="its storage is rewritten, its data unchanged, only with "
                                     "--allow-reference")
    summary = MigrateSummary(folder, bytes_before=_size(folder))
    work = folder.with_name(f".{folder.name}.migrating")
    old = folder.with_name(f".{folder.name}.replaced")
    with FolderLock(folder):  # refused while a run writes there
        for leftover in (work, old):
            if leftover.exists():
                shutil.rmtree(leftover)
        before, _, _ = table_texts(folder)
        shutil.copytree(folder, work, copy_function=_link_or_copy,
                        ignore=shutil.ignore_patterns(LOCK_NAME, "*.tmp"))
        try:
            summary.cells = _migrate_cells(work)
            summary.rows = pack(work)
            after, _, _ = table_texts(work)
            changed = [name for name in before if after.get(name) != before[name]]
            if changed:
                raise HarnessError(f"migrating {folder} would change {', '.join(changed)}; "
                                   "nothing was changed (please report this)")
            if summary.cells == 0 and not any(work.glob(f"cells/*/{RECORDS_NAME}")) and \
                    (work / RECORDS_NAME).exists() == (folder / RECORDS_NAME).exists():
                shutil.rmtree(work)  # already migrated
                summary.bytes_after = summary.bytes_before
                return summary
            folder.rename(old)
            work.rename(folder)
        except BaseException:
            with contextlib.suppress(OSError):
                if work.exists():
                    shutil.rmtree(work)
            raise
    shutil.rmtree(old)
    summary.bytes_after = _size(folder)
    return summary
