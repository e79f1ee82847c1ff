"""Suite files: loading and validation (with file and line in every error) and expansion into
cells; the schema is :mod:`harness.suite_schema` (re-exported here).

A suite crosses agents × augmentations × planner pairs × train maps × env settings × seeds;
each combination is a *cell*, trained once and evaluated on every test map.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from harness.errors import ConfigError, HarnessError
from harness.files import env_limit, read_bounded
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
    "total_plans", "validate_settings",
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
    return err["msg"]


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
    if check_plugins:
        problems = check_suite_plugins(suite)
        if problems:
            lines = "; ".join(problems)
            raise ConfigError(f"{filename}: {lines}")
        located = validate_settings(suite)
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


def check_suite_plugins(suite: Suite) -> list[str]:
    """Every plugin name resolves through the registry, and every cell can work."""
    from harness.registry import get_registry

    reg = get_registry()
    problems: list[str] = []

    def lookup(kind: str, name: str):
        try:
            return reg.info(kind, name)
        except HarnessError as exc:
            problems.append(str(exc))
            return None

    for agent in suite.agents:
        lookup("agent", agent.name)
    for aug in suite.augmentations:
        for part in as_ref(aug).name.split("+"):
            lookup("augmentation", part)
    for pair in suite.planners:
        lookup("planner", pair.planner)
        lookup("simplifier", pair.simplifier)
    from harness.scenarios import is_scenario_set

    kinds = {}
    for m in suite.train_maps:
        if is_scenario_set(as_ref(m).name):
            problems.append(f"train map {as_ref(m).name!r} is a scenario set: scenarios are for "
                            "testing; put it in test_maps and train on a map")
    for m in [*suite.train_maps, *suite.test_maps]:
        name = as_ref(m).name
        if name in reg.names("map") and name in reg.names("scenario"):
            problems.append(f"{name!r} is both a map ({reg.info('map', name).distribution}) and "
                            f"a scenario set ({reg.info('scenario', name).distribution}); "
                            "uninstall or rename one of them")
            continue
        info = lookup("scenario" if is_scenario_set(name) else "map", name)
        if info:
            kinds[name] = info.capabilities["env_kind"]
    if problems:
        return problems
    for agent in suite.agents:
        for field_name, pool in (("train_maps", suite.train_maps), ("augmentations", suite.augmentations)):
            names = {(as_map_ref(x).display if field_name == "train_maps" else as_ref(x).name)
                     for x in pool}
            extra = sorted(set(getattr(agent, field_name) or []) - names)
            if extra:
                problems.append(f"agent {agent.display!r}: {field_name} {extra} are not in the "
                                f"suite's {field_name}")
    test_kinds = {kinds[as_ref(m).name] for m in suite.test_maps}
    for m in suite.train_maps:
        if kinds[as_ref(m).name] not in test_kinds:
            kind = "grid-world (toy-*)" if kinds[as_ref(m).name] == "grid" else "real"
            problems.append(f"train map {as_map_ref(m).display!r} is a {kind} map but no test map is; "
                            "add a test map of the same kind")
    if problems:
        return problems
    n_cells = count_cells(suite)
    if n_cells > max_cells():
        return [f"the suite expands to {n_cells:,} cells (agents x augmentations x planners x "
                f"train maps x env settings x seeds), more than the limit of {max_cells():,}; "
                "cross fewer lists, or raise the limit with HARNESS_MAX_CELLS"]
    refused = []
    cells = expand(suite)
    total = total_plans(cells)
    if total > max_total_plans():
        return [f"the suite asks for {total:,} plans in all (training, test and evaluation plans "
                f"of {len(cells):,} cells), more than the limit of {max_total_plans():,}; lower "
                "the budgets, or raise the limit with HARNESS_MAX_PLANS"]
    if not cells:
        problems.append("the suite has no cells (per-agent train_maps/augmentations exclude everything)")
    for cell in cells:
        why = cell_incompatibility(cell, kinds[cell.train_map.name])
        if why:
            refused.append(f"{cell.agent.display}+{cell.augmentation.name} on {cell.train_map.display}: {why}")
    if refused:
        problems.append("combinations that cannot work: " + "; ".join(sorted(set(refused))))
    return problems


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


def validate_settings(suite: Suite) -> list[tuple[tuple[Any, ...], str]]:
    """Every cell's env settings, agent hyper-parameters and planner, simplifier, map and
    augmentation parameters, checked the way a cell would check them, before anything runs:
    configs are built (:mod:`harness.config`), networks, planners and envs are not (maps are
    loaded — they are cached — so a map without water is refused here)."""
    import dataclasses

    from harness.agent import resolve_config
    from harness.augment import augmentation_parts
    from harness.config import config_fields, validate_params
    from harness.envs.grid_world import GridSettings, GridWorldEnv
    from harness.envs.vessel_nav import VesselNavEnv
    from harness.maps import load_map, map_components
    from harness.registry import get_registry

    reg = get_registry()
    cells = expand(suite)
    kinds = {as_ref(m).name: _map_kind(as_ref(m).name) for m in [*suite.train_maps, *suite.test_maps]}
    agent_index = {a.display: i for i, a in enumerate(suite.agents)}
    problems: list[tuple[tuple[Any, ...], str]] = []
    seen: set[str] = set()

    def once(*key: Any) -> bool:
        text = json.dumps(key, sort_keys=True, default=str)
        if text in seen:
            return False
        seen.add(text)
        return True

    def named(owner: str, exc: HarnessError) -> str:
        text = str(exc)
        return text if text.startswith(owner) else f"{owner}: {text}"

    from harness.scenarios import is_scenario_set, load_scenarios

    #: each scenario set's scenarios, built once (an AIS set mines its file on every build)
    built: dict[str, list[Any]] = {}
    #: each map entry's finest resolution (degrees a pixel; a mix's finest part)
    resolution: dict[str, float] = {}
    for field_name in ("train_maps", "test_maps"):
        for i, item in enumerate(getattr(suite, field_name)):
            ref = as_ref(item)
            if not once("map", ref.model_dump()):
                continue
            if is_scenario_set(ref.name):  # built here: every scenario's map and water checked
                try:
                    validate_params("scenario", ref.name, ref.params)
                    built[_set_key(ref)] = load_scenarios(ref.name, **ref.params)
                except HarnessError as exc:
                    problems.append(((field_name, i), named(f"scenario set {ref.name!r}", exc)))
                continue
            try:
                validate_params("map", ref.name, ref.params)
                parts = map_components(ref.name, ref.params)
                for name, params in parts or []:  # a mix: each of its maps, as a map entry
                    validate_params("map", name, params)
                for name, params in parts or [(ref.name, ref.params)]:
                    geomap = load_map(name, **params)
                    geomap.require_water()
                    key = _set_key(ref)
                    resolution[key] = min(resolution.get(key, math.inf), geomap.resolution)
            except HarnessError as exc:
                problems.append(((field_name, i), named(f"map {ref.name!r}", exc)))
    for i, pair in enumerate(suite.planners):
        for kind, name, params in (("planner", pair.planner, pair.planner_params),
                                   ("simplifier", pair.simplifier, pair.simplifier_params)):
            try:
                validate_params(kind, name, params)
            except HarnessError as exc:
                problems.append((("planners", i, f"{kind}_params"), named(f"{kind} {name!r}", exc)))
    for i, item in enumerate(suite.augmentations):
        ref = as_ref(item)
        try:
            for part, params in augmentation_parts(ref.name, ref.params).items():
                validate_params("augmentation", part, params)
        except HarnessError as exc:
            problems.append((("augmentations", i), str(exc)))
    grid_keys = {f.name for f in config_fields(GridSettings)}
    import inspect

    from harness.envs.multi_settings import check_multi_settings
    from harness.envs.nav_settings import check_step_pixels

    nav_velocity = inspect.signature(VesselNavEnv.__init__).parameters["velocity"].default
    from harness.envs.scenario_env import scenario_problem

    for cell in cells:  # each scenario with each env setting: can its traffic be stepped?
        for tmap in cell.test_maps:
            if not is_scenario_set(tmap.name):
                continue
            params = {k: v for k, v in cell.env_params().items() if k != "kind"}
            scenarios = built.get(_set_key(tmap))
            if scenarios is None or not once("scenario-env", tmap.model_dump(), params):
                continue  # a set that did not build is reported above
            for sc in scenarios:
                why = scenario_problem(sc, params)
                if why:
                    problems.append((("test_maps",), f"test map {tmap.display!r}: {why}"))
                    break
    for cell in cells:
        kind = kinds[cell.train_map.name]
        params = {k: v for k, v in cell.env_params().items() if k != "kind"}
        multi = cell.env_params().get("kind", "single") == "multi"
        who = f"agent {cell.agent.display!r}"
        idx = agent_index[cell.agent.display]
        env_loc = ("agents", idx, "env") if cell.agent.env else ("env",)
        if kind == "nav" and once("env", multi, params):
            try:
                if multi:
                    check_multi_settings(**params)
                else:
                    VesselNavEnv.check_settings(**params)
            except HarnessError as exc:
                problems.append((env_loc, f"env: {exc}"))
        if kind == "nav":  # a step in pixels of each map the cell sails
            velocity = params.get("velocity", nav_velocity)
            for tmap in (cell.train_map, *cell.test_maps):
                res = resolution.get(_set_key(tmap))
                if res is None or not isinstance(velocity, (int, float)) \
                        or not once("step", velocity, _set_key(tmap)):
                    continue
                try:
                    check_step_pixels(float(velocity), res, tmap.display)
                except HarnessError as exc:
                    problems.append((env_loc, f"env: {exc}"))
        elif kind == "grid" and once("grid-env", params):
            allowed = set(inspect.signature(GridWorldEnv.__init__).parameters) - {"self"}
            nav_only = set(inspect.signature(VesselNavEnv.__init__).parameters) - allowed
            unknown = sorted(k for k in params if k not in allowed | nav_only | {"action_type"})
            if unknown:
                problems.append((env_loc, f"env setting {unknown[0]!r} is unknown to both environments"))
            try:
                GridSettings.check(**{k: v for k, v in params.items() if k in grid_keys})
            except HarnessError as exc:
                problems.append((env_loc, named("env", exc)))
        family = "grid" if kind == "grid" else "nav"
        if once("agent", cell.agent.name, cell.agent.params, family):
            cls = reg.get("agent", cell.agent.name)
            config_cls = getattr(cls, "Config", None)
            if config_cls is None or not dataclasses.is_dataclass(config_cls):
                continue  # a third-party agent without a Config dataclass checks itself at run time
            try:
                resolve_config(cls, family, cell.agent.params, who)
            except HarnessError as exc:
                problems.append((("agents", idx, "params"), str(exc)))
    return problems


def _set_key(ref: PluginRef) -> str:
    """A scenario-set entry's name and parameters (its label does not change its scenarios)."""
    return json.dumps([ref.name, ref.params], sort_keys=True, default=str)


def cell_incompatibility(cell: Cell, env_kind: str) -> str | None:
    """Why a cell cannot run (``None`` when it can)."""
    from harness.registry import get_registry

    reg = get_registry()
    agent_types = set(reg.info("agent", cell.agent.name).capabilities["action_types"])
    action_type = cell_action_type(cell, agent_types)
    why = multi_env_problem(cell.env_params(), env_kind)
    if why:
        return why
    if cell.env_params().get("kind", "single") == "multi":
        from harness.scenarios import is_scenario_set

        scen = [m.name for m in cell.test_maps if is_scenario_set(m.name)]
        if scen:
            return (f"scenario set {scen[0]!r} tests the single-vessel env; the multi-vessel "
                    "env (env kind: multi) is tested on maps")
    if cell.train.n_envs > 1 and cell.env_params().get("kind", "single") == "multi":
        return ("train n_envs > 1 is for the single-vessel env; the multi-vessel env already "
                "steps every vessel together (drop n_envs)")
    if env_kind == "grid" and action_type != "discrete":
        return "the grid-world has discrete actions only; this agent is continuous"
    kinds = reg.info("agent", cell.agent.name).capabilities.get("env_kinds")
    if kinds is not None and env_kind not in kinds:
        return (f"agent {cell.agent.name!r} runs on {' and '.join(sorted(kinds))} maps only "
                f"(capabilities env_kinds), not on this {env_kind} map")
    if action_type not in agent_types:
        return f"agent supports {sorted(agent_types)} actions, env asks for {action_type!r}"
    for part in cell.augmentation.name.split("+"):
        types = set(reg.info("augmentation", part).capabilities["action_types"])
        if action_type not in types:
            return f"augmentation {part!r} supports {sorted(types)} actions, not {action_type!r}"
    dyn = cell.env_params().get("dynamics", "kinematic")
    if env_kind == "nav" and isinstance(dyn, str):
        if dyn not in reg.names("dynamics"):
            return f"unknown dynamics {dyn!r}; dynamics: {', '.join(reg.names('dynamics'))}"
        control = reg.info("dynamics", dyn).capabilities.get("control", "direction")
        # agents and augmentations that turn directions (greedy, avoid, SAR, D4) declare
        # capabilities controls: {"direction"}; without the key any control is taken
        agent_controls = reg.info("agent", cell.agent.name).capabilities.get("controls")
        if agent_controls is not None and control not in agent_controls:
            return (f"agent {cell.agent.name!r} steers by directions; dynamics {dyn!r} takes "
                    f"{control} commands")
        for part in cell.augmentation.name.split("+"):
            controls = reg.info("augmentation", part).capabilities.get("controls")
            if controls is not None and control not in controls:
                return (f"augmentation {part!r} rotates directions; dynamics {dyn!r} takes "
                        f"{control} commands, which do not rotate with the map")
    return None


#: ``env: {kind: ...}``: the single-vessel Gymnasium env or the multi-vessel PettingZoo env
ENV_MODES = ("single", "multi")


def multi_env_problem(params: dict[str, Any], env_kind: str) -> str | None:
    """Why an env setting's ``kind`` / multi-vessel keys cannot work (``None`` when fine)."""
    kind = params.get("kind", "single")
    if kind not in ENV_MODES:
        return f"env kind must be 'single' or 'multi', got {kind!r}"
    if kind != "multi":
        # moving traffic (traffic, traffic_vessels, ...) is a VesselNav-v0 setting too
        extra = sorted(k for k in ("ego", "traffic_agents") if k in params)
        if extra:
            return f"env keys {extra} need kind: multi"
        return None
    if env_kind == "grid":
        return "the multi-vessel env (kind: multi) needs a real map, not a grid-world map"
    traffic = params.get("traffic")
    if traffic is not None and traffic not in ("synthetic", "ais", "none"):
        return f"traffic must be synthetic, ais or none, got {traffic!r}"
    if traffic == "ais" and not params.get("ais"):
        return "traffic: ais needs ais: <path to an AIS CSV or NMEA file>"
    return None


def cell_action_type(cell: Cell, agent_types: set[str]) -> str:
    explicit = cell.env_params().get("action_type")
    if explicit:
        return str(explicit)
    return "discrete" if "discrete" in agent_types else "continuous"
