"""A results folder's state: its lock, the suite's fingerprint, which cells are finished and
kept, superseded or failed, and what a run leaves behind (``*.tmp`` of interrupted writes)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from harness.cache import atomic_write_text
from harness.errors import ConfigError, HarnessError
from harness.runner.results import MAX_SUITE_RECORD_BYTES, read_result
from harness.suite.cells import Cell, expand
from harness.suite.overrides import parse_seeds, scale_suite
from harness.suite.schema import EvaluateSpec, Suite, TrainSpec

LOCK_NAME = ".harness.lock"


#: where ``--resume`` moves finished cells whose agent now resolves to other hyper-parameters
SUPERSEDED = "superseded"


def fingerprint(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def cell_status(out_dir: Path, cell: Cell) -> str | None:
    """``"ok"``, ``"failed"`` or ``None`` (missing / unreadable / not this run's: to be run)."""
    res = _read_result(out_dir, cell)
    return None if res is None else _status(res, cell, changed_hyperparameters(res, cell))


def _status(res: dict[str, Any], cell: Cell, changed: str | None) -> str | None:
    """:func:`cell_status` of a readable result whose hyper-parameter change is ``changed``."""
    cfg = res.get("config", {})
    if res.get("status") == "ok" and (_budget(TrainSpec, cfg.get("train")) != cell.train
                                      or _budget(EvaluateSpec, cfg.get("evaluate")) != cell.evaluate
                                      or changed is not None):
        return None  # other budgets (another --scale) or hyper-parameters: not this run's result
    return res.get("status")


def _read_result(out_dir: Path, cell: Cell, records: Any = None) -> dict[str, Any] | None:
    """The cell's result, or ``None`` when it is missing or damaged (harness.runner.results)
    or, given the folder's :class:`~harness.runner.records.RecordsIndex`, finished but without
    its per-plan records: ``--resume`` reruns the cell."""
    res, _ = read_result(out_dir / "cells" / cell.dirname / "result.json")
    if res is None or res.get("cell") != cell.key:
        return None
    if records is not None and res.get("status") == "ok" and not records.has(res):
        return None
    return res


def changed_hyperparameters(res: dict[str, Any], cell: Cell) -> str | None:
    """What differs between the hyper-parameters a finished cell ran with
    (``result.json["hyperparameters"]["values"]``) and those its agent resolves to now, e.g.
    ``"gamma 0.95 -> 0.85"`` after a preset table changed; ``None`` when they agree or cannot
    be compared (nothing recorded, an agent without a ``Config`` dataclass, a plugin that is
    gone). A field the result does not record (added to ``Config`` later) counts as having
    run at its ``Config`` default, as budgets do."""
    import dataclasses

    from harness.agents.config import resolve_config
    from harness.registry import get_registry

    hp = res.get("hyperparameters")
    stored = hp.get("values") if isinstance(hp, dict) else None
    if not isinstance(stored, dict) or not stored:
        return None
    try:
        cls = get_registry().get("agent", cell.agent.name)
        config_cls = getattr(cls, "Config", None)
        if config_cls is None or not dataclasses.is_dataclass(config_cls):
            return None
        family = hp.get("family") or ("grid" if cell.env_kind == "grid" else "nav")
        now = dataclasses.asdict(resolve_config(cls, family, cell.agent.params, "agent")[1])
        defaults = dataclasses.asdict(config_cls())
    except (HarnessError, TypeError, ValueError):
        return None  # cannot be resolved now: the run itself will say why

    def plain(value: Any) -> Any:  # tuples and the like as they read back from JSON
        return json.loads(json.dumps(value, default=str))

    diffs = [f"{name} {plain(stored.get(name, defaults.get(name)))!r} -> {plain(value)!r}"
             for name, value in now.items()
             if plain(stored.get(name, defaults.get(name))) != plain(value)]
    return ", ".join(diffs) if diffs else None


def supersede(out_dir: Path, dirname: str) -> Path:
    """Move a finished cell's folder to ``superseded/`` (numbered when one is there already),
    so that rerunning it loses no finished result."""
    import shutil

    from harness.runner.records import extract_cell

    dest_dir = out_dir / SUPERSEDED
    dest_dir.mkdir(exist_ok=True)
    dest, n = dest_dir / dirname, 1
    while dest.exists():
        n += 1
        dest = dest_dir / f"{dirname}.{n}"
    res, _ = read_result(out_dir / "cells" / dirname / "result.json")
    if res is not None:  # its packed per-plan rows go with it
        extract_cell(out_dir, dirname, res["cell"], out_dir / "cells" / dirname)
    shutil.move(str(out_dir / "cells" / dirname), str(dest))
    return dest


def _budget(model: type, stored: Any) -> Any:
    """A stored budget read through its model, so that a field added later takes its default
    (results written before ``n_envs`` existed ran one env); ``None`` when it does not parse."""
    try:
        return model.model_validate(stored)
    except ValidationError:
        return None


class FolderLock:
    """An exclusive, non-blocking lock on the output directory (a second run is refused)."""

    def __init__(self, out_dir: Path):
        import filelock

        self._lock = filelock.FileLock(str(out_dir / LOCK_NAME), timeout=0)
        self.out_dir = out_dir

    def __enter__(self) -> FolderLock:
        import filelock

        try:
            self._lock.acquire()
        except filelock.Timeout:
            raise HarnessError(f"another `harness run` is using {self.out_dir} (lock file "
                               f"{LOCK_NAME}); wait for it to finish or use --out DIR") from None
        return self

    def __exit__(self, *exc: object) -> None:
        self._lock.release()


def _same_content(old_text: Any, new_text: str) -> bool:
    """Whether a run of ``new_text`` may resume a folder of ``old_text``: the same YAML data
    and ``--scale`` tag (comments and layout may differ; :func:`prepare_suite` appends the
    tags as comment lines) and the same seeds or more. Adding seeds (``--seeds 0-9`` after
    ``--seeds 0-4``, or a longer ``seeds:`` list) leaves every finished cell what it was."""
    import yaml

    def content(text: str) -> tuple[Any, list[str], set[Any]]:
        lines = text.splitlines()
        data = yaml.safe_load(text)
        tagged = [ln[len("# --seeds "):] for ln in lines if ln.startswith("# --seeds ")]
        seeds = data.pop("seeds", [0]) if isinstance(data, dict) else None  # the default
        if tagged:
            seeds = [int(v) for v in tagged[-1].split(",")]
        scale = [ln for ln in lines if re.match(r"# --scale ", ln)]
        return data, scale, set(seeds if isinstance(seeds, list) else [seeds])

    if not isinstance(old_text, str):
        return False
    try:
        (old, old_scale, old_seeds), (new, new_scale, new_seeds) = content(old_text), content(new_text)
    except (yaml.YAMLError, ValueError, TypeError):
        return False
    return old == new and old_scale == new_scale and old_seeds <= new_seeds


def check_fingerprint(out_dir: Path, suite_text: str, resume: bool) -> None:
    verify_fingerprint(out_dir, suite_text, resume)
    fp = fingerprint(suite_text)
    atomic_write_text(out_dir / "suite.json", json.dumps({"fingerprint": fp, "suite": suite_text}, indent=2))
    atomic_write_text(out_dir / "suite.yaml", suite_text)


def verify_fingerprint(out_dir: Path, suite_text: str, resume: bool) -> None:
    """Refuse (``ConfigError``) a run into ``out_dir`` that would mix suites: another suite
    text, ``--scale`` or ``--seeds`` under ``resume``, or any results without it."""
    meta_path = out_dir / "suite.json"
    fp = fingerprint(suite_text)
    if meta_path.exists() or meta_path.is_symlink():
        from harness.files import read_json

        try:  # bounded: a suite.json linked to /dev/zero is damaged, not read to the end
            meta = read_json(meta_path, MAX_SUITE_RECORD_BYTES, "suite record")
        except HarnessError:
            meta = None  # damaged suite.json: rewritten below
        old = meta.get("fingerprint") if isinstance(meta, dict) else None
        has_results = any((out_dir / "cells").glob("*/result.json"))
        if resume and old not in (None, fp) and not _same_content((meta or {}).get("suite"),
                                                                  suite_text):
            raise ConfigError(f"the suite file, --scale or --seeds changed since the first run into {out_dir} "
                              "(fingerprint differs; only adding seeds resumes); restore them, or "
                              "run into a new --out DIR")
        if not resume and has_results:
            raise ConfigError(f"{out_dir} already holds results; use --resume to finish the "
                              "missing cells, or --out DIR for a fresh run")


def write_failed(out_dir: Path, cell: Cell, error: str) -> None:
    """A cell whose worker died wrote nothing: record it as failed so the summary says so."""
    path = out_dir / "cells" / cell.dirname / "result.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"cell": cell.key, "dirname": cell.dirname,
                                        "status": "failed", "error": error}, indent=2))


def prepare_out_dir(out: Path) -> None:
    """Create the output folder, or say in one line why it cannot be one."""
    for parent in [out, *out.parents]:
        if parent.exists() and not parent.is_dir():
            what = "is a file" if parent == out else f"is below the file {parent}"
            raise ConfigError(f"--out {out} {what}; give a folder path")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"cannot create the output folder {out}: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise ConfigError(f"the output folder {out} is not writable; `harness leaderboard` and "
                          "`harness report --out FILE` read it, or run into another --out DIR")


def remove_stale_tmp(out: Path) -> int:
    """Delete ``*.tmp`` files left by interrupted atomic writes (call with the lock held:
    no writer can be mid-write then)."""
    n = 0
    for tmp in [*out.glob("*.tmp"), *out.glob("cells/*/*.tmp")]:  # plans.parquet.tmp too
        with contextlib.suppress(OSError):
            tmp.unlink()
            n += 1
    return n


def apply_run_tags(suite: Suite, text: str) -> Suite:
    """``suite`` with the ``--seeds`` / ``--scale`` tags of ``text`` applied, in order (a
    run's stored suite text ends with them: :func:`prepare_suite` appends them as comment
    lines). A results folder's ``suite.yaml`` therefore replays the run it came from."""
    for line in text.splitlines():
        if m := re.fullmatch(r"# --seeds (\S+)", line):
            suite = suite.model_copy(update={"seeds": parse_seeds(m[1])})
        elif m := re.fullmatch(r"# --scale (\S+)", line):
            suite = scale_suite(suite, float(m[1]))
    return suite


def stored_suite_cells(text: str) -> list[Cell]:
    """The cells a run's stored suite text (``suite.json``'s ``suite``) expands to, with the
    ``--seeds`` / ``--scale`` it ran under: what a finished run holds."""
    from harness.suite.load import parse_suite

    return expand(apply_run_tags(parse_suite(text, "suite.json"), text))


def resume_plan(out: Path, cells: Sequence[Cell]) -> tuple[list[Cell], list[str], list[tuple[str, str]]]:
    """What ``--resume`` does with ``out``'s cells: (the cells to run, the names of the finished
    ones it keeps, (name, changed hyper-parameters) of finished ones it reruns because their
    agent resolves to other values now). Reads only."""
    from harness.runner.records import RecordsIndex

    todo: list[Cell] = []
    kept: list[str] = []
    rerun_changed: list[tuple[str, str]] = []
    records = RecordsIndex(out)
    for cell in cells:
        res = _read_result(out, cell, records)
        changed = changed_hyperparameters(res, cell) if res is not None else None
        if res is not None and _status(res, cell, changed) == "ok":
            kept.append(cell.dirname)
            continue
        if changed and res.get("status") == "ok":
            rerun_changed.append((cell.dirname, changed))
        todo.append(cell)
    return todo, kept, rerun_changed
