"""What ``harness run``'s ``--scale`` and ``--seeds`` do to a suite (the folder's ``suite.json``
records both, so ``--resume`` and the report rebuild the same cells)."""

from __future__ import annotations

import re

from harness.errors import ConfigError
from harness.suite.cells import max_cells
from harness.suite.schema import Suite

__all__ = ["MAX_SCALE", "parse_seeds", "scale_suite"]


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
