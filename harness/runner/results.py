"""The shape of a cell's ``result.json`` that the leaderboards read.

:func:`valid_result` is shared by the engine (``--resume`` reruns cells whose result is not
valid) and the leaderboard (it leaves them out); kept apart so that neither imports the other
for it.
"""

from __future__ import annotations

from typing import Any

__all__ = ["valid_result"]


def _has(mapping: Any, *keys: str) -> bool:
    return isinstance(mapping, dict) and all(k in mapping for k in keys)


def valid_result(res: Any) -> bool:
    """Whether a parsed result.json has the shape the leaderboards read (anything else is
    treated as missing: reported, and rerun by ``--resume``)."""
    if not isinstance(res, dict) or not isinstance(res.get("cell"), str):
        return False
    if res.get("status") != "ok":
        return res.get("status") == "failed"
    cfg, ev = res.get("config"), res.get("evaluation")
    if not (_has(cfg, "suite", "seed", "agent", "augmentation", "planners", "train_map")
            and _has(cfg["agent"], "display") and _has(cfg["augmentation"], "name")
            and _has(cfg["train_map"], "name") and _has(cfg["planners"], "planner", "simplifier")
            and isinstance(ev, dict)):
        return False
    for item in ev.values():
        if not _has(item, "plans", "successes") or not isinstance(item.get("outcomes", {}), dict):
            return False
        n, s = item["plans"], item["successes"]
        if isinstance(n, bool) or not isinstance(n, int) or not isinstance(s, int) or not 0 <= s <= n:
            return False
    return True
