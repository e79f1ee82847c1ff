"""Install a finished run as committed reference results (``harness reference install``).

:func:`install` checks that the run holds every cell its stored suite (with its ``--seeds`` /
``--scale``) expands to, each finished ``ok`` (else a :class:`HarnessError` naming how many
are missing and the ``harness run --resume`` that finishes them; nothing is written). Then it
builds the reference folder beside its destination — ``suite.json``, ``suite.yaml``, each
cell's ``result.json`` and the per-plan records (``plans.parquet``; no checkpoints or training logs), ``leaderboard.csv`` /
``summary.csv`` rebuilt from them, the figures of ``harness plot`` and the read-only
``.reference`` marker (:mod:`harness.runner.reference`) — and only then swaps it in for
``ROOT/NAME`` (the folder it replaces is removed; its ``README.md``, if any, is carried over
and named for review). The run folder is deleted unless ``keep``. Afterwards,
``python -m harness.runner.docs_tables`` brings the docs' tables up to date.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from harness.errors import HarnessError

__all__ = ["MARKER_TEXT", "finished_cells", "install"]

#: what the ``.reference`` marker of an installed folder says
MARKER_TEXT = (
    "Committed reference results: harness run, plot, leaderboard --write and report never write here.\n"
    "Run your own with `harness run SUITE --out DIR`; read this one with --out elsewhere.\n"
)


def run_cells(run: Path) -> list[str]:
    """The cell folder names of the run's suite, ``--seeds`` / ``--scale`` applied; a
    :class:`HarnessError` when ``run`` is not a results folder."""
    from harness.runner.folder import stored_suite_cells
    from harness.runner.results import read_suite_record

    if not (run / "suite.json").is_file() or not (run / "cells").is_dir():
        raise HarnessError(f"{run} is not a results folder of `harness run` (no suite.json or cells/)")
    text = read_suite_record(run)
    if text is None:
        raise HarnessError(f"{run}/suite.json is unreadable; rerun the suite into a new folder")
    return [cell.dirname for cell in stored_suite_cells(text)]


def run_progress(run: Path) -> tuple[list[str], list[str]]:
    """(:func:`run_cells`, those not finished: missing, failed, or with damaged per-plan
    records)."""
    from harness.runner.records import RecordsIndex
    from harness.runner.results import read_result

    names = run_cells(run)
    records = RecordsIndex(run)
    missing = []
    for name in names:
        res, _ = read_result(run / "cells" / name / "result.json")  # the readers' one schema
        if res is None or res.get("status") != "ok" or not records.has(res):
            missing.append(name)
    return names, missing


def finished_cells(run: Path) -> list[str]:
    """The cell folder names of a finished run; a :class:`HarnessError` when it is not one."""
    names, missing = run_progress(run)
    if missing:
        suite = run / "suite.yaml"
        raise HarnessError(f"{run}: {len(missing)} of {len(names)} cells are not finished (e.g. {missing[0]}); "
                           f"finish them with `harness run {suite} --resume --out {run}` first")
    return names


def install(run: Path, root: Path, name: str, keep: bool = False) -> Path:
    """Install finished run ``run`` as ``root/name``; returns that folder."""
    from harness.runner.folder import FolderLock
    from harness.runner.leaderboard import write_tables
    from harness.runner.plots import write_figures
    from harness.runner.records import RECORDS_NAME, pack
    from harness.runner.reference import REFERENCE_MARKER

    run, root = Path(run), Path(root)
    dest = root / name
    if run.resolve() == dest.resolve():
        raise HarnessError(f"{run} is already the reference folder; install a run from elsewhere")
    with FolderLock(run):  # refused while a `harness run` still writes there
        names = finished_cells(run)
        root.mkdir(parents=True, exist_ok=True)
        staging, old = root / f".{name}.installing", root / f".{name}.replaced"
        for leftover in (staging, old):
            if leftover.exists():
                shutil.rmtree(leftover)
        (staging / "cells").mkdir(parents=True)
        for f in ("suite.json", "suite.yaml"):
            if (run / f).is_file():
                shutil.copy2(run / f, staging / f)
        for cell in names:
            (staging / "cells" / cell).mkdir()
            for f in ("result.json", RECORDS_NAME):  # a cell's records not packed yet, if any
                if (run / "cells" / cell / f).is_file():
                    shutil.copy2(run / "cells" / cell / f, staging / "cells" / cell / f)
        if (run / RECORDS_NAME).is_file():
            shutil.copy2(run / RECORDS_NAME, staging / RECORDS_NAME)
        pack(staging)  # one plans.parquet with the rows of the installed cells only
        if (dest / "README.md").is_file():
            shutil.copy2(dest / "README.md", staging / "README.md")
            print(f"carried over {dest}/README.md: check that it describes this run")
        write_tables(staging)
        write_figures(staging)
        (staging / REFERENCE_MARKER).write_text(MARKER_TEXT)
        if dest.exists():
            dest.rename(old)
        staging.rename(dest)
        if old.exists():
            shutil.rmtree(old)
    if not keep:
        shutil.rmtree(run)
    print(f"installed {len(names)} cells into {dest}/{'' if keep else f'; removed {run}'}")
    return dest
