"""Suite files: loading and validation (with file and line in every error) and expansion into
cells; the schema is :mod:`harness.suite_schema` (re-exported here).

A suite crosses agents × augmentations × planner pairs × train maps × env settings × seeds;
each combination is a *cell*, trained once and evaluated on every test map.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from harness.errors import ConfigError
from harness.files import env_limit, read_bounded
from harness.suite_checks import (
    ENV_MODES,
    cell_action_type,
    cell_incompatibility,
    check_suite_plugins,
    multi_env_problem,
    plugin_problems,
    validate_settings,
)
from harness.suite_schema import (
    MAX_BATCHES,
    MAX_PLANS,
    MAX_UPDATES_PER_STEP,
    AgentSpec,
    EvaluateSpec,
    MapRef,
    PlannerPair,
    PluginRef,
    Suite,
    TrainOverride,
    TrainSpec,
    as_map_ref,
    as_ref,
)

__all__ = [
    "ENV_MODES", "MAX_BATCHES", "MAX_CELLS", "MAX_PLANS", "MAX_SUITE_BYTES", "MAX_TOTAL_PLANS",
    "MAX_UPDATES_PER_STEP", "MAX_YAML_DEPTH", "MAX_YAML_NODES", "AgentSpec", "Cell",
    "EvaluateSpec", "MapRef", "PlannerPair", "PluginRef", "Suite", "TrainOverride", "TrainSpec",
    "as_map_ref", "as_ref",
    "cell_action_type", "cell_incompatibility", "check_suite_plugins", "count_cells", "env_settings",
    "expand", "load_suite", "max_cells", "max_total_plans", "multi_env_problem", "parse_suite",
    "plugin_problems", "total_plans", "validate_settings",
]


# ----------------------------------------------------------------------------- loading


def _node_line(node: yaml.Node | None, loc: tuple[Any, ...]) -> int | None:
    """1-based line of the YAML node at pydantic location ``loc`` (closest existing parent)."""
    line = node.start_mark.line + 1 if node is not None else None
    for part in loc:
        if isinstance(node, yaml.MappingNode):
            nxt = next((v for k, v in node.value if k.value == part), None)
            if nxt is None:
                key = next((k for k, _ in node.value if k.value == part), None)
                return key.start_mark.line + 1 if key is not None else line
            node = nxt
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
            node = node.value[part]
        else:
            break
        line = node.start_mark.line + 1
    return line


def _hint(err: dict[str, Any]) -> str:
    if err["type"] == "extra_forbidden":
        return f"unknown key {err['loc'][-1]!r}; check the spelling against the README's suite schema"
    if err["type"] == "missing":
        return f"required key {err['loc'][-1]!r} is missing"
    if err["type"] == "string_unicode":
        return ("holds a character that is not valid Unicode (a lone surrogate such as "
                "\\udcff); write the value as plain text")
    if err["type"] == "string_pattern_mismatch":
        pattern = (err.get("ctx") or {}).get("pattern", "")
        return (f"{err.get('input')!r} cannot name a results folder (it must match {pattern}: "
                "letters, digits and _ . + -, no '/', no leading dot); rename it")
    return str(err["msg"]).removeprefix("Value error, ")


#: limits on a suite document (README "Limits and errors")
MAX_SUITE_BYTES = 1_000_000
MAX_YAML_NODES = 100_000  # after alias expansion ("billion laughs")
MAX_YAML_DEPTH = 50
#: cells one suite may expand to; HARNESS_MAX_CELLS raises it
MAX_CELLS = 10_000


#: plans one suite may ask for in all (the paper's largest suite needs ~1.2 million);
#: HARNESS_MAX_PLANS raises it
MAX_TOTAL_PLANS = 100_000_000


def max_cells() -> int:
    return env_limit("HARNESS_MAX_CELLS", MAX_CELLS)


def max_total_plans() -> int:
    return env_limit("HARNESS_MAX_PLANS", MAX_TOTAL_PLANS)


def load_suite(path: str | Path, check_plugins: bool = True) -> tuple[Suite, str]:
    """Parse and validate a suite file. Returns the suite and the file's text (fingerprinted)."""
    path = Path(path)
    # a FIFO, a device or /dev/zero is refused before it is opened; at most the limit is read
    raw = read_bounded(path, MAX_SUITE_BYTES, "suite file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"suite file {path} is not UTF-8 text (byte {exc.start}); "
                          "a suite is a YAML text file") from None
    if "\x00" in text:
        raise ConfigError(f"suite file {path} holds NUL bytes: it is not a YAML text file")
    return parse_suite(text, str(path), check_plugins=check_plugins), text


def _check_document(node: yaml.Node, filename: str) -> None:
    """Refuse duplicate keys, deep nesting and alias bombs before anything is built from the
    document (iterative: a 20,000-level document cannot overflow the stack here)."""
    sizes: dict[int, int] = {}
    stack: list[tuple[yaml.Node, int, bool]] = [(node, 1, False)]
    while stack:
        n, depth, done = stack.pop()
        if depth > MAX_YAML_DEPTH:
            raise ConfigError(f"{filename}:{n.start_mark.line + 1}: nested deeper than "
                              f"{MAX_YAML_DEPTH} levels; a suite is a shallow mapping")
        children = ([c for kv in n.value for c in kv] if isinstance(n, yaml.MappingNode)
                    else list(n.value) if isinstance(n, yaml.SequenceNode) else [])
        if done:
            sizes[id(n)] = 1 + sum(sizes[id(c)] for c in children)
            if sizes[id(n)] > MAX_YAML_NODES:
                raise ConfigError(f"{filename}:{n.start_mark.line + 1}: the document expands to "
                                  f"more than {MAX_YAML_NODES:,} values (YAML aliases repeat "
                                  "their anchor); write the values out or use fewer aliases")
            continue
        if id(n) in sizes:
            continue
        if isinstance(n, yaml.MappingNode):
            keys: dict[str, int] = {}
            for k, _ in n.value:
                if isinstance(k, yaml.ScalarNode):
                    if k.value in keys:
                        raise ConfigError(f"{filename}:{k.start_mark.line + 1}: key {k.value!r} "
                                          f"appears twice (first on line {keys[k.value]}); "
                                          "keep one")
                    keys[k.value] = k.start_mark.line + 1
        stack.append((n, depth, True))
        stack.extend((c, depth + 1, False) for c in children if id(c) not in sizes)


def parse_suite(text: str, filename: str = "<suite>", check_plugins: bool = True) -> Suite:
    if len(text) > MAX_SUITE_BYTES:
        raise ConfigError(f"{filename}: a suite is at most {MAX_SUITE_BYTES:,} characters of YAML")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _check_document(node, filename)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{filename}:{mark.line + 1}" if mark else filename
        raise ConfigError(f"{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    except RecursionError:
        raise ConfigError(f"{filename}: nested too deeply to read (more than {MAX_YAML_DEPTH} "
                          "levels); a suite is a shallow mapping") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{filename}: a suite must be a YAML mapping with keys name, agents, "
                          "train_maps, test_maps, ...")
    try:
        suite = Suite.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p in ("str", "PluginRef", "MapRef")))
        line = _node_line(node, loc)
        where = ".".join(str(p) for p in loc) or "(top level)"
        more = f" (+{len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        raise ConfigError(f"{filename}:{line}: {where}: {_hint(err)}{more}") from None
    if check_plugins:  # plugin names, combinations, then settings: each with its file:line
        located = plugin_problems(suite) or validate_settings(suite)
        if located:
            loc, message = located[0]
            more = f" (+{len(located) - 1} more)" if len(located) > 1 else ""
            raise ConfigError(f"{filename}:{_node_line(node, loc)}: {message}{more}")
    return suite


# ----------------------------------------------------------------------------- cells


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


def env_settings(env: dict[str, Any]) -> list[dict[str, Any]]:
    """Cross every list-valued env parameter; scalars are shared."""
    keys = sorted(env)
    values = [env[k] if isinstance(env[k], list) else [env[k]] for k in keys]
    return [dict(zip(keys, combo)) for combo in itertools.product(*values)]


def _map_kind(name: str) -> str:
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
            env_settings(suite.env), suite.seeds):
        aug, tmap = as_ref(aug), as_map_ref(tmap)
        if agent.train_maps is not None and tmap.display not in agent.train_maps:
            continue
        if agent.augmentations is not None and aug.name not in agent.augmentations:
            continue
        kind = _map_kind(tmap.name)
        tests = tuple(m for m in test_maps if _map_kind(m.name) == kind)
        train = agent.train.apply(suite.train) if agent.train is not None else suite.train
        cells.append(Cell(suite.name, agent, aug, pair, tmap, setting, seed, tests,
                          train, suite.evaluate))
    return sorted(cells, key=lambda c: c.dirname)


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
