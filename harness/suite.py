"""Suite files: schema, validation (with file and line in every error) and expansion into cells.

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
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from harness.errors import ConfigError, HarnessError

# ----------------------------------------------------------------------------- schema


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TrainOverride(_Strict):
    """Per-agent changes to the suite's ``train`` budget (any subset of its fields)."""

    batches: int | None = Field(None, ge=1)
    plans: int | None = Field(None, ge=1)
    test_plans: int | None = Field(None, ge=1)
    updates_per_step: float | None = Field(None, gt=0)

    def apply(self, base: TrainSpec) -> TrainSpec:
        return base.model_copy(update=self.model_dump(exclude_none=True))


class TrainSpec(_Strict):
    batches: int = Field(2, ge=1, description="training batches; the best by test RATD is kept")
    plans: int = Field(200, ge=1, description="training plans per batch (paper: 1000)")
    test_plans: int = Field(50, ge=1, description="test plans after each batch (paper: 100)")
    updates_per_step: float = Field(1.0, gt=0, description="gradient updates per env step")


class AgentSpec(_Strict):
    """One agent entry: a registry name, an optional label and parameters."""

    name: str
    label: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)
    env: dict[str, Any] = Field(default_factory=dict)
    #: restrict this agent to some of the suite's train maps / augmentations (default: all)
    train_maps: list[str] | None = None
    augmentations: list[str] | None = None
    #: this agent's training budget, over the suite's ``train`` (e.g. more plans for the grid world)
    train: TrainOverride | None = None

    @property
    def display(self) -> str:
        return self.label or self.name


class PluginRef(_Strict):
    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class PlannerPair(_Strict):
    planner: str = "floyd"
    simplifier: str = "rdp"
    planner_params: dict[str, Any] = Field(default_factory=dict)
    simplifier_params: dict[str, Any] = Field(default_factory=dict)


class EvaluateSpec(_Strict):
    plans: int = Field(500, ge=1, description="evaluation plans per test map (paper: 10,000)")


class Suite(_Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    seeds: list[int] = Field(default_factory=lambda: [0], min_length=1)
    agents: list[AgentSpec] = Field(min_length=1)
    augmentations: list[str | PluginRef] = Field(default_factory=lambda: ["none"], min_length=1)
    planners: list[PlannerPair] = Field(default_factory=lambda: [PlannerPair()], min_length=1)
    train_maps: list[str | PluginRef] = Field(min_length=1)
    test_maps: list[str | PluginRef] = Field(min_length=1)
    env: dict[str, Any] = Field(default_factory=dict)
    train: TrainSpec = Field(default_factory=TrainSpec)
    evaluate: EvaluateSpec = Field(default_factory=EvaluateSpec)

    @field_validator("agents")
    @classmethod
    def _unique_labels(cls, agents: list[AgentSpec]) -> list[AgentSpec]:
        labels = [a.display for a in agents]
        dupes = sorted({x for x in labels if labels.count(x) > 1})
        if dupes:
            raise ValueError(f"agent labels must be unique, repeated: {', '.join(dupes)} "
                             "(give each entry a distinct `label`)")
        return agents


def _ref(item: str | PluginRef) -> PluginRef:
    return PluginRef(name=item) if isinstance(item, str) else item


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
    return err["msg"]


def load_suite(path: str | Path, check_plugins: bool = True) -> tuple[Suite, str]:
    """Parse and validate a suite file. Returns the suite and the file's text (fingerprinted)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read suite file {path}: {exc.strerror or exc}") from None
    return parse_suite(text, str(path), check_plugins=check_plugins), text


def parse_suite(text: str, filename: str = "<suite>", check_plugins: bool = True) -> Suite:
    try:
        data = yaml.safe_load(text)
        node = yaml.compose(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{filename}:{mark.line + 1}" if mark else filename
        raise ConfigError(f"{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{filename}: a suite must be a YAML mapping with keys name, agents, "
                          "train_maps, test_maps, ...")
    try:
        suite = Suite.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p in ("str", "PluginRef")))
        line = _node_line(node, loc)
        where = ".".join(str(p) for p in loc) or "(top level)"
        more = f" (+{len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        raise ConfigError(f"{filename}:{line}: {where}: {_hint(err)}{more}") from None
    if check_plugins:
        problems = check_suite_plugins(suite)
        if problems:
            lines = "; ".join(problems)
            raise ConfigError(f"{filename}: {lines}")
    return suite


# ----------------------------------------------------------------------------- cells


@dataclass(frozen=True)
class Cell:
    """One trained agent: (agent, augmentation, planner pair, train map, env setting, seed)."""

    suite: str
    agent: AgentSpec
    augmentation: PluginRef
    planners: PlannerPair
    train_map: PluginRef
    env: dict[str, Any]
    seed: int
    test_maps: tuple[PluginRef, ...]
    train: TrainSpec
    evaluate: EvaluateSpec

    def key_dict(self) -> dict[str, Any]:
        """What identifies the cell (its seed and directory derive from this, not from order)."""
        return {"agent": self.agent.model_dump(), "augmentation": self.augmentation.model_dump(),
                "planners": self.planners.model_dump(), "train_map": self.train_map.model_dump(),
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
        return f"{self.agent.display}__{aug}__{self.train_map.name}__s{self.seed}__{self.key}"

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

    return get_registry().info("map", name).capabilities["env_kind"]


def expand(suite: Suite) -> list[Cell]:
    """All cells. A cell is tested on the suite's test maps of its train map's kind (a
    grid-world cell on the toy maps, a real-map cell on the real maps)."""
    cells = []
    test_maps = [_ref(m) for m in suite.test_maps]
    for agent, aug, pair, tmap, setting, seed in itertools.product(
            suite.agents, suite.augmentations, suite.planners, suite.train_maps,
            env_settings(suite.env), suite.seeds):
        aug, tmap = _ref(aug), _ref(tmap)
        if agent.train_maps is not None and tmap.name not in agent.train_maps:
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
        for part in _ref(aug).name.split("+"):
            lookup("augmentation", part)
    for pair in suite.planners:
        lookup("planner", pair.planner)
        lookup("simplifier", pair.simplifier)
    kinds = {}
    for m in [*suite.train_maps, *suite.test_maps]:
        info = lookup("map", _ref(m).name)
        if info:
            kinds[_ref(m).name] = info.capabilities["env_kind"]
    if problems:
        return problems
    for agent in suite.agents:
        for field_name, pool in (("train_maps", suite.train_maps), ("augmentations", suite.augmentations)):
            names = {_ref(x).name for x in pool}
            extra = sorted(set(getattr(agent, field_name) or []) - names)
            if extra:
                problems.append(f"agent {agent.display!r}: {field_name} {extra} are not in the "
                                f"suite's {field_name}")
    test_kinds = {kinds[_ref(m).name] for m in suite.test_maps}
    for m in suite.train_maps:
        if kinds[_ref(m).name] not in test_kinds:
            kind = "grid-world (toy-*)" if kinds[_ref(m).name] == "grid" else "real"
            problems.append(f"train map {_ref(m).name!r} is a {kind} map but no test map is; "
                            "add a test map of the same kind")
    if problems:
        return problems
    refused = []
    cells = expand(suite)
    if not cells:
        problems.append("the suite has no cells (per-agent train_maps/augmentations exclude everything)")
    for cell in cells:
        why = cell_incompatibility(cell, kinds[cell.train_map.name])
        if why:
            refused.append(f"{cell.agent.display}+{cell.augmentation.name} on {cell.train_map.name}: {why}")
    if refused:
        problems.append("combinations that cannot work: " + "; ".join(sorted(set(refused))))
    return problems


def cell_incompatibility(cell: Cell, env_kind: str) -> str | None:
    """Why a cell cannot run (``None`` when it can)."""
    from harness.registry import get_registry

    reg = get_registry()
    agent_types = set(reg.info("agent", cell.agent.name).capabilities["action_types"])
    action_type = cell_action_type(cell, agent_types)
    why = multi_env_problem(cell.env_params(), env_kind)
    if why:
        return why
    if env_kind == "grid" and action_type != "discrete":
        return "the grid-world has discrete actions only; this agent is continuous"
    if action_type not in agent_types:
        return f"agent supports {sorted(agent_types)} actions, env asks for {action_type!r}"
    for part in cell.augmentation.name.split("+"):
        types = set(reg.info("augmentation", part).capabilities["action_types"])
        if action_type not in types:
            return f"augmentation {part!r} supports {sorted(types)} actions, not {action_type!r}"
    return None


#: ``env: {kind: ...}``: the single-vessel Gymnasium env or the multi-vessel PettingZoo env
ENV_MODES = ("single", "multi")


def multi_env_problem(params: dict[str, Any], env_kind: str) -> str | None:
    """Why an env setting's ``kind`` / multi-vessel keys cannot work (``None`` when fine)."""
    kind = params.get("kind", "single")
    if kind not in ENV_MODES:
        return f"env kind must be 'single' or 'multi', got {kind!r}"
    if kind != "multi":
        extra = sorted(k for k in ("ego", "traffic", "traffic_vessels", "traffic_agents")
                       if k in params)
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
