"""``harness verify DIR``: whether a results folder is what its suite and its records say.

A submission to a leaderboard is a results folder. :func:`verify` checks it against its own
suite, from the files alone and then by re-running a sample of its cells:

1. **suite** — ``suite.json`` holds the suite's text and its fingerprint, the two agree, and
   ``suite.yaml`` is that text;
2. **cells** — every ``result.json`` is readable, finished (``ok``) and a cell of that suite;
   the package versions and git commit it ran with are recorded;
3. **seeds** — every configuration (agent, augmentation, planners, maps, env setting) has
   the same seeds (a missing seed is named; a run may pick its seeds with ``--seeds``);
4. **tables** — ``leaderboard.csv``, ``summary.csv`` (and ``scenarios.csv``) equal, byte for
   byte, the tables rebuilt from the cells and the per-plan records;
5. **plans** — cells evaluated on the same plans (same test map, seed, env setting) record
   the same origins and destinations, plan for plan;
6. **re-evaluation** — ``rerun`` cells that can be re-evaluated (a classical agent, or a
   learner whose ``best.pt`` is in the folder) are evaluated again on their plans; each must
   reproduce its recorded outcomes exactly (the same CPU class) or its RATD within
   ``tolerance`` points.

It returns the problems found (one line each, the first is the verdict's reason) and what
was checked; the command prints one verdict line and exits 0 (verified) or 1 (rejected).
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

from harness.errors import HarnessError

__all__ = ["verify"]


def _suite_checks(out: Path, problems: list[str]) -> Any:
    from harness.runner.folder import fingerprint
    from harness.suite.load import load_suite

    rec_path = out / "suite.json"
    try:
        rec = json.loads(rec_path.read_text())
        text, fp = rec["suite"], rec["fingerprint"]
    except (OSError, ValueError, KeyError, TypeError):
        problems.append(f"{rec_path} is missing or unreadable: not a results folder of harness run")
        return None
    if fingerprint(text) != fp:
        problems.append("suite.json: the suite's text does not match its recorded fingerprint "
                        "(the suite was edited after the run)")
    yaml_path = out / "suite.yaml"
    if not yaml_path.is_file() or yaml_path.read_text() != text:
        problems.append("suite.yaml differs from the suite recorded in suite.json")
    try:
        return load_suite(yaml_path)[0] if yaml_path.is_file() else None
    except HarnessError as exc:
        problems.append(f"suite.yaml does not load: {exc}")
        return None


def _config_key(cell: Any) -> str:
    d = cell.key_dict()
    d.pop("seed")
    return json.dumps(d, sort_keys=True, default=str)


def _cells(out: Path, suite: Any, problems: list[str]) -> list[tuple[Any, dict[str, Any]]]:
    """(cell, result) of every finished cell, after the cells and seeds checks."""
    from harness.runner.results import read_result
    from harness.suite.cells import expand

    dirs = sorted((out / "cells").glob("*/")) if (out / "cells").is_dir() else []
    results = {d: read_result(d / "result.json") for d in dirs}
    if suite is not None:  # a run may pick its seeds (harness run --seeds): expand with them
        ran = {r["config"]["seed"] for r, _ in results.values()
               if r is not None and isinstance(r.get("config", {}).get("seed"), int)}
        suite = suite.model_copy(update={"seeds": sorted(set(suite.seeds) | ran)})
    by_dir = {c.dirname: c for c in expand(suite)} if suite is not None else {}
    found: list[tuple[Any, dict[str, Any]]] = []
    for cell_dir in dirs:
        res, problem = results[cell_dir]
        if res is None:
            problems.append(f"cells/{cell_dir.name}: {problem or 'no result.json'}")
            continue
        if res.get("status") != "ok":
            problems.append(f"cells/{cell_dir.name}: the cell failed ({res.get('error', '?')})")
            continue
        cell = by_dir.get(cell_dir.name)
        if cell is None or res.get("cell") != cell.key:
            problems.append(f"cells/{cell_dir.name}: not a cell of the folder's suite")
            continue
        missing = [k for k in ("version", "git_commit", "packages") if not res.get(k)]
        if missing:
            problems.append(f"cells/{cell_dir.name}: no {', '.join(missing)} recorded")
        found.append((cell, res))
    if not found:
        problems.append("no finished cell in the folder")
        return found
    seeds: dict[str, set[int]] = defaultdict(set)
    names: dict[str, str] = {}
    for cell, _ in found:
        k = _config_key(cell)
        seeds[k].add(cell.seed)
        names[k] = f"{cell.agent.display}/{cell.augmentation.name} on {cell.train_map.display}"
    every = set().union(*seeds.values())
    for k, s in seeds.items():
        if s != every:
            problems.append(f"missing seed(s) {sorted(every - s)} of {names[k]} "
                            f"(other configurations ran seeds {sorted(every)})")
    return found


def _tables(out: Path, problems: list[str]) -> None:
    from harness.runner.leaderboard import table_texts

    try:
        texts, _, _ = table_texts(out)
    except HarnessError as exc:
        problems.append(f"the tables cannot be rebuilt: {exc}")
        return
    for name, text in texts.items():
        path = out / name
        if not path.is_file():
            problems.append(f"{name} is missing")
            continue
        have = path.read_text().splitlines()
        want = text.splitlines()
        if have != want:
            row = next((i for i, (a, b) in enumerate(zip(have, want)) if a != b),
                       min(len(have), len(want)))
            problems.append(f"{name} differs from the table rebuilt from the cells' records "
                            f"(first at line {row + 1})")


def _plans(out: Path, found: list[tuple[Any, dict[str, Any]]], problems: list[str]) -> int:
    """Cells evaluated on the same plans record the same origins and destinations."""
    import numpy as np

    from harness.runner.cell import eval_seed
    from harness.runner.records import load_plans

    try:
        df = load_plans(out)
    except HarnessError as exc:
        problems.append(f"the per-plan records cannot be read: {exc}")
        return 0
    cells = {res["cell"]: cell for cell, res in found}
    groups: dict[tuple, list[str]] = defaultdict(list)
    for key, cell in cells.items():
        for tmap in cell.test_maps:
            groups[(tmap.display, eval_seed(cell, tmap, "evaluate"))].append(key)
    cols = ["origin_x", "origin_y", "destination_x", "destination_y"]
    by = {k: g.sort_values("plan") for k, g in df.groupby(["cell", "test_map"])}
    checked = 0
    for (tmap, _), keys in groups.items():
        frames = [(k, by.get((k, tmap))) for k in keys]
        frames = [(k, f) for k, f in frames if f is not None and len(f)]
        if len(frames) < 2:
            continue
        ref_key, ref = frames[0]
        for k, f in frames[1:]:
            n = min(len(ref), len(f))
            a, b = ref[cols].to_numpy()[:n], f[cols].to_numpy()[:n]
            bad = np.flatnonzero(~np.all(np.isclose(a, b, rtol=0, atol=1e-6), axis=1))
            checked += 1
            if bad.size:
                # the odd one out: the cell that disagrees with a third, else the later one
                odd = k
                if len(frames) > 2:
                    third = frames[2][1] if frames[1][0] == k else frames[1][1]
                    if np.allclose(third[cols].to_numpy()[:n], b, rtol=0, atol=1e-6):
                        odd = ref_key
                problems.append(f"plan {int(f['plan'].to_numpy()[bad[0]])} on {tmap} of cell "
                                f"{cells[odd].dirname} differs from the same plan of the cells "
                                "with its seed (a changed evaluation plan)")
                break
    return checked


def _rerun(out: Path, found: list[tuple[Any, dict[str, Any]]], n: int, tolerance: float,
           problems: list[str]) -> list[str]:
    """Re-evaluate up to ``n`` cells (spread over the agents); names of those re-run."""
    from harness.registry import get_registry
    from harness.runner.cell import eval_seed, kept_agent_env
    from harness.training.loop import evaluate

    able = []
    for cell, res in found:
        learns = get_registry().info("agent", cell.agent.name).capabilities.get("learns", False)
        if not learns or (out / "cells" / cell.dirname / "best.pt").is_file():
            able.append((cell, res))
    # one cell per agent first, then more: a sample that covers the leaderboard's rows
    seen: set[str] = set()
    order = [x for x in able if not (x[0].agent.display in seen or seen.add(x[0].agent.display))]
    order += [x for x in able if x not in order]
    done = []
    for cell, res in order[:max(n, 0)]:
        for tmap in cell.test_maps:
            rec = res["evaluation"].get(tmap.display)
            if rec is None:
                continue
            env, agent = kept_agent_env(cell, tmap, out / "cells" / cell.dirname)
            try:
                ev = evaluate(agent, env, plans=rec["plans"], seed=eval_seed(cell, tmap, "evaluate"))
            finally:
                env.close()
            same = dict(ev.plan_outcomes) == rec["outcomes"] and ev.ratd == rec["ratd"]
            if not same and (tolerance == 0 or abs(ev.ratd - rec["ratd"]) > tolerance):
                problems.append(f"cell {cell.dirname} re-evaluated on {tmap.display} gives RATD "
                                f"{ev.ratd:.1f} % {dict(ev.plan_outcomes)} where it recorded "
                                f"{rec['ratd']:.1f} % {rec['outcomes']}: its agent (checkpoint) or "
                                "plans do not reproduce")
        done.append(cell.dirname)
    return done


def verify(out_dir: str | Path, rerun: int = 2, tolerance: float = 0.0) -> dict[str, Any]:
    """Check the results folder ``out_dir`` (module docstring). Returns ``{"problems": [...],
    "cells": n, "seeds": [...], "plan_pairs": n, "rerun": [...]}``; no problem: verified."""
    out = Path(out_dir)
    if not out.is_dir():
        raise HarnessError(f"{out} is not a folder; give the --out DIR of a harness run")
    problems: list[str] = []
    suite = _suite_checks(out, problems)
    found = _cells(out, suite, problems)
    _tables(out, problems)
    pairs = _plans(out, found, problems) if found else 0
    reran = _rerun(out, found, rerun, tolerance, problems) if found and not problems else []
    return {"problems": problems, "cells": len(found),
            "seeds": sorted({c.seed for c, _ in found}), "plan_pairs": pairs, "rerun": reran}
