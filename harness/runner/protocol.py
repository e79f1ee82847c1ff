"""Protocol v1: frozen tracks a submission is checked against (``harness protocol``,
``harness verify DIR --track NAME``).

A **track** is a suite (``harness/runner/tracks/v1/<name>.yaml``) of which a submission may
change only the agents — their names, hyper-parameters and augmentations — and nothing else:
not the maps, the planner pair, the env settings, the budget, the evaluation plans or the
seeds. Its **hash** is the SHA-256 of the fixed part of the suite and of the content of its
evaluation plans: for every test map, seed and env setting, each plan's origin, destination
and planned path length, in order. A changed map, planner or plan sampler changes the plans,
and so the hash: ``PROTOCOL.json`` records each track's hash, and ``harness protocol check``
(a test, for the cheap tracks) recomputes it from the code by sailing ``greedy`` on every
plan — the plans depend on the seed, map and env only, never on the agent.

A results folder belongs to a track when its suite is the track's but for the agents, it ran
exactly the track's seeds, and the plans its cells recorded hash to the track's hash.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from harness.errors import ConfigError

__all__ = ["PROTOCOL_VERSION", "TRACKS_DIR", "check_folder", "generated_hash", "protocol_file",
           "recorded_hash", "track_names", "track_suite"]

PROTOCOL_VERSION = 1
TRACKS_DIR = Path(__file__).with_name("tracks") / f"v{PROTOCOL_VERSION}"
#: what a submission may not change: every suite field but these
_FREE = {"name", "agents", "augmentations"}
#: agent-entry fields that would change the task for that agent
_AGENT_FIXED = ("env", "train_env", "train_maps", "train")


def protocol_file() -> dict[str, Any]:
    return json.loads((TRACKS_DIR / "PROTOCOL.json").read_text())


def track_names() -> list[str]:
    return sorted(p.stem for p in TRACKS_DIR.glob("*.yaml"))


def track_suite(name: str):
    """The track's suite (a :class:`harness.suite.schema.Suite`) and its file."""
    from harness.suite.load import load_suite

    path = TRACKS_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"no track {name!r} in protocol v{PROTOCOL_VERSION}; tracks: "
                          f"{', '.join(track_names())}")
    return load_suite(path)[0], path


def _fixed(suite: Any) -> dict[str, Any]:
    d = suite.model_dump(mode="json", exclude_defaults=True)  # a new default keeps the hash
    return {k: v for k, v in sorted(d.items()) if k not in _FREE}


def _digest(fixed: dict[str, Any], plans: dict[str, list[list[float]]]) -> str:
    h = hashlib.sha256()
    h.update(json.dumps({"protocol": PROTOCOL_VERSION, "fixed": fixed}, sort_keys=True,
                        default=str).encode())
    for key in sorted(plans):
        h.update(key.encode())
        h.update(json.dumps(plans[key]).encode())
    return h.hexdigest()


def _row(ox, oy, dx, dy, planned, raw: bool = False) -> list[float]:
    """A plan as hashed, as ``plans.parquet`` keeps it: coordinates rounded to 6 decimals then
    float32 (``raw``: values straight from a plan, rounded here), the planned length to 6
    decimals."""
    import numpy as np

    pts = [float(np.float32(round(float(v), 6) if raw else v)) for v in (ox, oy, dx, dy)]
    ok = planned is not None and planned == planned  # NaN: not measured
    return pts + [round(float(planned), 6) if ok else None]


def _group(cell: Any, tmap: Any) -> str:
    return json.dumps({"map": tmap.display, "seed": cell.seed, "env": cell.env}, sort_keys=True,
                      default=str)


def recorded_hash(folder: str | Path) -> tuple[str, int]:
    """The hash of a results folder's suite and recorded plans (one cell per group)."""
    from harness.runner.records import load_plans
    from harness.runner.results import read_result
    from harness.suite.cells import expand
    from harness.suite.load import load_suite

    folder = Path(folder)
    suite = load_suite(folder / "suite.yaml")[0]
    df = load_plans(folder)
    cells = {c.key: c for c in expand(suite)}
    plans: dict[str, list[list[float]]] = {}
    for path in sorted((folder / "cells").glob("*/result.json")):
        res, _ = read_result(path)
        cell = cells.get((res or {}).get("cell"))
        if cell is None:
            continue
        for tmap in cell.test_maps:
            key = _group(cell, tmap)
            if key in plans:
                continue
            rows = df[(df["cell"] == cell.key) & (df["test_map"] == tmap.display)].sort_values("plan")
            plans[key] = [_row(r.origin_x, r.origin_y, r.destination_x, r.destination_y,
                               r.planned) for r in rows.itertuples()]
    return _digest(_fixed(suite), plans), len(plans)


def generated_hash(name: str) -> tuple[str, int]:
    """The track's hash from the code: ``greedy`` sails every evaluation plan."""
    from harness.runner.cell import eval_seed, kept_agent_env
    from harness.suite.cells import expand
    from harness.training.loop import evaluate

    suite, _ = track_suite(name)
    plans: dict[str, list[list[float]]] = {}
    for cell in expand(suite):
        if cell.agent.name != "greedy":
            continue
        for tmap in cell.test_maps:
            env, agent = kept_agent_env(cell, tmap, ".")
            try:
                scenarios = getattr(env, "scenarios", None)
                n = len(scenarios) if scenarios is not None else cell.evaluate.plans
                extra = {"record_plans": n} if scenarios is not None else {}
                ev = evaluate(agent, env, plans=n, seed=eval_seed(cell, tmap, "evaluate"), **extra)
            finally:
                env.close()
            plans[_group(cell, tmap)] = [_row(*r.origin, *r.destination, r.planned, raw=True)
                                         for r in ev.plan_records]
    return _digest(_fixed(suite), plans), len(plans)


def check_folder(folder: str | Path, name: str) -> list[str]:
    """Why ``folder`` does not belong to track ``name`` (empty: it does)."""
    from harness.suite.load import load_suite

    track, _ = track_suite(name)
    try:
        suite = load_suite(Path(folder) / "suite.yaml")[0]
    except Exception as exc:  # noqa: BLE001 - any unreadable suite is the one reason
        return [f"suite.yaml does not load ({exc})"]
    problems = []
    mine, theirs = _fixed(suite), _fixed(track)
    for k in sorted(set(mine) | set(theirs)):
        if mine.get(k) != theirs.get(k):
            problems.append(f"the suite's {k} is not the track's ({name} fixes it: "
                            f"{json.dumps(theirs.get(k), default=str)[:120]})")
    for a in suite.model_dump(mode="json")["agents"]:
        for f in _AGENT_FIXED:
            if a.get(f) not in (None, [], {}):
                problems.append(f"agent {a.get('label') or a['name']} sets {f}: a track fixes "
                                "it for every agent")
    if problems:
        return problems
    from harness.runner.results import read_result

    ran = set()
    for path in (Path(folder) / "cells").glob("*/result.json"):
        res, _ = read_result(path)
        if res is not None and res.get("status") == "ok":
            ran.add(res["config"]["seed"])
    if ran != set(track.seeds):
        return [f"the folder ran seeds {sorted(ran)}; the track's are {sorted(track.seeds)}"]
    want = protocol_file()["tracks"][name]["hash"]
    got, _ = recorded_hash(folder)
    if got != want:
        problems.append(f"the recorded evaluation plans hash to {got[:12]}, the track's are "
                        f"{want[:12]} (other plans, maps or planner than the track's)")
    return problems
