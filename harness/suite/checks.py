"""The suite checks that need the plugins: every name resolves, every cell can work, and every
cell's settings are valid, all before anything runs (:func:`plugin_problems`,
:func:`validate_settings`); each problem comes with the suite entry at fault, so that
:func:`harness.suite.load.parse_suite` names its ``file:line``.
"""

from __future__ import annotations

import json
import math
from typing import Any

from harness.errors import HarnessError
from harness.suite.cells import (
    Cell,
    count_cells,
    expand,
    map_env_kind,
    max_cells,
    max_total_plans,
    total_plans,
)
from harness.suite.schema import PluginRef, Suite, as_map_ref, as_ref

__all__ = ["ENV_MODES", "cell_action_type", "cell_incompatibility", "check_suite_plugins",
           "multi_env_problem", "plugin_problems", "validate_settings"]


def check_suite_plugins(suite: Suite) -> list[str]:
    """Every plugin name resolves through the registry, and every cell can work (the
    messages of :func:`plugin_problems`)."""
    return [message for _, message in plugin_problems(suite)]


def plugin_problems(suite: Suite) -> list[tuple[tuple[Any, ...], str]]:
    """``(location, message)`` of every plugin name that does not resolve and every cell that
    cannot work; the location is the suite entry at fault (as pydantic locations:
    ``("agents", 1)``), so that the loader names its ``file:line``."""
    from harness.registry import get_registry
    from harness.scenarios import is_scenario_set

    reg = get_registry()
    problems: list[tuple[tuple[Any, ...], str]] = []

    def lookup(loc: tuple[Any, ...], kind: str, name: str):
        try:
            return reg.info(kind, name)
        except HarnessError as exc:
            problems.append((loc, str(exc)))
            return None

    for i, agent in enumerate(suite.agents):
        lookup(("agents", i, "name"), "agent", agent.name)
    for i, aug in enumerate(suite.augmentations):
        for part in as_ref(aug).name.split("+"):
            lookup(("augmentations", i), "augmentation", part)
    for i, pair in enumerate(suite.planners):
        lookup(("planners", i, "planner"), "planner", pair.planner)
        lookup(("planners", i, "simplifier"), "simplifier", pair.simplifier)
    kinds = {}
    for i, m in enumerate(suite.train_maps):
        if is_scenario_set(as_ref(m).name):
            problems.append((("train_maps", i), f"train map {as_ref(m).name!r} is a scenario set: "
                             "scenarios are for testing; put it in test_maps and train on a map"))
    for field_name in ("train_maps", "test_maps"):
        for i, m in enumerate(getattr(suite, field_name)):
            name = as_ref(m).name
            if name in reg.names("map") and name in reg.names("scenario"):
                problems.append(((field_name, i), f"{name!r} is both a map "
                                 f"({reg.info('map', name).distribution}) and a scenario set "
                                 f"({reg.info('scenario', name).distribution}); uninstall or "
                                 "rename one of them"))
                continue
            info = lookup((field_name, i), "scenario" if is_scenario_set(name) else "map", name)
            if info:
                kinds[name] = info.capabilities["env_kind"]
    if problems:
        return problems
    for i, agent in enumerate(suite.agents):
        for field_name, pool in (("train_maps", suite.train_maps), ("augmentations", suite.augmentations)):
            names = {(as_map_ref(x).display if field_name == "train_maps" else as_ref(x).name)
                     for x in pool}
            extra = sorted(set(getattr(agent, field_name) or []) - names)
            if extra:
                problems.append((("agents", i, field_name),
                                 f"agent {agent.display!r}: {field_name} {extra} are not in the "
                                 f"suite's {field_name}"))
    test_kinds = {kinds[as_ref(m).name] for m in suite.test_maps}
    for i, m in enumerate(suite.train_maps):
        if kinds[as_ref(m).name] not in test_kinds:
            kind = "grid-world (toy-*)" if kinds[as_ref(m).name] == "grid" else "real"
            problems.append((("train_maps", i), f"train map {as_map_ref(m).display!r} is a {kind} "
                             "map but no test map is; add a test map of the same kind"))
    if problems:
        return problems
    n_cells = count_cells(suite)
    if n_cells > max_cells():
        return [((), f"the suite expands to {n_cells:,} cells (agents x augmentations x planners x "
                 f"train maps x env settings x seeds), more than the limit of {max_cells():,}; "
                 "cross fewer lists, or raise the limit with HARNESS_MAX_CELLS")]
    cells = expand(suite)
    total = total_plans(cells)
    if total > max_total_plans():
        return [(("train",), f"the suite asks for {total:,} plans in all (training, test and "
                 f"evaluation plans of {len(cells):,} cells), more than the limit of "
                 f"{max_total_plans():,}; lower the budgets, or raise the limit with "
                 "HARNESS_MAX_PLANS")]
    if not cells:
        problems.append((("agents",), "the suite has no cells (per-agent train_maps/"
                         "augmentations exclude everything)"))
    agent_index = {a.display: i for i, a in enumerate(suite.agents)}
    refused: dict[str, tuple[Any, ...]] = {}
    for cell in cells:
        why = cell_incompatibility(cell, kinds[cell.train_map.name])
        if why:
            text = f"{cell.agent.display}+{cell.augmentation.name} on {cell.train_map.display}: {why}"
            refused.setdefault(text, ("agents", agent_index[cell.agent.display]))
    if refused:
        first = sorted(refused)
        problems.append((refused[first[0]], "combinations that cannot work: " + "; ".join(first)))
    return problems


def validate_settings(suite: Suite) -> list[tuple[tuple[Any, ...], str]]:
    """Every cell's env settings, agent hyper-parameters and planner, simplifier, map and
    augmentation parameters, checked the way a cell would check them, before anything runs:
    configs are built (:mod:`harness.config`), networks, planners and envs are not (maps are
    loaded — they are cached — so a map without water is refused here)."""
    import dataclasses

    from harness.agents.config import resolve_config
    from harness.augment import augmentation_parts
    from harness.config import config_fields
    from harness.envs.grid_world import GridSettings, GridWorldEnv
    from harness.envs.nav.env import VesselNavEnv
    from harness.maps import load_map, map_components
    from harness.registry import get_registry, validate_params

    reg = get_registry()
    cells = expand(suite)
    kinds = {as_ref(m).name: map_env_kind(as_ref(m).name) for m in [*suite.train_maps, *suite.test_maps]}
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

    from harness.envs.multi.settings import check_multi_settings
    from harness.envs.nav.settings import check_step_pixels

    nav_velocity = inspect.signature(VesselNavEnv.__init__).parameters["velocity"].default
    from harness.envs.nav.scenarios import scenario_problem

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
    # every cell's env, and the env of its training episodes where the agent has a train_env
    checked = [(c, None) for c in cells] + [(c.for_training(), "train_env") for c in cells
                                            if c.agent.train_env]
    for cell, part in checked:
        kind = kinds[cell.train_map.name]
        params = {k: v for k, v in cell.env_params().items() if k != "kind"}
        multi = cell.env_params().get("kind", "single") == "multi"
        who = f"agent {cell.agent.display!r}"
        idx = agent_index[cell.agent.display]
        env_loc = (("agents", idx, part) if part else
                   ("agents", idx, "env") if cell.agent.env else ("env",))
        field = part or "env"
        if kind == "nav" and once("env", multi, params):
            try:
                if multi:
                    check_multi_settings(**params)
                else:
                    VesselNavEnv.check_settings(**params)
            except HarnessError as exc:
                problems.append((env_loc, f"{field}: {exc}"))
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
                    problems.append((env_loc, f"{field}: {exc}"))
        elif kind == "grid" and once("grid-env", params):
            allowed = set(inspect.signature(GridWorldEnv.__init__).parameters) - {"self"}
            nav_only = set(inspect.signature(VesselNavEnv.__init__).parameters) - allowed
            unknown = sorted(k for k in params if k not in allowed | nav_only | {"action_type"})
            if unknown:
                problems.append((env_loc, f"env setting {unknown[0]!r} is unknown to both environments"))
            try:
                GridSettings.check(**{k: v for k, v in params.items() if k in grid_keys})
            except HarnessError as exc:
                problems.append((env_loc, named(field, exc)))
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
