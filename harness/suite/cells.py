"""Cells: what a suite expands to. A suite crosses agents x augmentations x planner pairs x
train maps x env settings x seeds; each combination is a :class:`Cell`, trained once and
evaluated on every test map of its train map's kind. Its key (a hash of what identifies it)
names its folder and seeds it, so order, ``--jobs`` and executor never change results."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Any

from harness.files import env_limit
from harness.suite.schema import (
    AgentSpec,
    EvaluateSpec,
    MapRef,
    PlannerPair,
    PluginRef,
    Suite,
    TrainSpec,
    as_map_ref,
    as_ref,
)

#: cells one suite may expand to; HARNESS_MAX_CELLS raises it
MAX_CELLS = 10_000


#: plans one suite may ask for in all (the paper's largest suite needs ~1.2 million);
#: HARNESS_MAX_PLANS raises it
MAX_TOTAL_PLANS = 100_000_000


def max_cells() -> int:
    return env_limit("HARNESS_MAX_CELLS", MAX_CELLS)


def max_total_plans() -> int:
    return env_limit("HARNESS_MAX_PLANS", MAX_TOTAL_PLANS)



@dataclass(frozen=True)
class Cell:
    """One trained agent: (agent, augmentation, planner pair, train map, env setting, seed)."""

    suite: str
    agent: AgentSpec
    augmentation: PluginRef
    planners: PlannerPair
    train_map: MapRef
    env: dict[str, Any]
    seed: int
    test_maps: tuple[MapRef, ...]
    train: TrainSpec
    evaluate: EvaluateSpec

    def key_dict(self) -> dict[str, Any]:
        """What identifies the cell (its seed and directory derive from this, not from order)."""
        agent = self.agent.model_dump()
        if isinstance(agent.get("train"), dict) and agent["train"].get("n_envs") is None:
            del agent["train"]["n_envs"]  # added later: keys of suites without it stay as they were
        if not agent.get("train_env"):
            agent.pop("train_env", None)  # likewise
        return {"agent": agent, "augmentation": self.augmentation.model_dump(),
                "planners": self.planners.model_dump(), "train_map": self.train_map.key_dump(),
                "env": self.env, "seed": self.seed}

    @property
    def key(self) -> str:
        text = json.dumps(self.key_dict(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    @property
    def cell_seed(self) -> int:
        """A 31-bit seed derived from the cell key: the same for any order, jobs or executor."""
        return int(self.key[:8], 16) & 0x7FFFFFFF

    @property
    def dirname(self) -> str:
        aug = self.augmentation.name.replace("+", "-")
        return f"{self.agent.display}__{aug}__{self.train_map.display}__s{self.seed}__{self.key}"

    @property
    def env_kind(self) -> str:
        from harness.registry import get_registry

        return get_registry().info("map", self.train_map.name).capabilities["env_kind"]

    def env_params(self) -> dict[str, Any]:
        """Suite env setting with the agent's overrides on top."""
        return {**self.env, **self.agent.env}

    def for_training(self) -> Cell:
        """The cell as its training episodes see it: the agent's ``train_env`` on top of its
        env (the cell itself when it has none)."""
        if not self.agent.train_env:
            return self
        agent = self.agent.model_copy(update={"env": {**self.agent.env, **self.agent.train_env}})
        return dataclasses.replace(self, agent=agent)


def env_settings(env: dict[str, Any], exclude: list[dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Cross every list-valued env parameter; scalars are shared. A setting that matches every
    key of an ``exclude`` entry is left out."""
    keys = sorted(env)
    values = [env[k] if isinstance(env[k], list) else [env[k]] for k in keys]
    settings = [dict(zip(keys, combo)) for combo in itertools.product(*values)]
    return [s for s in settings
            if not any(all(s.get(k) == v for k, v in entry.items()) for entry in exclude or [])]


def map_env_kind(name: str) -> str:
    from harness.registry import get_registry
    from harness.scenarios import is_scenario_set

    kind = "scenario" if is_scenario_set(name) else "map"
    return get_registry().info(kind, name).capabilities["env_kind"]


def expand(suite: Suite) -> list[Cell]:
    """All cells. A cell is tested on the suite's test maps of its train map's kind (a
    grid-world cell on the toy maps, a real-map cell on the real maps)."""
    cells = []
    test_maps = [as_map_ref(m) for m in suite.test_maps]
    for agent, aug, pair, tmap, setting, seed in itertools.product(
            suite.agents, suite.augmentations, suite.planners, suite.train_maps,
            env_settings(suite.env, suite.exclude), suite.seeds):
        aug, tmap = as_ref(aug), as_map_ref(tmap)
        if agent.train_maps is not None and tmap.display not in agent.train_maps:
            continue
        if agent.augmentations is not None and aug.name not in agent.augmentations:
            continue
        kind = map_env_kind(tmap.name)
        tests = tuple(m for m in test_maps if map_env_kind(m.name) == kind)
        train = agent.train.apply(suite.train) if agent.train is not None else suite.train
        cells.append(Cell(suite.name, agent, aug, pair, tmap, setting, seed, tests,
                          train, suite.evaluate))
    return sorted(cells, key=lambda c: c.dirname)


def run_order(cells: list[Cell], seeds: list[int]) -> list[Cell]:
    """The order a run takes its cells in: seed by seed, in ``seeds``' order (within a seed,
    by folder name). A run stopped part-way then leaves whole seeds, so every comparison
    between its agents has as many paired seeds as the finished cells allow."""
    rank = {seed: i for i, seed in enumerate(seeds)}
    return sorted(cells, key=lambda c: (rank.get(c.seed, len(rank)), c.dirname))


def total_plans(cells: list[Cell]) -> int:
    """Training, test and evaluation plans of all cells: the work a run will do."""
    return sum(c.train.batches * (c.train.plans + c.train.test_plans)
               + c.evaluate.plans * len(c.test_maps) for c in cells)


def count_cells(suite: Suite) -> int:
    """An upper bound on the number of cells, computed without building them."""
    settings = 1
    for value in suite.env.values():
        if isinstance(value, list):
            settings *= max(1, len(value))
    return (len(suite.agents) * len(suite.augmentations) * len(suite.planners)
            * len(suite.train_maps) * settings * len(suite.seeds))
