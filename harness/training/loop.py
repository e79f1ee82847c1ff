"""Training and evaluation loops over *plans*, driving agents only through :class:`Agent`.

One Gymnasium episode is one intermediate goal (VesselNav "goal" mode) or one whole plan
(GridWorld); ``info["plan_ended"]`` says when a plan is over and ``info["plan_success"]``
whether it reached its destination. Both loops count plans, not episodes.

Training follows the paper's Algorithm 1: the agent acts for a whole episode, then the
augmentation turns the episode into the transitions to store, then the agent makes
``updates_per_step x episode length`` gradient updates (fractions carry over).

Exploration schedules see the fraction of *all* training plans done: a runner that trains
in batches (the paper: 40 x 1,000 plans) passes ``plan_offset`` and ``total_plans`` so that
epsilon decays over the first half of the whole run, not of each batch.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections import Counter
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from harness.agents.spec import Agent, action_type_of
from harness.augment import Augmentation, Transition, check_action_type, make_augmentation
from harness.errors import ConfigError


@dataclass
class Progress:
    """Reported to the ``progress`` callback after every ended plan."""

    phase: str  # "train" | "eval"
    plans_done: int
    plans_total: int
    episodes: int
    steps: int
    updates: int
    successes: int
    last_outcome: str
    plan_success: bool
    elapsed_s: float
    metrics: dict[str, float] = field(default_factory=dict)


ProgressFn = Callable[[Progress], None]


@dataclass
class TrainResult:
    """What a :func:`train` call did and where its time went."""

    plans: int
    episodes: int
    steps: int
    updates: int
    stored: int  # transitions handed to agent.observe (after augmentation)
    successes: int  # plans that succeeded while exploring
    outcomes: dict[str, int]  # final outcome of each episode
    wall_s: float
    update_s: float  # time inside agent.update()
    act_s: float
    env_s: float
    augment_s: float  # augmentation + agent.observe
    metrics: dict[str, float] = field(default_factory=dict)  # last update's metrics

    @property
    def ratd(self) -> float:
        return 100.0 * self.successes / self.plans if self.plans else 0.0

    @property
    def steps_per_s(self) -> float:
        return self.steps / self.wall_s if self.wall_s > 0 else float("nan")

    @property
    def non_update_fraction(self) -> float:
        """Share of the wall time spent outside gradient updates."""
        return 1.0 - self.update_s / self.wall_s if self.wall_s > 0 else float("nan")


class PlanRecord(NamedTuple):
    """One evaluation plan: where it started, where it was headed, where and how it ended."""

    origin: tuple[float, float]
    destination: tuple[float, float]
    end: tuple[float, float]
    outcome: str
    success: bool
    steps: int
    planned: float = float("nan")  # length of the planner's path (grid: shortest path), env units
    sailed: float = float("nan")  # length of the track actually sailed, env units
    #: collision-risk metrics with moving traffic (``env.plan_risk()``), else None
    risk: dict[str, Any] | None = None

    @property
    def spl(self) -> float:
        """Success weighted by path length (Anderson et al. 2018): planned / max(planned,
        sailed) on success, 0 on failure."""
        if not self.success:
            return 0.0
        longest = max(self.planned, self.sailed)
        return self.planned / longest if longest > 0 else 1.0


#: plans per evaluation whose :class:`PlanRecord` is kept (bounds result.json's size)
RECORD_PLANS = 500


@dataclass
class EvalResult:
    """RATD = 100 x successful plans / ended plans, on the plans of ``seed``."""

    ratd: float
    plans: int
    successes: int
    outcomes: dict[str, int]  # final outcome of each episode
    plan_outcomes: dict[str, int]  # final outcome of each plan's last episode
    episodes: int
    steps: int
    seed: int
    wall_s: float
    plan_results: list[bool] = field(default_factory=list)  # success per plan, in order
    #: where the first ``record_plans`` plans started, were headed and ended, and how
    #: (:func:`evaluate`); positions as the env reports them (lon/lat, or grid row/col)
    plan_records: list[PlanRecord] = field(default_factory=list)
    #: with moving traffic: the collision-risk metrics over every plan (:func:`risk_summary`)
    risk: dict[str, Any] | None = None

    def as_dict(self) -> dict[str, Any]:
        out = {"ratd": self.ratd, "plans": self.plans, "successes": self.successes,
               "outcomes": dict(self.outcomes), "plan_outcomes": dict(self.plan_outcomes),
               "episodes": self.episodes, "steps": self.steps, "seed": self.seed,
               "wall_s": self.wall_s}
        if self.risk is not None:
            out["risk"] = self.risk
        return out


def risk_summary(risks: list[dict[str, Any]]) -> dict[str, Any]:
    """The collision-risk metrics of every plan of an evaluation, summed: ``plans``,
    ``near_miss`` (plans with a near miss), ``min_distance_m_median`` (median over plans of
    the closest centre distance to traffic, metres), ``dcpa_m_median`` (median DCPA of the
    encounters when they were classified), ``encounters``, ``give_way``,
    ``compliant``, ``kinds`` (encounters per COLREG kind) and ``rules`` (per COLREG rule the
    encounters in which it applied and in which it was kept)."""
    kinds: Counter[str] = Counter()
    for r in risks:
        kinds.update(r.get("kinds", {}))
    dists = [r["min_distance_m"] for r in risks if math.isfinite(r["min_distance_m"])]
    dcpa = [d["dcpa_m"] for r in risks for d in r.get("details", [])]
    rules: dict[str, list[int]] = {}
    for r in risks:
        for k, (kept, n) in r.get("rules", {}).items():
            tally = rules.setdefault(k, [0, 0])
            tally[0] += int(kept)
            tally[1] += int(n)
    return {"plans": len(risks), "near_miss": sum(bool(r["near_miss"]) for r in risks),
            "rules": {k: {"kept": v[0], "applicable": v[1]}
                      for k, v in sorted(rules.items(), key=lambda kv: int(kv[0]))},
            "min_distance_m_median": float(np.median(dists)) if dists else None,
            "dcpa_m_median": float(np.median(dcpa)) if dcpa else None,
            "encounters": sum(int(r["encounters"]) for r in risks),
            "give_way": sum(int(r["give_way"]) for r in risks),
            "compliant": sum(int(r["compliant"]) for r in risks), "kinds": dict(sorted(kinds.items()))}


def check_plans(plans: int) -> int:
    """``plans`` as an int, or a :class:`ConfigError` when it is not a positive integer."""
    if isinstance(plans, bool) or not isinstance(plans, (int, np.integer)) or plans < 1:
        raise ConfigError(f"the number of plans must be a positive integer, got {plans!r}")
    return int(plans)


def check_budget(plans: int, plan_offset: int, total_plans: int | None,
                 updates_per_step: float) -> tuple[int, int]:
    """A training call's ``(plans, total plans of the run)``, or a one-line
    :class:`ConfigError` for a bad count, offset or update rate (every training loop)."""
    plans = check_plans(plans)
    total = int(total_plans) if total_plans is not None else plan_offset + plans
    if total < plan_offset + plans:
        raise ConfigError(f"total_plans ({total}) is smaller than plan_offset + plans "
                          f"({plan_offset + plans})")
    if updates_per_step < 0:
        raise ConfigError(f"updates_per_step must be >= 0, got {updates_per_step}")
    return plans, total


def outcome_of(info: Mapping[str, Any]) -> str:
    """The step's outcome (``info["outcome"]``; ``"normal"`` while the episode goes on)."""
    return str(info.get("outcome", "normal"))


def prepare_augmentation(augmentation: str | Augmentation | None, env: Any,
                         params: Mapping[str, Any] | None) -> Augmentation:
    """The augmentation built, checked against ``env``'s action type and bound to it."""
    aug = make_augmentation(augmentation, **dict(params or {}))
    action_type = getattr(env.unwrapped, "action_type", None) or action_type_of(env.action_space)
    check_action_type(aug, action_type)
    aug.bind(env)
    return aug


def learns_from_experience(agent: Agent) -> bool:
    """Whether the loops store and update (agents whose capabilities say ``learns: False``
    are only run)."""
    return bool(getattr(agent, "capabilities", {}).get("learns", True))


def train(agent: Agent, env: Any, plans: int, augmentation: str | Augmentation | None = "none",
          *, seed: int | None = None, updates_per_step: float = 1.0, plan_offset: int = 0,
          total_plans: int | None = None, augmentation_params: Mapping[str, Any] | None = None,
          progress: ProgressFn | None = None, max_steps: int | None = None) -> TrainResult:
    """Train ``agent`` on ``plans`` plans of ``env``.

    ``seed`` seeds the first ``env.reset`` (the plans then follow from it); ``None`` lets
    the environment continue its own stream. ``updates_per_step`` (default 1, the paper's)
    sets how many gradient updates follow each stored episode per step it lasted.
    ``plan_offset``/``total_plans`` place this call inside a longer run for the agent's
    exploration schedule (``agent.set_progress``). ``max_steps`` stops early at the end of
    the episode that reaches it. Agents whose capabilities say ``learns: False`` are run
    without storing or updating.
    """
    run = TrainingRun(agent, env, plans, augmentation, updates_per_step=updates_per_step,
                      plan_offset=plan_offset, total_plans=total_plans,
                      augmentation_params=augmentation_params, progress=progress)
    perf = time.perf_counter
    obs, info = env.reset(seed=seed) if seed is not None else env.reset()
    agent.begin_episode()
    while run.running:
        episode: list[Transition] = []
        while True:
            t0 = perf()
            action = agent.act(obs, explore=True)
            t1 = perf()
            next_obs, reward, terminated, truncated, info = env.step(action)
            t2 = perf()
            run.act_s += t1 - t0
            run.env_s += t2 - t1
            if run.learns:
                episode.append(Transition(obs, action, float(reward), next_obs, bool(terminated),
                                          bool(truncated), info))
            obs = next_obs
            run.steps += 1
            if terminated or truncated:
                break
        run.episode_ended(episode, env, outcome_of(info))
        if info.get("plan_ended", True):
            run.plan_ended(bool(info.get("plan_success", False)), outcome_of(info))
        if run.out_of_steps(max_steps):
            break
        if run.running:
            t0 = perf()
            obs, info = env.reset()
            run.env_s += perf() - t0
            agent.begin_episode()
    return run.result()


class EpisodeLearner:
    """What follows an ended episode in every training loop (the paper's Algorithm 1): the
    augmentation turns it into the transitions to store, the agent stores them, then makes
    ``updates_per_step x episode length`` gradient updates (fractions carry over). Counts
    stored transitions and updates and times both phases."""

    def __init__(self, agent: Agent, augmentation: Augmentation, updates_per_step: float):
        self.agent, self.augmentation, self.updates_per_step = agent, augmentation, updates_per_step
        self.stored = self.updates = 0
        self.augment_s = self.update_s = 0.0
        self.metrics: dict[str, float] = {}
        self._carry = 0.0

    def episode_ended(self, episode: list[Transition], env: Any) -> None:
        perf = time.perf_counter
        t0 = perf()
        batch = self.augmentation.augment(episode, env)
        self.agent.observe(batch)
        self.stored += len(batch)
        t1 = perf()
        self.augment_s += t1 - t0
        self._carry += self.updates_per_step * len(episode)
        n = int(self._carry)
        self._carry -= n
        for _ in range(n):
            m = self.agent.update()
            if m:
                self.updates += int(m.get("gradient_steps", 1))
                self.metrics = m
        self.update_s += perf() - t1

    def result(self, plans: int, episodes: int, steps: int, successes: int,
               outcomes: Mapping[str, int], wall_s: float, act_s: float, env_s: float) -> TrainResult:
        return TrainResult(plans, episodes, steps, self.updates, self.stored, successes,
                           dict(outcomes), wall_s, self.update_s, act_s, env_s, self.augment_s,
                           self.metrics)


class TrainingRun:
    """The set-up and bookkeeping every training loop shares (:func:`train`,
    :func:`harness.training.vec.train_vectorised`, :func:`harness.training.multi.train_multi`).

    Built at the start of a call: checks the budget (:func:`check_budget`), prepares the
    augmentation for ``env`` (:func:`prepare_augmentation`) and gives the agent its
    ``sample_transform``, starts the agent's schedule at ``plan_offset / total`` and the
    :class:`EpisodeLearner`. The loop then counts ``steps`` and the ``act_s`` / ``env_s``
    times itself, and reports ended episodes (:meth:`episode_ended`) and plans
    (:meth:`plan_ended`: the schedule moves on, ``progress`` is called); :meth:`result` is
    the :class:`TrainResult`.
    """

    def __init__(self, agent: Agent, env: Any, plans: int,
                 augmentation: str | Augmentation | None, *, updates_per_step: float,
                 plan_offset: int, total_plans: int | None,
                 augmentation_params: Mapping[str, Any] | None, progress: ProgressFn | None):
        self.plans, self.total = check_budget(plans, plan_offset, total_plans, updates_per_step)
        aug = prepare_augmentation(augmentation, env, augmentation_params)
        self.agent, self.plan_offset, self.progress = agent, plan_offset, progress
        self.learns = learns_from_experience(agent)
        agent.sample_transform = aug.sample_transform()
        agent.set_progress(plan_offset / self.total)
        self.learner = EpisodeLearner(agent, aug, updates_per_step)
        self.t_start = time.perf_counter()
        self.act_s = self.env_s = 0.0
        self.steps = self.episodes = self.successes = self.done_plans = 0
        self.outcomes: Counter[str] = Counter()

    @property
    def running(self) -> bool:
        """Fewer than ``plans`` plans have ended."""
        return self.done_plans < self.plans

    def out_of_steps(self, max_steps: int | None) -> bool:
        return max_steps is not None and self.steps >= max_steps

    def episode_ended(self, episode: list[Transition], env: Any, outcome: str) -> None:
        """Count the episode; a learning agent stores and learns from it
        (:meth:`EpisodeLearner.episode_ended`, ``env``: the one the augmentation sees)."""
        self.episodes += 1
        self.outcomes[outcome] += 1
        if self.learns:
            self.learner.episode_ended(episode, env)

    def plan_ended(self, success: bool, outcome: str) -> None:
        """Count the plan, move the agent's schedule on and report :class:`Progress`."""
        self.done_plans += 1
        self.successes += success
        self.agent.set_progress(min(self.plan_offset + self.done_plans, self.total) / self.total)
        if self.progress is not None:
            self.progress(Progress("train", min(self.done_plans, self.plans), self.plans,
                                   self.episodes, self.steps, self.learner.updates,
                                   self.successes, outcome, success,
                                   time.perf_counter() - self.t_start, dict(self.learner.metrics)))

    def result(self) -> TrainResult:
        return self.learner.result(self.done_plans, self.episodes, self.steps, self.successes,
                                   self.outcomes, time.perf_counter() - self.t_start,
                                   self.act_s, self.env_s)


@contextlib.contextmanager
def seeded_agent_rng(agent: Agent, seed: int) -> Iterator[None]:
    """Evaluation of stochastic agents is reproducible: their ``rng`` is reseeded, then restored."""
    rng = getattr(agent, "rng", None)
    if not isinstance(rng, np.random.Generator):
        yield
        return
    saved = rng.bit_generator.state
    rng.bit_generator.state = np.random.default_rng(seed).bit_generator.state
    try:
        yield
    finally:
        rng.bit_generator.state = saved


def planned_length(env: Any) -> float:
    """Length of the current plan's planned path: the planner's path on real maps, the
    shortest 4-connected path on the grid world; ``nan`` when the env does not say."""
    base = getattr(env, "unwrapped", env)
    plan = getattr(base, "plan", None)
    path = getattr(plan, "path", None)
    if path is not None:
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
    layout = getattr(base, "layout", None)
    start, goal = getattr(base, "position", None), getattr(base, "goal", None)
    if layout is None or start is None or goal is None:
        return float("nan")
    return float(_grid_distance(np.asarray(layout, dtype=bool), tuple(start), tuple(goal)))


def _grid_distance(walls: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    from collections import deque

    h, w = walls.shape
    dist = {start: 0}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        if (r, c) == goal:
            return dist[(r, c)]
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= nr < h and 0 <= nc < w and not walls[nr, nc] and (nr, nc) not in dist:
                dist[(nr, nc)] = dist[(r, c)] + 1
                queue.append((nr, nc))
    return float("nan")


def _point(value: Any) -> tuple[float, float] | None:
    try:
        a, b = value
        return (float(a), float(b))
    except (TypeError, ValueError):
        return None


def evaluate(agent: Agent, env: Any, plans: int, seed: int, *,
             progress: ProgressFn | None = None, explore: bool = False,
             record_plans: int = RECORD_PLANS) -> EvalResult:
    """RATD of ``agent`` (acting greedily unless ``explore``) on ``plans`` plans of ``seed``.

    The same ``seed`` gives the same plans on any agent (plans depend only on the seed), so
    results of different agents are comparable plan by plan (``plan_results``). The first
    ``record_plans`` plans are kept as :class:`PlanRecord` (origin, destination, end, outcome).
    """
    plans = check_plans(plans)
    t_start = time.perf_counter()
    steps = episodes = successes = 0
    outcomes: Counter[str] = Counter()
    plan_outcomes: Counter[str] = Counter()
    plan_results: list[bool] = []
    records: list[PlanRecord] = []
    risks: list[dict[str, Any]] = []
    with seeded_agent_rng(agent, seed):
        obs, info = env.reset(seed=int(seed))
        agent.begin_episode()
        origin, plan_steps, sailed = _point(info.get("position")), 0, 0.0
        destination = _point(info.get("destination", info.get("goal")))
        planned = planned_length(env) if record_plans > 0 else float("nan")
        while len(plan_results) < plans:
            while True:
                obs, _reward, terminated, truncated, info = env.step(agent.act(obs, explore=explore))
                steps += 1
                plan_steps += 1
                if len(records) < record_plans:  # the track length only while recording
                    here, before = _point(info.get("position")), _point(info.get("prev_position"))
                    if here is not None and before is not None:
                        sailed += math.hypot(here[0] - before[0], here[1] - before[1])
                if terminated or truncated:
                    break
            episodes += 1
            outcomes[outcome_of(info)] += 1
            plan_ended = bool(info.get("plan_ended", True))
            if plan_ended:
                ok = bool(info.get("plan_success", False))
                plan_results.append(ok)
                successes += ok
                plan_outcomes[outcome_of(info)] += 1
                end = _point(info.get("position"))
                # a mix's unwrapped env is the one of the plan in progress: look it up per plan
                risk_of = getattr(getattr(env, "unwrapped", env), "plan_risk", None)
                risk = risk_of() if risk_of is not None else None
                if risk is not None:
                    risks.append(risk)
                if len(records) < record_plans and None not in (origin, destination, end):
                    records.append(PlanRecord(origin, destination, end, outcome_of(info), ok,
                                              plan_steps, planned, sailed, risk))
                if progress is not None:
                    progress(Progress("eval", len(plan_results), plans, episodes, steps, 0,
                                      successes, outcome_of(info), ok, time.perf_counter() - t_start))
            if len(plan_results) < plans:
                obs, info = env.reset()
                agent.begin_episode()
                if plan_ended:  # a new plan starts here
                    origin, plan_steps, sailed = _point(info.get("position")), 0, 0.0
                    destination = _point(info.get("destination", info.get("goal")))
                    if len(records) < record_plans:
                        planned = planned_length(env)
    n = len(plan_results)
    return EvalResult(100.0 * successes / n, n, successes, dict(outcomes), dict(plan_outcomes),
                      episodes, steps, int(seed), time.perf_counter() - t_start, plan_results,
                      records, risk_summary(risks) if risks else None)
