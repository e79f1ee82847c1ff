"""The suite file's schema (pydantic): every key a suite may have, its type and its limits.

:mod:`harness.suite` loads a suite against it (with file and line in every error),
validates every cell and expands it into cells; it re-exports these names.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, StrictInt, field_validator

from harness.names import MAX_NAME_LENGTH, PATH_NAME_PATTERN
from harness.training.limits import MAX_N_ENVS

__all__ = [
    "MAP_LABEL_PATTERN", "MAX_BATCHES", "MAX_PLANS", "MAX_UPDATES_PER_STEP", "TRAIN_ENV_REFUSED",
    "AgentSpec",
    "EvaluateSpec", "MapRef", "PlannerPair", "PluginRef", "Suite", "TrainOverride", "TrainSpec",
    "as_map_ref", "as_ref",
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


#: largest budgets one suite entry may ask for (docs: README "Limits and errors"); the paper
#: needs 40 batches x 1,100 plans per cell and 10,000 evaluation plans
MAX_BATCHES = 10_000
MAX_PLANS = 1_000_000
MAX_UPDATES_PER_STEP = 1_000.0
#: env settings an agent's ``train_env`` may not change: they shape the observation or action
#: space (the run also compares the spaces of the training and evaluation envs)
TRAIN_ENV_REFUSED = frozenset({"kind", "action_type", "frames", "view_size", "view_channels"})



class TrainOverride(_Strict):
    """Per-agent changes to the suite's ``train`` budget (any subset of its fields)."""

    batches: StrictInt | None = Field(None, ge=1, le=MAX_BATCHES)
    plans: StrictInt | None = Field(None, ge=1, le=MAX_PLANS)
    test_plans: StrictInt | None = Field(None, ge=1, le=MAX_PLANS)
    updates_per_step: float | None = Field(None, gt=0, le=MAX_UPDATES_PER_STEP, allow_inf_nan=False)
    n_envs: StrictInt | None = Field(None, ge=1, le=MAX_N_ENVS)

    def apply(self, base: TrainSpec) -> TrainSpec:
        return base.model_copy(update=self.model_dump(exclude_none=True))


class TrainSpec(_Strict):
    batches: StrictInt = Field(2, ge=1, le=MAX_BATCHES,
                               description="training batches; the best by test RATD is kept")
    plans: StrictInt = Field(200, ge=1, le=MAX_PLANS, description="training plans per batch (paper: 1000)")
    test_plans: StrictInt = Field(50, ge=1, le=MAX_PLANS,
                                  description="test plans after each batch (paper: 100)")
    updates_per_step: float = Field(1.0, gt=0, le=MAX_UPDATES_PER_STEP, allow_inf_nan=False,
                                    description="gradient updates per env step")
    n_envs: StrictInt = Field(1, ge=1, le=MAX_N_ENVS,
                              description="training envs stepped together, one batched forward "
                                          "pass for their actions (1: the paper's one env)")
    keep_untrained: bool = Field(False, description="also test the agent before training; "
                                 "kept when no trained batch beats it on the test plans (a "
                                 "residual learner is then never kept below its prior)")


#: what a map label may be: it names result folders and leaderboard rows
MAP_LABEL_PATTERN = PATH_NAME_PATTERN


class AgentSpec(_Strict):
    """One agent entry: a registry name, an optional label and parameters (both become part
    of the cell's folder name, so both follow :data:`PATH_NAME_PATTERN`)."""

    name: str = Field(pattern=PATH_NAME_PATTERN, max_length=MAX_NAME_LENGTH)
    label: str | None = Field(None, pattern=PATH_NAME_PATTERN, max_length=MAX_NAME_LENGTH)
    params: dict[str, Any] = Field(default_factory=dict)
    env: dict[str, Any] = Field(default_factory=dict)
    #: restrict this agent to some of the suite's train maps (by label, or name when the map
    #: has no label) / augmentations (default: all)
    train_maps: list[str] | None = None
    augmentations: list[str] | None = None
    #: this agent's training budget, over the suite's ``train`` (e.g. more plans for the grid world)
    train: TrainOverride | None = None
    #: env settings of this agent's *training* episodes only, over its env (the test plans that
    #: pick the kept batch and the evaluation keep the cell's): e.g. denser traffic in training
    #: than in evaluation. Settings that shape what the agent sees or does are refused.
    train_env: dict[str, Any] = Field(default_factory=dict)

    @field_validator("train_env")
    @classmethod
    def _train_env_keeps_the_spaces(cls, env: dict[str, Any]) -> dict[str, Any]:
        shaping = sorted(k for k in env if k in TRAIN_ENV_REFUSED)
        if shaping:
            raise ValueError(f"train_env sets {shaping[0]!r}, which changes what the agent sees or "
                             "does, so the trained agent could not be evaluated on the cell's env; "
                             "set it in `env` (both phases) instead")
        return env

    @property
    def display(self) -> str:
        return self.label or self.name


class PluginRef(_Strict):
    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class MapRef(PluginRef):
    """A map entry: a registry name, parameters and an optional label (what leaderboards,
    summaries, figures and the report call the map; default: the name)."""

    label: str | None = Field(None, pattern=MAP_LABEL_PATTERN, max_length=MAX_NAME_LENGTH)

    @property
    def display(self) -> str:
        return self.label or self.name

    def key_dump(self) -> dict[str, Any]:
        """The entry as it enters cell keys and plan seeds: without an unset label (keys of
        suites without map labels stay what they were)."""
        out = self.model_dump()
        if out.get("label") is None:
            out.pop("label", None)
        return out


class PlannerPair(_Strict):
    planner: str = "floyd"
    simplifier: str = "rdp"
    planner_params: dict[str, Any] = Field(default_factory=dict)
    simplifier_params: dict[str, Any] = Field(default_factory=dict)


class EvaluateSpec(_Strict):
    plans: StrictInt = Field(500, ge=1, le=MAX_PLANS,
                             description="evaluation plans per test map (paper: 10,000)")


class Suite(_Strict):
    # a folder name under results/: no path separators, no leading dot ("." or ".." escape)
    name: str = Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$", max_length=100)
    description: str = ""
    seeds: list[StrictInt] = Field(default_factory=lambda: [0], min_length=1)
    agents: list[AgentSpec] = Field(min_length=1)
    augmentations: list[str | PluginRef] = Field(default_factory=lambda: ["none"], min_length=1)
    planners: list[PlannerPair] = Field(default_factory=lambda: [PlannerPair()], min_length=1)
    train_maps: list[str | MapRef] = Field(min_length=1)
    test_maps: list[str | MapRef] = Field(min_length=1)
    env: dict[str, Any] = Field(default_factory=dict)
    #: env settings of the cross not to run, each a partial setting (as a CI matrix's exclude)
    exclude: list[dict[str, Any]] = Field(default_factory=list)
    train: TrainSpec = Field(default_factory=TrainSpec)
    evaluate: EvaluateSpec = Field(default_factory=EvaluateSpec)

    @field_validator("seeds", "augmentations", "train_maps", "test_maps", "planners")
    @classmethod
    def _no_repeats(cls, items: list[Any]) -> list[Any]:
        seen: list[str] = []
        for item in items:
            key = json.dumps(item.model_dump() if isinstance(item, BaseModel) else item,
                             sort_keys=True, default=str)
            if key in seen:
                raise ValueError(f"{item if not isinstance(item, BaseModel) else key} is listed "
                                 "twice; each entry must be unique")
            seen.append(key)
        return items

    @field_validator("env")
    @classmethod
    def _no_repeated_settings(cls, env: dict[str, Any]) -> dict[str, Any]:
        """A list crosses the suite: a value listed twice would run two cells into one folder
        (the same cell key), and with --jobs 2 two workers would write it at once."""
        for key, values in env.items():
            if not isinstance(values, list):
                continue
            seen: set[str] = set()
            for value in values:
                text = json.dumps(value, sort_keys=True, default=str)
                if text in seen:
                    raise ValueError(f"env {key} lists {value!r} twice; a list crosses the suite, "
                                     "so each of its values must be unique")
                seen.add(text)
        return env

    @field_validator("exclude")
    @classmethod
    def _exclude_names_listed_values(cls, exclude: list[dict[str, Any]], info: Any) -> list[dict[str, Any]]:
        """Each entry names env keys the suite lists, with values from those lists: an entry
        that could match nothing is a typo, refused rather than silently running every cell."""
        env = info.data.get("env") or {}
        for entry in exclude:
            if not entry:
                raise ValueError("an exclude entry is empty; give the env settings to leave out, "
                                 "e.g. {traffic_vessels: 0, traffic_behaviour: colreg}")
            for key, value in entry.items():
                listed = env.get(key)
                if not isinstance(listed, list):
                    raise ValueError(f"exclude names env {key}, which the suite's env does not "
                                     "list; exclude only values of list-valued env settings")
                if not any(v == value for v in listed):  # the test expand() applies
                    raise ValueError(f"exclude names env {key}: {value!r}, not one of the suite's "
                                     f"values {listed!r}")
        return exclude

    @field_validator("train_maps", "test_maps")
    @classmethod
    def _one_map_per_label(cls, items: list[Any], info: Any) -> list[Any]:
        """A label (or a bare name) stands for one map: two different entries that would show
        under one name are refused, within a list and between train_maps and test_maps."""
        seen: dict[str, dict[str, Any]] = {}
        if info.field_name == "test_maps":
            for item in info.data.get("train_maps") or []:
                ref = as_map_ref(item)
                seen.setdefault(ref.display, ref.key_dump())
        for item in items:
            ref = as_map_ref(item)
            other = seen.setdefault(ref.display, ref.key_dump())
            if other != ref.key_dump():
                raise ValueError(
                    f"two different maps are called {ref.display!r} ({_brief(other)} and "
                    f"{_brief(ref.key_dump())}); give each a distinct `label`, e.g. "
                    f"{{name: {ref.name}, label: {ref.name}-2, params: ...}}")
        return items

    @field_validator("agents")
    @classmethod
    def _unique_labels(cls, agents: list[AgentSpec]) -> list[AgentSpec]:
        labels = [a.display for a in agents]
        dupes = sorted({x for x in labels if labels.count(x) > 1})
        if dupes:
            raise ValueError(f"agent labels must be unique, repeated: {', '.join(dupes)} "
                             "(give each entry a distinct `label`)")
        return agents


def _brief(dump: dict[str, Any]) -> str:
    return json.dumps(dump, sort_keys=True, default=str)


def as_map_ref(item: str | PluginRef) -> MapRef:
    """A map entry as a :class:`MapRef` (a bare name has no parameters and no label)."""
    if isinstance(item, MapRef):
        return item
    if isinstance(item, str):
        return MapRef(name=item)
    return MapRef(name=item.name, params=item.params)


def as_ref(item: str | PluginRef) -> PluginRef:
    """A plugin entry as a :class:`PluginRef` (a bare name has no parameters)."""
    return PluginRef(name=item) if isinstance(item, str) else item
