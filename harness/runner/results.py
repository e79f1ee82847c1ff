"""The one schema of a cell's ``result.json``, and the one way to read it.

:func:`read_result` is what every reader of a results folder calls (the engine's ``--resume``,
the leaderboards, the report, ``compare``, ``claims``, ``plot``): it reads the file in bounded
time and memory (:func:`harness.files.read_json`: a regular file of at most
:data:`MAX_RESULT_BYTES`, so a ``result.json`` linked to ``/dev/zero`` or nested 100,000 levels
deep is refused) and validates it against :class:`OkResult` / :class:`FailedResult` — every
field a reader uses, with its type and range (outcome counts are integers in ``[0, plans]``,
``plans`` is at least 1, numbers are finite). A file that fails is *damaged*: readers leave it
out with a one-line warning naming it (:func:`result_problem` says what is wrong), and
``harness run --resume`` reruns the cell. Fields nobody reads are allowed through unchanged.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from harness.errors import HarnessError

__all__ = ["MAX_RESULT_BYTES", "MAX_SUITE_RECORD_BYTES", "FailedResult", "OkResult",
           "read_result", "read_suite_record", "result_problem", "valid_result"]

#: the largest result.json a reader opens (the committed ones are below 0.5 MB: per-plan
#: records of the first 500 plans of each test map)
MAX_RESULT_BYTES = 64_000_000
#: the largest suite.json (the suite text, at most 1 MB, JSON-escaped)
MAX_SUITE_RECORD_BYTES = 8_000_000
#: the most plans one evaluation may count (a sanity bound: budgets are far below it)
MAX_COUNT = 10**12

Count = Annotated[int, Field(strict=True, ge=0, le=MAX_COUNT)]
Finite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Name = Annotated[str, Field(strict=True)]


class _Open(BaseModel):
    """A record that may hold more fields than the readers use (kept as they are)."""

    model_config = ConfigDict(extra="allow", frozen=True)


class AgentRecord(_Open):
    name: Name
    display: Name
    params: dict[str, Any] = Field(default_factory=dict)
    env: dict[str, Any] = Field(default_factory=dict)


class PluginRecord(_Open):
    name: Name
    params: dict[str, Any] = Field(default_factory=dict)


class MapRecord(PluginRecord):
    label: Name | None = None


class PlannersRecord(_Open):
    planner: Name
    simplifier: Name
    planner_params: dict[str, Any] = Field(default_factory=dict)
    simplifier_params: dict[str, Any] = Field(default_factory=dict)


class ConfigRecord(_Open):
    suite: Name
    seed: Count
    agent: AgentRecord
    augmentation: PluginRecord
    planners: PlannersRecord
    train_map: MapRecord
    env: dict[str, Any] = Field(default_factory=dict)
    env_kind: Name = "nav"
    test_maps: list[MapRecord] = Field(default_factory=list)
    train: dict[str, Any] | None = None
    evaluate: dict[str, Any] | None = None


class PlanRecords(_Open):
    """Per-plan columns (``plan_records``); the columns a reader uses, when present, are
    lists of one entry per recorded plan."""

    origin: list[Annotated[list[Finite], Field(min_length=2, max_length=2)]] = Field(default_factory=list)
    destination: list[Annotated[list[Finite], Field(min_length=2, max_length=2)]] = Field(default_factory=list)
    end: list[Annotated[list[Finite], Field(min_length=2, max_length=2)]] = Field(default_factory=list)
    outcome: list[Name] = Field(default_factory=list)
    success: list[Annotated[bool, Field(strict=True)]] = Field(default_factory=list)
    planned: list[Finite | None] = Field(default_factory=list)
    sailed: list[Finite | None] = Field(default_factory=list)

    @model_validator(mode="after")
    def _same_lengths(self) -> PlanRecords:
        n = len(self.success)
        for name in ("planned", "sailed"):
            if getattr(self, name) and len(getattr(self, name)) != n:
                raise ValueError(f"plan_records.{name} has {len(getattr(self, name))} entries, "
                                 f"success {n}")
        if self.end and not (len(self.end) == len(self.outcome) == len(self.success)):
            raise ValueError("plan_records.end, outcome and success differ in length")
        return self


class RuleTally(_Open):
    kept: Count = 0
    applicable: Count = 0

    @model_validator(mode="after")
    def _kept_within(self) -> RuleTally:
        if self.kept > self.applicable:
            raise ValueError(f"a rule kept in {self.kept} encounters of {self.applicable}")
        return self


class RiskRecord(_Open):
    rules: dict[str, RuleTally] | None = None  # COLREG rule number -> its tally
    plans: Count = 0
    near_miss: Count = 0
    encounters: Count = 0
    give_way: Count = 0
    compliant: Count = 0
    min_distance_m_median: Finite | None = None


class ScenarioRecord(_Open):
    name: Name


class EvaluationRecord(_Open):
    plans: Annotated[int, Field(strict=True, ge=1, le=MAX_COUNT)]
    successes: Count
    ratd: Finite | None = None
    outcomes: dict[str, Count] = Field(default_factory=dict)
    episode_outcomes: dict[str, Count] = Field(default_factory=dict)
    steps: Count = 0
    plan_records: PlanRecords | None = None  # the JSON layout (harness 0.x)
    recorded: Count | None = None  # the Parquet layout: rows in plans.parquet
    risk: RiskRecord | None = None
    scenarios: list[ScenarioRecord] | None = None

    @model_validator(mode="after")
    def _counts_within_plans(self) -> EvaluationRecord:
        if self.successes > self.plans:
            raise ValueError(f"successes ({self.successes}) is more than plans ({self.plans})")
        over = {k: v for k, v in self.outcomes.items() if v > self.plans}
        if over:
            raise ValueError(f"outcome counts {over} are more than plans ({self.plans})")
        if self.risk is not None and self.risk.compliant > self.risk.give_way:
            raise ValueError("risk.compliant is more than risk.give_way")
        return self


class CurvePoint(_Open):
    train_plans: Count
    test_ratd: Finite
    batch: Count | None = None
    train_ratd: Finite | None = None


class OkResult(_Open):
    """A finished cell."""

    cell: Name
    status: Literal["ok"]
    config: ConfigRecord
    evaluation: dict[str, EvaluationRecord]
    dirname: Name | None = None
    training_curve: list[CurvePoint] = Field(default_factory=list)
    best_test_ratd: Finite | None = None
    train_steps: Count = 0
    wall_s: Annotated[float, Field(strict=True, ge=0, allow_inf_nan=False)] = 0.0
    hyperparameters: dict[str, Any] | None = None
    packages: dict[str, Any] | None = None
    cpu: dict[str, Any] | None = None


class FailedResult(_Open):
    """A cell that failed (its traceback in ``error``)."""

    cell: Name
    status: Literal["failed"]
    error: Any = ""
    dirname: Name | None = None


_RESULT = TypeAdapter(Annotated[OkResult | FailedResult, Field(discriminator="status")])


def result_problem(res: Any) -> str | None:
    """Why a parsed result.json is not a result of `harness run` (``None`` when it is one)."""
    if not isinstance(res, dict):
        return f"not a JSON object ({type(res).__name__})"
    try:
        _RESULT.validate_python(res)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"] if p not in ("ok", "failed")) or "(top level)"
        more = f" (+{exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        return f"{where}: {err['msg']}{more}"
    except RecursionError:
        return "nested too deeply"
    return None


def valid_result(res: Any) -> bool:
    """Whether a parsed result.json has the shape the readers read (anything else is treated
    as missing: reported, and rerun by ``--resume``)."""
    return result_problem(res) is None


def read_result(path: str | Path) -> tuple[dict[str, Any] | None, str | None]:
    """``(result, None)`` for a valid ``result.json`` at ``path``, ``(None, problem)``
    otherwise (missing, not a regular file, too large, not JSON, not the schema)."""
    from harness.files import read_json

    try:
        res = read_json(path, MAX_RESULT_BYTES, "result file")
    except HarnessError as exc:  # the caller names the file: say only what is wrong with it
        return None, str(exc).replace(f"result file {path} ", "", 1)
    problem = result_problem(res)
    return (None, problem) if problem else (res, None)


def read_suite_record(out_dir: str | Path) -> str | None:
    """The suite text a results folder's ``suite.json`` holds, or ``None`` when the file is
    missing or damaged (not a regular file, too large, not JSON, no ``suite`` string)."""
    from harness.files import read_json

    try:
        meta = read_json(Path(out_dir) / "suite.json", MAX_SUITE_RECORD_BYTES, "suite record")
    except HarnessError:
        return None
    text = meta.get("suite") if isinstance(meta, dict) else None
    return text if isinstance(text, str) else None
