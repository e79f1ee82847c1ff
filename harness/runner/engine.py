"""Run a suite: lock the output directory, fingerprint the suite, run the cells on an executor,
record failures, rebuild the leaderboards."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from harness.cache import atomic_write_text
from harness.errors import ConfigError, HarnessError
from harness.runner.reference import refuse_reference
from harness.runner.results import MAX_SUITE_RECORD_BYTES, read_result
from harness.suite.cells import Cell, expand
from harness.suite.load import load_suite
from harness.suite.schema import EvaluateSpec, Suite, TrainSpec

LOCK_NAME = ".harness.lock"
#: where ``--resume`` moves finished cells whose agent now resolves to other hyper-parameters
SUPERSEDED = "superseded"


@dataclass
class RunSummary:
    out_dir: Path
    ran: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    #: finished cells that ``resume`` reruns because their agent now resolves to other
    #: hyper-parameters (a changed preset table or Config default): ``(dirname, what changed)``
    rerun_changed: list[tuple[str, str]] = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failed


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


def _read_result(out_dir: Path, cell: Cell) -> dict[str, Any] | None:
    res, _ = read_result(out_dir / "cells" / cell.dirname / "result.json")
    if res is None or res.get("cell") != cell.key:
        return None  # missing or damaged (harness.runner.results): --resume reruns the cell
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


def _supersede(out_dir: Path, dirname: str) -> Path:
    """Move a finished cell's folder to ``superseded/`` (numbered when one is there already),
    so that rerunning it loses no finished result."""
    import shutil

    dest_dir = out_dir / SUPERSEDED
    dest_dir.mkdir(exist_ok=True)
    dest, n = dest_dir / dirname, 1
    while dest.exists():
        n += 1
        dest = dest_dir / f"{dirname}.{n}"
    shutil.move(str(out_dir / "cells" / dirname), str(dest))
    return dest


def _budget(model: type, stored: Any) -> Any:
    """A stored budget read through its model, so that a field added later takes its default
    (results written before ``n_envs`` existed ran one env); ``None`` when it does not parse."""
    try:
        return model.model_validate(stored)
    except ValidationError:
        return None


class _Lock:
    """An exclusive, non-blocking lock on the output directory (a second run is refused)."""

    def __init__(self, out_dir: Path):
        import filelock

        self._lock = filelock.FileLock(str(out_dir / LOCK_NAME), timeout=0)
        self.out_dir = out_dir

    def __enter__(self) -> _Lock:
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
    """Whether two suite texts differ only in comments and layout (the same YAML data and the
    same ``--seeds`` / ``--scale`` tags that :func:`prepare_suite` appends as comment lines):
    editing a suite file's comments does not stop ``--resume``."""
    import yaml

    def content(text: str) -> tuple[Any, list[str]]:
        tags = [ln for ln in text.splitlines() if re.match(r"# --(seeds|scale) ", ln)]
        return yaml.safe_load(text), tags

    if not isinstance(old_text, str):
        return False
    try:
        return content(old_text) == content(new_text)
    except yaml.YAMLError:
        return False


def _check_fingerprint(out_dir: Path, suite_text: str, resume: bool) -> None:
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
                              "(fingerprint differs); restore them, or run into a new --out DIR")
        if not resume and has_results:
            raise ConfigError(f"{out_dir} already holds results; use --resume to finish the "
                              "missing cells, or --out DIR for a fresh run")


def _write_failed(out_dir: Path, cell: Cell, error: str) -> None:
    """A cell whose worker died wrote nothing: record it as failed so the summary says so."""
    path = out_dir / "cells" / cell.dirname / "result.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"cell": cell.key, "dirname": cell.dirname,
                                        "status": "failed", "error": error}, indent=2))


def _progress_printer(total: int) -> Callable[[str, dict[str, Any]], None]:
    """A bar over cells on a terminal, plain lines otherwise."""
    tty = sys.stderr.isatty()
    bar = None
    if tty:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="cell", dynamic_ncols=True, file=sys.stderr)
    state = {"done": 0}

    def report(event: str, data: dict[str, Any]) -> None:
        if event == "cell_done":
            state["done"] += 1
            msg = f"{data['cell']} {data['status']}"
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(msg[-60:])
            else:
                print(f"[{state['done']}/{total}] {msg}", file=sys.stderr, flush=True)
        elif event == "cell_progress":
            done, n_plans = data.get("done", 0), data.get("total", 0)
            eta = ""
            if done and n_plans and data.get("elapsed_s"):
                eta = f" ETA {data['elapsed_s'] / done * (n_plans - done):.0f}s"
            text = (f"{data['cell'][:40]} {data.get('phase', '')} {done}/{n_plans} plans "
                    f"RATD {data.get('ratd', float('nan')):.1f}%{eta}")
            if bar is not None:
                bar.set_postfix_str(text)
            elif done == n_plans:
                print(f"  {text}", file=sys.stderr, flush=True)
        elif event == "close" and bar is not None:
            bar.close()

    return report


#: torch threads per cell when neither --threads nor HARNESS_THREADS says: one, whatever the
#: jobs, cores or executor. torch's CPU kernels sum in a thread-count-dependent order, so a
#: seed reproduces its results bit for bit only at the same thread count (measured: dqn on the
#: grid, 60 plans, 1572 steps at 1 thread, 1692 at 2); a fixed default keeps `--jobs 1`,
#: `--jobs 2` and Ray on the same leaderboard.
DEFAULT_THREADS = 1
#: the most torch threads per cell and parallel cells (``--threads``, ``HARNESS_THREADS``,
#: ``--jobs``): each thread and each worker process costs memory whatever the cores
MAX_THREADS = 256
MAX_JOBS = 256


def check_jobs(jobs: int | None) -> int | None:
    """``--jobs`` in ``[1, MAX_JOBS]`` (or ``None``); :class:`ConfigError` otherwise."""
    if jobs is not None and not 1 <= jobs <= MAX_JOBS:
        raise ConfigError(f"--jobs must be in [1, {MAX_JOBS}], got {jobs}")
    return jobs


def resolve_threads(jobs: int, threads: int | None = None) -> int:
    """Torch intra-op threads per training process: ``threads``, else ``HARNESS_THREADS``,
    else :data:`DEFAULT_THREADS` (``jobs`` is not used: results must not depend on it)."""
    if threads is None and os.environ.get("HARNESS_THREADS", "").strip():
        raw = os.environ["HARNESS_THREADS"].strip()
        try:
            threads = int(raw)
        except ValueError:
            raise ConfigError(f"HARNESS_THREADS must be a positive integer, got {raw!r}") from None
    if threads is not None:
        if not 1 <= threads <= MAX_THREADS:
            raise ConfigError(f"--threads (HARNESS_THREADS) must be in [1, {MAX_THREADS}], got "
                              f"{threads}")
        return int(threads)
    return DEFAULT_THREADS


def _run_local(cells: list[Cell], out_dir: Path, jobs: int,
               report: Callable[[str, dict[str, Any]], None],
               threads: int | None = None) -> Iterable[tuple[Cell, dict[str, Any]]]:
    from harness.runner.cell import run_cell

    if jobs <= 1:
        import torch

        before = torch.get_num_threads()
        if threads is not None:  # in this process: set for the run, then restored
            torch.set_num_threads(threads)
        try:
            for cell in cells:
                yield cell, run_cell(cell, out_dir, progress=lambda d: report("cell_progress", d))
        finally:
            torch.set_num_threads(before)
        return
    from harness.runner.pool import run_pool

    yield from run_pool(cells, out_dir, jobs, resolve_threads(jobs, threads), report)


def _ray_cell(cell: Cell, out_dir: str, threads: int) -> dict[str, Any]:
    """A cell in a Ray worker, at the run's torch thread count."""
    from harness.agents.torch_settings import configure_torch
    from harness.runner.cell import run_cell

    configure_torch(num_threads=threads)
    return run_cell(cell, out_dir)


def start_ray(jobs: int, address: str | None) -> bool:
    """Connect to (``address``) or start a local Ray; ``True`` when this call started it (the
    run shuts it down). A Ray that is missing or cannot start is one :class:`ConfigError`,
    raised before the output folder is touched."""
    try:
        import ray
    except ImportError:
        raise ConfigError("--executor ray needs Ray: pip install 'vessel-harness[ray]'") from None
    if ray.is_initialized():
        return False
    kwargs: dict[str, Any] = {"address": address} if address else {"num_cpus": max(1, jobs)}
    try:
        ray.init(ignore_reinit_error=True, include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {k: v for k, v in os.environ.items()
                                           if k.startswith("HARNESS_")}}, **kwargs)
    except Exception as exc:  # noqa: BLE001 - Ray raises many types (ConnectionError, RuntimeError, ...)
        where = f"the cluster at --ray-address {address}" if address else "a local Ray"
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise ConfigError(f"--executor ray: could not start {where} ({type(exc).__name__}: "
                          f"{reason}); use --executor local, or check the address") from None
    return True


def _run_ray(cells: list[Cell], out_dir: Path, jobs: int, address: str | None,
             threads: int = DEFAULT_THREADS, started: bool | None = None
             ) -> Iterable[tuple[Cell, dict[str, Any]]]:
    import ray

    if started is None:
        started = start_ray(jobs, address)
    try:
        remote = ray.remote(num_cpus=threads)(_ray_cell)
        refs = {remote.remote(c, str(out_dir), threads): c for c in cells}
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            cell = refs[ready[0]]
            try:
                yield cell, ray.get(ready[0])
            except Exception as exc:
                yield cell, {"status": "failed", "error": f"ray task failed: {exc!r}"}
    finally:
        if started:
            ray.shutdown()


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
    for tmp in [*out.glob("*.tmp"), *out.glob("cells/*/*.tmp")]:
        with contextlib.suppress(OSError):
            tmp.unlink()
            n += 1
    return n


#: largest --scale (budgets still respect the suite limits after scaling)
MAX_SCALE = 1_000.0


def scale_suite(suite: Suite, scale: float) -> Suite:
    """The suite with every plan and batch count multiplied by ``scale`` (each at least 1),
    agents' own ``train`` budgets included."""
    import math

    from harness.suite.schema import MAX_BATCHES, MAX_PLANS

    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and 0 < scale <= MAX_SCALE):
        raise ConfigError(f"--scale must be a finite number in (0, {MAX_SCALE:g}], got {scale!r}")

    def sc(model, fields=("batches", "plans", "test_plans")):
        counts = {k: max(1, round(v * scale)) for k in fields if (v := getattr(model, k)) is not None}
        for k, v in counts.items():
            limit = MAX_BATCHES if k == "batches" else MAX_PLANS
            if v > limit:
                raise ConfigError(f"--scale {scale:g} makes {k} {v:,}, above the limit of {limit:,}")
        return model.model_copy(update=counts)

    agents = [a if a.train is None else a.model_copy(update={"train": sc(a.train)})
              for a in suite.agents]
    return suite.model_copy(update={"train": sc(suite.train), "evaluate": sc(suite.evaluate, ("plans",)),
                                    "agents": agents})


def parse_seeds(text: str) -> list[int]:
    """``--seeds`` syntax: comma-separated seeds and inclusive ranges, e.g. ``0-4`` or
    ``0,2,7-9``. The count is checked against the cell limit before any range is expanded
    (``0-1000000`` is one line, not a minute of work), and repeats are found in linear time."""
    from harness.suite.cells import max_cells

    ranges: list[tuple[int, int]] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d{1,18})(?:-(\d{1,18}))?", part)
        if not m or (m[2] is not None and int(m[2]) < int(m[1])):
            raise ConfigError(f"--seeds {text!r}: {part!r} is not a seed or a range like 0-4; "
                              "give non-negative integers, e.g. --seeds 0-4 or --seeds 0,3,5")
        ranges.append((int(m[1]), int(m[2] or m[1])))
    count = sum(hi - lo + 1 for lo, hi in ranges)
    if count > max_cells():
        raise ConfigError(f"--seeds {text[:60]!r} lists {count:,} seeds, more than the limit of "
                          f"{max_cells():,} cells of a run; give fewer seeds (HARNESS_MAX_CELLS "
                          "raises the limit)")
    seeds: list[int] = []
    seen: set[int] = set()
    for lo, hi in ranges:
        for seed in range(lo, hi + 1):
            if seed in seen:
                raise ConfigError(f"--seeds {text[:60]!r} lists seed {seed} twice")
            seen.add(seed)
            seeds.append(seed)
    return seeds


def prepare_suite(path: str | Path, scale: float | None = None,
                  seeds: list[int] | None = None) -> tuple[Suite, list[Cell], str]:
    """The suite file loaded and checked, ``--seeds``/``--scale`` applied, its cells and the
    text that fingerprints the run."""
    suite, text = load_suite(path)
    if seeds is not None:
        if not seeds:
            raise ConfigError("--seeds needs at least one seed, e.g. --seeds 0-4")
        suite = suite.model_copy(update={"seeds": list(seeds)})
        text += f"\n# --seeds {','.join(map(str, seeds))}\n"
        from harness.suite.cells import count_cells, max_cells

        if count_cells(suite) > max_cells():  # counted before any cell is built
            raise ConfigError(f"--seeds makes the suite {count_cells(suite):,} cells, more than "
                              f"the limit of {max_cells():,}; give fewer seeds, or raise the "
                              "limit with HARNESS_MAX_CELLS")
    if scale is not None and scale != 1:
        suite = scale_suite(suite, scale)
        text += f"\n# --scale {scale}\n"
    cells = expand(suite)
    from harness.suite.cells import max_total_plans, total_plans

    if total_plans(cells) > max_total_plans():
        raise ConfigError(f"--scale {scale} makes {total_plans(cells):,} plans in all, more than "
                          f"the limit of {max_total_plans():,} (HARNESS_MAX_PLANS raises it)")
    return suite, cells, text


def stored_suite_cells(text: str) -> list[Cell]:
    """The cells a run's stored suite text (``suite.json``'s ``suite``) expands to, with the
    ``--seeds`` / ``--scale`` it ran under (:func:`prepare_suite` appends them as comment
    lines): what a finished run holds."""
    from harness.suite.load import parse_suite

    suite = parse_suite(text, "suite.json")
    for line in text.splitlines():
        if m := re.fullmatch(r"# --seeds (\S+)", line):
            suite = suite.model_copy(update={"seeds": parse_seeds(m[1])})
        elif m := re.fullmatch(r"# --scale (\S+)", line):
            suite = scale_suite(suite, float(m[1]))
    return expand(suite)


def resume_plan(out: Path, cells: Sequence[Cell]) -> tuple[list[Cell], list[str], list[tuple[str, str]]]:
    """What ``--resume`` does with ``out``'s cells: (the cells to run, the names of the finished
    ones it keeps, (name, changed hyper-parameters) of finished ones it reruns because their
    agent resolves to other values now). Reads only."""
    todo: list[Cell] = []
    kept: list[str] = []
    rerun_changed: list[tuple[str, str]] = []
    for cell in cells:
        res = _read_result(out, cell)
        changed = changed_hyperparameters(res, cell) if res is not None else None
        if res is not None and _status(res, cell, changed) == "ok":
            kept.append(cell.dirname)
            continue
        if changed and res.get("status") == "ok":
            rerun_changed.append((cell.dirname, changed))
        todo.append(cell)
    return todo, kept, rerun_changed


def run_suite(path: str | Path, out_dir: str | Path | None = None, resume: bool = False,
              jobs: int | None = None, executor: str = "local", ray_address: str | None = None,
              progress: bool = True, scale: float | None = None,
              threads: int | None = None, seeds: list[int] | None = None) -> RunSummary:
    """Run every cell of a suite file (only missing / failed ones with ``resume``).

    ``resume`` keeps a finished cell only when it ran with this run's budgets and with the
    hyper-parameters its agent resolves to now (:func:`changed_hyperparameters`); one that ran
    with others (new defaults pulled since) is rerun and its old folder moved to
    ``superseded/``, listed in ``RunSummary.rerun_changed``.

    ``threads``: torch intra-op threads per cell (default ``HARNESS_THREADS``, else 1, for
    every executor and number of jobs). A seed's results are bit-identical only at the same
    thread count (float sums in another order): parallelise with ``jobs`` (cells are
    independent); more threads per cell speed up one cell and change its numbers, not their
    statistics. ``result.json`` records the count.

    ``scale`` multiplies the budgets (batches, plans, test plans, evaluation plans; each at
    least 1) for a try-out; it is part of the fingerprint that ``resume`` checks.

    ``seeds`` replaces the suite's seed list (e.g. five seeds of a one-seed try-out suite);
    cell folders do not depend on the list, so runs over seed subsets merge.
    """
    check_jobs(jobs)
    suite, cells, text = prepare_suite(path, scale=scale, seeds=seeds)
    if executor not in ("local", "ray"):
        raise ConfigError(f"unknown executor {executor!r}; use local or ray")
    out = Path(out_dir) if out_dir else Path("results") / suite.name
    refuse_reference(out, "--out DIR")
    threads = resolve_threads(jobs or min(len(cells), os.cpu_count() or 1), threads)
    jobs = jobs or min(len(cells), os.cpu_count() or 1)
    # Ray first: a cluster that cannot start leaves no output folder behind
    ray_started = start_ray(jobs, ray_address) if executor == "ray" else False
    try:
        prepare_out_dir(out)
    except BaseException:
        if ray_started:
            import ray

            ray.shutdown()
        raise
    summary = RunSummary(out)
    t0 = time.perf_counter()
    with _Lock(out):
        remove_stale_tmp(out)
        _check_fingerprint(out, text, resume)
        todo, summary.skipped, summary.rerun_changed = resume_plan(out, cells) if resume else (cells, [], [])
        if summary.rerun_changed:
            for name, _ in summary.rerun_changed:
                _supersede(out, name)
            if progress:
                name, changed = summary.rerun_changed[0]
                print(f"--resume: {len(summary.rerun_changed)} finished cell(s) ran with other "
                      f"hyper-parameters than their agent resolves to now (e.g. {name}: {changed}); "
                      f"they are rerun, their old results moved to {out / SUPERSEDED}/", flush=True)
        report = _progress_printer(len(todo)) if progress else (lambda e, d: None)
        runner = (_run_local(todo, out, jobs, report, threads) if executor == "local"
                  else _run_ray(todo, out, jobs, ray_address, threads, started=ray_started))
        try:
            for cell, res in runner:
                status = res.get("status", "failed")
                if status != "ok" and cell_status(out, cell) is None:
                    _write_failed(out, cell, res.get("error", "unknown error"))
                (summary.ran if status == "ok" else summary.failed).append(cell.dirname)
                report("cell_done", {"cell": cell.dirname, "status": status})
        finally:
            report("close", {})
            from harness.runner.leaderboard import write_tables

            write_tables(out)
    summary.wall_s = time.perf_counter() - t0
    return summary
