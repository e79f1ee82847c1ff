"""``harness run --jobs N`` on this machine: cells in a pool of worker processes.

Workers die with the run (``PR_SET_PDEATHSIG``; no manager process), and a worker that dies
(``kill -9``, the out-of-memory killer) fails only the cell it held: Python's process pool
breaks as a whole when one worker dies and stops the others, so :func:`run_pool` finds the
dead worker by its exit code (killed by a signal other than the pool's own SIGTERM), reports
its cell failed, and runs the cells the other workers were interrupted in, and those not yet
started, in a fresh pool.
"""

from __future__ import annotations

import contextlib
import os
import queue as queue_mod
import signal
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

__all__ = ["run_pool"]

#: in a worker: the progress queue it inherited (set by :func:`_init_worker`)
_WORKER_EVENTS: Any = None


class _QueueProgress:
    """Picklable progress callback: workers put in-cell progress on the queue they inherited."""

    def __init__(self, events) -> None:
        self.events = events

    def __call__(self, data: dict[str, Any]) -> None:
        with contextlib.suppress(Exception):  # progress must never break a cell
            (self.events or _WORKER_EVENTS).put_nowait(data)


def _die_with_parent() -> None:
    """Linux: a worker gets SIGKILL when the `harness run` process dies, so a killed run never
    leaves workers behind that write into the output directory later."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def _init_worker(threads: int, environ: dict[str, str], events: Any = None,
                 parent_pid: int | None = None) -> None:
    global _WORKER_EVENTS
    _die_with_parent()
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)  # the parent died while this worker started, before the death signal was set
    _WORKER_EVENTS = events
    if events is not None:
        # exiting never waits to flush progress into the queue: the parent stops reading when
        # the last cell is done, and a worker killed while writing leaves the queue's lock
        # held (the other workers would then block at exit and the pool would never close)
        events.cancel_join_thread()
    os.environ.update(environ)
    from harness.agents.torch_settings import configure_torch

    # a dedicated training process: flush denormals process-wide *before* torch starts its
    # intra-op threads, so they inherit it (docs/agents.md, "Measured")
    configure_torch(num_threads=threads, flush_denormal=True)


def _pool_cell(cell: Any, out_dir: Path, relay: _QueueProgress) -> dict[str, Any]:
    """A cell in a worker: says which worker holds it, then runs it."""
    from harness.runner.cell import run_cell

    relay({"event": "cell_start", "pid": os.getpid(), "cell": cell.dirname})
    return run_cell(cell, out_dir, relay)


def _killed(exitcode: int | None) -> bool:
    """A worker that died by itself or by a signal (not the pool's SIGTERM on breaking)."""
    return exitcode is not None and exitcode not in (0, -signal.SIGTERM)


def _drain(events: Any, held: dict[int, str], report: Callable[[str, dict[str, Any]], None]) -> None:
    """Worker events so far: which worker holds which cell (``held``), in-cell progress."""
    while True:
        try:
            data = events.get_nowait()
        except (queue_mod.Empty, OSError, ValueError):
            return
        if data.get("event") == "cell_start":
            held[int(data["pid"])] = data["cell"]
        else:
            report("cell_progress", data)


def run_pool(cells: list[Any], out_dir: Path, jobs: int, threads: int,
             report: Callable[[str, dict[str, Any]], None]) -> Iterable[tuple[Any, dict[str, Any]]]:
    """``(cell, result)`` of every cell, run ``jobs`` at a time in spawned workers."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    remaining = list(cells)
    while remaining:
        # a plain queue inherited by the workers (no manager process: nothing of a run may
        # outlive it, and a manager survives a kill -9 of the parent)
        events = ctx.Queue()
        held: dict[int, str] = {}  # worker pid -> the cell it runs
        procs: dict[int, Any] = {}
        by_name = {c.dirname: c for c in remaining}
        finished: set[str] = set()
        broken = False
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker,
                                 initargs=(threads, dict(os.environ), events, os.getpid())) as pool:
            relay = _QueueProgress(None)
            pending: dict[Future, Any] = {pool.submit(_pool_cell, c, out_dir, relay): c
                                          for c in remaining}
            while pending and not broken:
                done, _ = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                procs.update(getattr(pool, "_processes", None) or {})
                _drain(events, held, report)
                for fut in done:
                    cell = pending.pop(fut)
                    try:
                        res = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        pending[fut] = cell  # decided below, with the others in flight
                        continue
                    except Exception as exc:  # noqa: BLE001 - a cell's own error is its result
                        res = {"status": "failed", "error": f"worker died: {exc!r}"}
                    finished.add(cell.dirname)
                    yield cell, res
        if not broken:
            return
        _drain(events, held, report)
        dead = {pid for pid, p in procs.items() if _killed(p.exitcode)}
        blamed = [held[pid] for pid in dead if pid in held and held[pid] not in finished]
        if not blamed:  # no worker to blame: fail what was in flight (the run always ends)
            blamed = [name for name in held.values() if name not in finished] or \
                [c.dirname for c in remaining if c.dirname not in finished]
        for name in blamed:
            codes = ", ".join(f"pid {pid} exit {procs[pid].exitcode}" for pid in dead if pid in procs)
            yield by_name[name], {"status": "failed",
                                  "error": f"worker died while running this cell ({codes or 'unknown'})"}
        done_names = finished | set(blamed)
        remaining = [c for c in remaining if c.dirname not in done_names]
