"""Run a suite: lock the output directory, fingerprint the suite, run the cells on an executor,
record failures, rebuild the leaderboards."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.errors import ConfigError
from harness.runner.folder import (
    SUPERSEDED,
    FolderLock,
    apply_run_tags,
    cell_status,
    check_fingerprint,
    prepare_out_dir,
    remove_stale_tmp,
    resume_plan,
    supersede,
    write_failed,
)
from harness.runner.reference import refuse_reference
from harness.suite.cells import Cell, expand, run_order
from harness.suite.load import load_suite
from harness.suite.overrides import scale_suite
from harness.suite.schema import Suite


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


def duration(seconds: float) -> str:
    """``42s``, ``3m05s``, ``2h01m``."""
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m"


def _progress_printer(total: int) -> Callable[[str, dict[str, Any]], None]:
    """A bar over cells on a terminal, plain lines otherwise."""
    tty = sys.stderr.isatty()
    bar = None
    if tty:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="cell", dynamic_ncols=True, file=sys.stderr)
    state = {"done": 0, "t0": time.perf_counter()}

    def report(event: str, data: dict[str, Any]) -> None:
        if event == "cell_done":
            state["done"] += 1
            msg = f"{data['cell']} {data['status']}"
            if bar is not None:  # tqdm shows the run's elapsed time and ETA
                bar.update(1)
                bar.set_postfix_str(msg[-60:])
            else:  # a log line per cell, with the run's elapsed time and ETA
                done, elapsed = state["done"], time.perf_counter() - state["t0"]
                left = elapsed / done * (total - done)
                print(f"[{done}/{total}] {msg} ({duration(elapsed)} elapsed, ETA {duration(left)})",
                      file=sys.stderr, flush=True)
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
    # a local Ray's workers at the driver's priority: Ray's default (niceness 15) let any other
    # busy process take their CPU (cells ran 5x slower beside a two-job suite)
    kwargs: dict[str, Any] = ({"address": address} if address else
                              {"num_cpus": max(1, jobs), "_system_config": {"worker_niceness": 0}})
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


def prepare_suite(path: str | Path, scale: float | None = None,
                  seeds: list[int] | None = None) -> tuple[Suite, list[Cell], str]:
    """The suite file loaded and checked, ``--seeds``/``--scale`` applied, its cells and the
    text that fingerprints the run."""
    suite, text = load_suite(path)
    suite = apply_run_tags(suite, text)  # a results folder's suite.yaml replays its run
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
    with FolderLock(out):
        remove_stale_tmp(out)
        check_fingerprint(out, text, resume)
        todo, summary.skipped, summary.rerun_changed = resume_plan(out, cells) if resume else (cells, [], [])
        if summary.rerun_changed:
            for name, _ in summary.rerun_changed:
                supersede(out, name)
            if progress:
                name, changed = summary.rerun_changed[0]
                print(f"--resume: {len(summary.rerun_changed)} finished cell(s) ran with other "
                      f"hyper-parameters than their agent resolves to now (e.g. {name}: {changed}); "
                      f"they are rerun, their old results moved to {out / SUPERSEDED}/", flush=True)
        todo = run_order(todo, suite.seeds)
        report = _progress_printer(len(todo)) if progress else (lambda e, d: None)
        runner = (_run_local(todo, out, jobs, report, threads) if executor == "local"
                  else _run_ray(todo, out, jobs, ray_address, threads, started=ray_started))
        try:
            for cell, res in runner:
                status = res.get("status", "failed")
                if status != "ok" and cell_status(out, cell) is None:
                    write_failed(out, cell, res.get("error", "unknown error"))
                (summary.ran if status == "ok" else summary.failed).append(cell.dirname)
                report("cell_done", {"cell": cell.dirname, "status": status})
        finally:
            report("close", {})
            from harness.runner.leaderboard import write_tables
            from harness.runner.records import pack

            pack(out)  # the cells' per-plan records into the folder's one plans.parquet

            write_tables(out)
    summary.wall_s = time.perf_counter() - t0
    return summary
