"""One cell: build the env, train the agent in batches keeping the best by test RATD, evaluate
it on every test map on the same fixed plans, write ``result.json`` atomically."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import platform
import shutil
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from harness.cache import atomic_write_text
from harness.errors import ConfigError
from harness.runner.provenance import cpu_info, git_commit, package_versions, plugin_versions
from harness.suite.cells import Cell
from harness.suite.checks import cell_action_type
from harness.suite.schema import PluginRef

Progress = Callable[[dict[str, Any]], None] | None


def stable_seed(*parts: Any) -> int:
    text = json.dumps(parts, sort_keys=True, default=str)
    return int(hashlib.sha256(text.encode()).hexdigest()[:8], 16) & 0x7FFFFFFF


def make_env(cell: Cell, map_ref: PluginRef, action_type: str, **overrides: Any):
    """The Gymnasium env of a cell on one map (VesselNav or GridWorld by the map's env kind);
    ``overrides`` (e.g. ``render_mode``) go to the env as they are."""
    import gymnasium

    from harness.envs import register_envs
    from harness.maps import map_components
    from harness.registry import get_registry
    from harness.scenarios import is_scenario_set

    register_envs()

    params = {k: v for k, v in cell.env_params().items() if k not in ("action_type", "kind")}
    nav = dict(planner=cell.planners.planner, planner_params=cell.planners.planner_params,
               simplifier=cell.planners.simplifier,
               simplifier_params=cell.planners.simplifier_params, action_type=action_type)
    if is_scenario_set(map_ref.name):  # a scenario set: one plan per scenario
        from harness.envs.nav.scenarios import ScenarioEnv
        from harness.scenarios import load_scenarios

        return ScenarioEnv(load_scenarios(map_ref.name, **map_ref.params),
                           {**params, **nav, **overrides})
    env_kind = get_registry().info("map", map_ref.name).capabilities["env_kind"]
    parts = map_components(map_ref.name, map_ref.params)
    if parts is not None:  # a mix: one env per map, plans handed out in turn
        from harness.envs.nav.mixed import MixedMapEnv
        from harness.suite.schema import MapRef

        envs = [make_env(cell, MapRef(name=n, params=p), action_type, **overrides) for n, p in parts]
        return MixedMapEnv(envs, [n for n, _ in parts])
    if env_kind == "grid":
        # a suite's real-map settings (d_max, obstacles, ...) do not apply to the grid-world;
        # anything else goes through, so a misspelt parameter still fails loudly
        params = {k: v for k, v in params.items() if k not in _nav_only_params()}
        return gymnasium.make("harness/GridWorld-v0", map=map_ref.name, map_params=map_ref.params,
                              **params, **overrides)
    return gymnasium.make("harness/VesselNav-v0", map=map_ref.name, map_params=map_ref.params,
                          **nav, **params, **overrides)



def kept_agent_env(cell: Cell, map_ref: PluginRef, cell_dir: str | Path, **overrides: Any):
    """The cell's env on ``map_ref`` (``overrides`` as for :func:`make_env`) and its agent as
    kept: ``best.pt`` of ``cell_dir`` loaded for a learning agent. Raises FileNotFoundError,
    naming the checkpoint, where it is missing (checkpoints are not committed with reference
    results); the env is closed then."""
    from harness.agents import make_agent
    from harness.agents.base import load_checkpoint
    from harness.registry import get_registry

    info = get_registry().info("agent", cell.agent.name)
    env = make_env(cell, map_ref, cell_action_type(cell, set(info.capabilities["action_types"])),
                   **overrides)
    try:
        agent = make_agent(cell.agent.name, env, seed=cell.cell_seed, **cell.agent.params)
        if info.capabilities.get("learns", False):
            ckpt = Path(cell_dir) / "best.pt"
            if not ckpt.is_file():
                raise FileNotFoundError(f"{ckpt} is missing (checkpoints are not committed with "
                                        "reference results); rerun the cell first")
            agent.load_state_dict(load_checkpoint(ckpt))
    except BaseException:
        env.close()
        raise
    return env, agent

def kept_cell(cell_dir: str | Path) -> tuple[Any, Any, str]:
    """``(env, agent, label)`` of a finished cell (``DIR/cells/<cell>``): its training map's env
    (one episode per plan on VesselNav) and its agent as kept (``best.pt`` for a learner), for
    :func:`harness.integrations.minari.export_dataset`."""
    from harness.errors import ConfigError
    from harness.runner.results import read_result
    from harness.suite.cells import expand
    from harness.suite.load import load_suite

    cell_dir = Path(cell_dir)
    res, problem = read_result(cell_dir / "result.json")
    if res is None or res.get("status") != "ok":
        raise ConfigError(f"{cell_dir}: not a finished cell ({problem or res.get('status')}); give "
                          "DIR/cells/<cell> of a harness run")
    suite = load_suite(cell_dir.parent.parent / "suite.yaml")[0]
    suite = suite.model_copy(update={"seeds": sorted({*suite.seeds, res["config"]["seed"]})})
    cell = next((c for c in expand(suite) if c.dirname == cell_dir.name), None)
    if cell is None:
        raise ConfigError(f"{cell_dir}: not a cell of its folder's suite")
    from harness.registry import get_registry

    nav = get_registry().info("map", cell.train_map.name).capabilities.get("env_kind") == "nav"
    try:  # VesselNav: one episode per plan, as export_dataset writes them
        env, agent = kept_agent_env(cell, cell.train_map, cell_dir, **({"episode": "plan"} if nav else {}))
    except FileNotFoundError as exc:
        raise ConfigError(str(exc)) from None
    return env, agent, f"{cell.agent.display} ({cell_dir.name})"


def _nav_only_params() -> set[str]:
    import inspect

    from harness.envs.grid_world import GridWorldEnv
    from harness.envs.nav.env import VesselNavEnv

    nav = set(inspect.signature(VesselNavEnv.__init__).parameters)
    grid = set(inspect.signature(GridWorldEnv.__init__).parameters)
    return nav - grid


def is_multi(cell: Cell) -> bool:
    """Whether the cell runs in the multi-vessel env (suite ``env: {kind: multi, ...}``)."""
    return cell.env_params().get("kind", "single") == "multi"


def make_multi_env(cell: Cell, map_ref: PluginRef, action_type: str):
    """The cell's ``harness/MultiVesselNav-v0`` (PettingZoo ParallelEnv) on one map."""
    from harness.envs import make_multi

    params = {k: v for k, v in cell.env_params().items() if k not in ("action_type", "kind")}
    return make_multi("harness/MultiVesselNav-v0", map=map_ref.name,
                      map_params=map_ref.params or None, planner=cell.planners.planner,
                      planner_params=cell.planners.planner_params or None,
                      simplifier=cell.planners.simplifier,
                      simplifier_params=cell.planners.simplifier_params or None,
                      action_type=action_type, **params)


def _config(cell: Cell, env_kind: str) -> dict[str, Any]:
    return {"suite": cell.suite, "agent": {**cell.agent.model_dump(), "display": cell.agent.display},
            "augmentation": cell.augmentation.model_dump(), "planners": cell.planners.model_dump(),
            "train_map": cell.train_map.model_dump(), "env": cell.env_params(), "env_kind": env_kind,
            "seed": cell.seed, "cell_seed": cell.cell_seed,
            "test_maps": [m.model_dump() for m in cell.test_maps],
            "train": cell.train.model_dump(), "evaluate": cell.evaluate.model_dump()}


def eval_seed(cell: Cell, map_ref: PluginRef, phase: str) -> int:
    """Plans for testing/evaluation depend on the seed, map and env setting — never on the agent,
    so every cell with the same seed is evaluated on the same plans."""
    # name and parameters only: a label does not change the plans
    return stable_seed(phase, cell.seed, {"name": map_ref.name, "params": map_ref.params}, cell.env)


def _same_spaces(train_env: Any, test_env: Any) -> None:
    """A train_env that changed the observation or action space would train an agent the
    evaluation cannot feed (the suite check refuses the settings known to; this catches the rest)."""
    for name in ("observation_space", "action_space"):
        a, b = getattr(train_env, name, None), getattr(test_env, name, None)
        if a != b:
            raise ConfigError(f"the agent's train_env changes the {name.replace('_', ' ')} "
                              f"({a} in training, {b} in evaluation); set that in `env` instead")


def _train_and_evaluate(cell: Cell, cell_dir: Path, progress: Progress) -> dict[str, Any]:

    from harness.agents import make_agent
    from harness.augment import make_augmentation
    from harness.registry import get_registry
    from harness.training.loop import RECORD_PLANS, evaluate, train

    reg = get_registry()
    agent_types = set(reg.info("agent", cell.agent.name).capabilities["action_types"])
    action_type = cell_action_type(cell, agent_types)
    if is_multi(cell):  # one shared network for every vessel of the multi-vessel env
        from harness.training.multi import evaluate_multi as evaluate
        from harness.training.multi import train_multi as train

        build_env = make_multi_env
    else:
        build_env = make_env
    train_cell = cell.for_training()  # the agent's train_env, if any, for training only
    env = build_env(train_cell, cell.train_map, action_type)
    test_env = build_env(cell, cell.train_map, action_type)
    if train_cell is not cell:
        _same_spaces(env, test_env)
    agent = make_agent(cell.agent.name, env.agent_env() if is_multi(cell) else env,
                       seed=cell.cell_seed, **cell.agent.params)
    augmentation = make_augmentation(cell.augmentation.name, **cell.augmentation.params)
    spec = cell.train
    total_plans = spec.batches * spec.plans
    curve: list[dict[str, Any]] = []
    log_rows: list[dict[str, Any]] = []
    best_ratd, best_state, steps = -1.0, None, 0
    test_seed = eval_seed(cell, cell.train_map, "test")

    def relay(phase: str):
        if progress is None:
            return None

        def forward(p) -> None:
            ratd = 100.0 * p.successes / p.plans_done if p.plans_done else float("nan")
            progress({"cell": cell.dirname, "phase": phase, "done": p.plans_done,
                      "total": p.plans_total, "ratd": ratd, "elapsed_s": p.elapsed_s})

        return forward

    envs = [env] + [build_env(train_cell, cell.train_map, action_type) for _ in range(spec.n_envs - 1)]
    if spec.n_envs > 1:  # vectorised acting: n_envs training envs, one batched forward pass
        from harness.training.vec import train_vectorised

        def train_batch(**kw: Any) -> Any:
            return train_vectorised(agent, envs, **kw)
    else:
        def train_batch(**kw: Any) -> Any:
            return train(agent, env, **kw)
    kept_batch = None
    if spec.keep_untrained:  # batch 0: the agent before training, on the same test plans
        te = evaluate(agent, test_env, plans=spec.test_plans, seed=test_seed, progress=relay("test"))
        best_ratd, best_state, kept_batch = te.ratd, agent.state_dict(), 0
        log_rows.append({"batch": 0, "train_plans": 0, "test_ratd": te.ratd, "steps": 0})
        _save_best(cell_dir, best_state)
    for batch in range(spec.batches):
        tr = train_batch(plans=spec.plans, augmentation=augmentation,
                         seed=stable_seed("train", cell.cell_seed, batch),
                         plan_offset=batch * spec.plans, total_plans=total_plans,
                         updates_per_step=spec.updates_per_step, progress=relay(f"train {batch + 1}"))
        steps += tr.steps
        te = evaluate(agent, test_env, plans=spec.test_plans, seed=test_seed, progress=relay("test"))
        curve.append({"batch": batch + 1, "train_plans": (batch + 1) * spec.plans,
                      "train_ratd": tr.ratd, "test_ratd": te.ratd, "steps": steps})
        log_rows.append({**curve[-1], "updates": tr.updates, "wall_s": round(tr.wall_s, 3),
                         "update_s": round(tr.update_s, 3),
                         **{f"train_{k}": v for k, v in tr.outcomes.items()}})
        if te.ratd > best_ratd:
            best_ratd, best_state, kept_batch = te.ratd, agent.state_dict(), batch + 1
            _save_best(cell_dir, best_state)
    if best_state is not None:
        agent.load_state_dict(best_state)
    evaluation = {}
    for tmap in cell.test_maps:
        same = tmap == cell.train_map and train_cell is cell  # else the evaluation's own env
        tenv = env if same else build_env(cell, tmap, action_type)
        scenarios = getattr(tenv, "scenarios", None)  # a scenario set: each scenario once
        plans = len(scenarios) if scenarios is not None else cell.evaluate.plans
        # a scenario set records every scenario (the multi-vessel evaluation has no records)
        extra = {"record_plans": max(plans, RECORD_PLANS)} if scenarios is not None else {}
        ev = evaluate(agent, tenv, plans=plans, seed=eval_seed(cell, tmap, "evaluate"),
                      progress=relay(f"eval {tmap.display}"), **extra)
        evaluation[tmap.display] = {"plans": ev.plans, "successes": ev.successes, "ratd": ev.ratd,
                                 "outcomes": dict(ev.plan_outcomes),
                                 "episode_outcomes": dict(ev.outcomes), "steps": ev.steps,
                                 "plan_records": plan_records_json(getattr(ev, "plan_records", []))}
        if getattr(ev, "risk", None) is not None:
            evaluation[tmap.display]["risk"] = ev.risk
        if scenarios is not None:
            evaluation[tmap.display]["scenarios"] = scenario_outcomes(scenarios, ev.plan_records)
        if tenv is not env:
            tenv.close()
    for e in envs:
        e.close()
    test_env.close()
    buf = io.StringIO()
    if log_rows:
        fields = sorted({k for row in log_rows for k in row}, key=lambda k: (k not in curve[0], k))
        writer = csv.DictWriter(buf, fieldnames=fields)
        writer.writeheader()
        writer.writerows(log_rows)
    atomic_write_text(cell_dir / "train_log.csv", buf.getvalue())
    if os.environ.get(TENSORBOARD_ENV):
        write_tensorboard(cell_dir.parent.parent / "tensorboard" / cell.dirname, log_rows)
    out = {"training_curve": curve, "best_test_ratd": best_ratd, "train_steps": steps,
           "evaluation": evaluation, "hyperparameters": agent_hyperparameters(agent)}
    if spec.keep_untrained:
        out["kept_batch"] = kept_batch  # 0: the untrained agent
    return out


def _save_best(cell_dir: Path, state: dict[str, Any]) -> None:
    import torch

    from harness.cache import atomic_write_bytes

    buf = io.BytesIO()
    torch.save(state, buf)
    atomic_write_bytes(cell_dir / "best.pt", buf.getvalue())


#: set (by ``harness run --tensorboard``): cells write TensorBoard events too
TENSORBOARD_ENV = "HARNESS_TENSORBOARD"


def check_tensorboard() -> None:
    """ConfigError naming the extra when TensorBoard's event writer cannot be imported."""
    try:
        from torch.utils.tensorboard import SummaryWriter  # noqa: F401
    except ImportError as exc:
        raise ConfigError("--tensorboard needs TensorBoard: pip install "
                          "'vessel-harness[tensorboard]' (or pip install tensorboard)") from exc


def write_tensorboard(log_dir: Path, rows: list[dict[str, Any]]) -> None:
    """The rows of ``train_log.csv`` as TensorBoard scalars (``ratd/train``, ``ratd/test``,
    and every other number under ``train/``), one step per training plan done; a rerun of the
    cell replaces its events."""
    from torch.utils.tensorboard import SummaryWriter

    if log_dir.exists():
        shutil.rmtree(log_dir)
    names = {"train_ratd": "ratd/train", "test_ratd": "ratd/test"}
    with SummaryWriter(log_dir=str(log_dir)) as w:
        for row in rows:
            step = int(row["train_plans"])
            for k, v in row.items():
                if k not in ("batch", "train_plans") and isinstance(v, (int, float)) \
                        and not isinstance(v, bool):
                    w.add_scalar(names.get(k, f"train/{k}"), float(v), step)


def agent_hyperparameters(agent: Any) -> dict[str, Any]:
    """The values the agent actually ran with (defaults and preset resolved), the preset, the
    map family whose preset row applied and the device its networks ran on (``device: auto``
    resolved)."""
    import dataclasses

    cfg = getattr(agent, "config", None)
    values = dataclasses.asdict(cfg) if dataclasses.is_dataclass(cfg) else {}
    out = {"preset": getattr(agent, "preset", None), "values": values}
    if getattr(agent, "family", None) is not None:  # the map family whose preset row applied
        out["family"] = agent.family
    if getattr(agent, "device", None) is not None:
        out["device"] = str(agent.device)
    return out


def plan_records_json(records: list[Any]) -> dict[str, Any]:
    """Per-plan records as columns (compact JSON): origin, destination, end, outcome, success."""
    def pts(name: str) -> list[list[float]]:
        return [[round(float(v), 6) for v in getattr(r, name)] for r in records]

    out = {"origin": pts("origin"), "destination": pts("destination"), "end": pts("end"),
           "outcome": [r.outcome for r in records], "success": [bool(r.success) for r in records],
           "steps": [int(r.steps) for r in records],
           "planned": [_num(r.planned) for r in records], "sailed": [_num(r.sailed) for r in records]}
    if records and all(getattr(r, "risk", None) is not None for r in records):
        # with moving traffic: the per-plan collision-risk metrics (harness.envs.nav.traffic)
        from harness.envs.nav.traffic import RISK_KEYS

        out["min_distance_m"] = [_num(r.risk["min_distance_m"]) for r in records]
        for key in RISK_KEYS[1:]:  # the counts and flags after the distance
            out[key] = [int(r.risk[key]) for r in records]
    return out


def scenario_outcomes(scenarios: list[Any], records: list[Any]) -> list[dict[str, Any]]:
    """Per scenario (in order): what it is, its outcome and its collision-risk metrics."""
    from harness.envs.nav.traffic import RISK_KEYS

    out = []
    for sc, rec in zip(scenarios, records):
        row = {**sc.summary(), "outcome": rec.outcome, "success": bool(rec.success),
               "steps": int(rec.steps)}
        if rec.risk is not None:
            row["min_distance_m"] = _num(rec.risk["min_distance_m"])
            row.update({k: int(rec.risk[k]) for k in RISK_KEYS[1:]})
            row["kinds"] = dict(rec.risk.get("kinds", {}))
        out.append(row)
    return out


def _num(value: float) -> float | None:
    return round(float(value), 6) if np.isfinite(value) else None


def run_cell(cell: Cell, out_dir: str | Path, progress: Progress = None) -> dict[str, Any]:
    """Run one cell and write its ``result.json`` (status ``ok`` or ``failed`` with traceback),
    compact, after its per-plan records (``plans.parquet``, :mod:`harness.runner.records`)."""
    from harness import __version__

    out_dir = Path(out_dir)
    cell_dir = out_dir / "cells" / cell.dirname
    cell_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    import torch

    base = {"cell": cell.key, "dirname": cell.dirname, "version": __version__,
            "git_commit": git_commit(), "python": platform.python_version(),
            "packages": package_versions(), "torch_threads": torch.get_num_threads(),
            "cpu": cpu_info()}
    try:
        base["config"] = _config(cell, cell.env_kind)
        base["plugins"] = plugin_versions(cell)
        result = {**base, "status": "ok", **_train_and_evaluate(cell, cell_dir, progress)}
    except Exception as exc:
        result = {**base, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                  "traceback": traceback.format_exc()}
    result["wall_s"] = time.perf_counter() - t0
    path = cell_dir / "result.json"
    if result["status"] != "ok":
        kept = _finished_elsewhere(path)
        if kept is not None:  # e.g. an orphaned worker of a killed run: never undo a finished cell
            return kept
    if result["status"] == "ok":  # the per-plan rows first: result.json counts them
        from harness.runner.records import write_cell_records

        write_cell_records(cell_dir, cell.key, result["evaluation"])
    atomic_write_text(path, json.dumps(result, separators=(",", ":"), default=str))
    return result


def _finished_elsewhere(path: Path) -> dict[str, Any] | None:
    """The ``ok`` result another process wrote for this cell meanwhile, if any."""
    from harness.runner.results import read_result

    res, _ = read_result(path)
    return res if res is not None and res.get("status") == "ok" else None
