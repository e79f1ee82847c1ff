"""``harness/MultiVesselNav-v0``: a PettingZoo ParallelEnv where every vessel is an agent.

``ego`` learning vessels sail plans exactly as in ``harness/VesselNav-v0`` (origin,
destination, planner path, intermediate goals, the same actions, rewards and outcomes; the
plans, goals, land checks and view rasters come from an internal
:class:`~harness.envs.vessel_nav.VesselNavEnv`), among AIS vessels that follow their
recorded (or synthetic) tracks, resampled to the simulation time step. With
``traffic_agents=True`` the AIS vessels present at the start are learning agents too, their
plan being their own track. Each agent observes its own 51 x 51 local view in which every
other vessel is drawn at its current position; a vessel–vessel contact is the outcome
``hit_vessel``; an agent leaves ``agents`` when its plan ends. See docs/multi-vessel.md.

Per step all views come from one batched cut (:func:`harness.envs.views.local_views`) of
one raster holding every vessel, and every move is checked in one vectorised pass (land
fast path by a summed-area table, exact pixel traversal only near land; all vessel pairs
as swept relative segments).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from harness.envs import geometry
from harness.envs.render import render_multi_frame
from harness.envs.vessel_nav import (
    _GOAL_PAINT,
    PLAN_FAILURES,
    Plan,
    VesselNavEnv,
    _choice,
    _number,
)
from harness.envs.views import (
    GOAL,
    LAND,
    OBSTACLE,
    WATER,
    disc_pixels_many,
    local_views,
    window_view,
)
from harness.errors import ConfigError, MapError

__all__ = ["MultiVesselNavEnv", "AgentEnv", "OUTCOMES", "INFO_FORMATS", "numeric_info"]

GOAL_VALUE = GOAL  # the goal's pixel value (harness.agent.EnvSpec reads module GOAL)

#: outcomes, as in VesselNav plus ``hit_vessel`` (a contact with another moving vessel)
OUTCOMES = ("normal", "arrive_target", "arrive_destination", "hit_land", "hit_obstacle",
            "hit_vessel", "vanish_target", "timeout")

#: ``infos="full"`` (default): the keys the harness's own loops read, outcome names as strings;
#: ``infos="numeric"``: the same set of keys at reset and at every step, all numbers or float
#: arrays (what TorchRL's ``PettingZooWrapper`` builds tensor specs from): ``outcome`` is the
#: index into :data:`OUTCOMES`, ``role`` the index into :data:`ROLES` (0 ego, 1 an AIS vessel
#: agent), ``hit``
#: 1 when another vessel was hit
INFO_FORMATS = ("full", "numeric")
ROLES = ("ego", "ais")


def numeric_info(info: dict[str, Any]) -> dict[str, Any]:
    """An info dict of ``infos="full"`` (at reset or after a step) as ``infos="numeric"``."""
    def point(value: Any) -> np.ndarray:
        return np.asarray(value if value is not None else (np.nan, np.nan), dtype=np.float64)

    return {
        "outcome": np.int64(OUTCOMES.index(info.get("outcome", "normal"))),
        "plan_id": np.int64(info.get("plan_id", -1)),
        "plan_ended": bool(info.get("plan_ended", False)),
        "plan_success": bool(info.get("plan_success", False)),
        "episode_in_plan": np.int64(info.get("episode_in_plan", 0)),
        "step_in_episode": np.int64(info.get("step_in_episode", 0)),
        "episode_terminated": bool(info.get("episode_terminated", False)),
        "episode_truncated": bool(info.get("episode_truncated", False)),
        "episode_ended": bool(info.get("episode_ended", False)),
        "t": np.int64(info.get("t", 0)),
        "role": np.int64(ROLES.index(info.get("role", "ego"))),
        "hit": bool(info.get("hit", "")),
        "position": point(info.get("position")),
        "goal": point(info.get("goal")),
    }
_NORMAL, _TARGET, _DEST, _LAND, _OBST, _VESSEL, _VANISH, _TIMEOUT = range(8)
MULTI_PLAN_FAILURES = PLAN_FAILURES | {"hit_vessel"}
TRAFFIC_KINDS = ("synthetic", "ais", "none")
#: VesselNav parameters the multi-vessel env passes through to its internal VesselNavEnv
_NAV_PARAMS = ("action_type", "velocity", "d_max", "d_min", "agent_radius", "goal_radius",
               "obstacle_radius", "view_size", "goal_box", "max_steps", "max_episodes",
               "view_channels", "goal_draw_scale", "reward_arrive", "reward_land",
               "reward_obstacle", "reward_vanish", "reward_goal_coef", "reward_land_coef",
               "reward_step", "plan_attempts")

_INT_TYPES = (int, np.int64, np.int32, np.intp)
_SAT: weakref.WeakKeyDictionary[Any, dict[int, np.ndarray]] = weakref.WeakKeyDictionary()


def _land_sat(geomap: Any, land: np.ndarray, pad: int) -> np.ndarray:
    """Summed-area table of the padded land raster (land count of any box in O(1))."""
    per = _SAT.setdefault(geomap, {})
    sat = per.get(pad)
    if sat is None:
        sat = np.zeros((land.shape[0] + 1, land.shape[1] + 1), np.int32)
        np.cumsum(np.cumsum(land, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
        per[pad] = sat
    return sat


@dataclass(eq=False)
class _Vessel:
    """A controlled vessel's plan and counters."""

    name: str
    index: int
    role: str  # "ego" | "ais"
    plan: Plan
    waypoints: np.ndarray
    wp_next: int = 0
    goal: tuple[float, float] = (0.0, 0.0)
    episode_in_plan: int = 0
    step_in_episode: int = 0
    goal_patch: np.ndarray = None  # type: ignore[assignment]
    alive: bool = True
    mmsi: int = 0
    pos_time: dict[tuple[float, float], int] = None  # type: ignore[assignment]
    trajectory: list[tuple[float, float]] = None  # type: ignore[assignment]


class MultiVesselNavEnv(ParallelEnv):
    """Vessel navigation with moving traffic (``harness/MultiVesselNav-v0``).

    Parameters (besides every VesselNav parameter of :data:`_NAV_PARAMS`, which mean the
    same here): ``ego`` learning vessels; ``traffic`` ``"synthetic"`` (default without
    ``ais``), ``"ais"`` (``ais``: a CSV/NMEA path, an :class:`~harness.ais.AISData` or
    :class:`~harness.ais.Tracks`) or ``"none"``; ``traffic_vessels`` (synthetic: vessels
    generated, default 20; AIS: at most this many of the vessels present at the start,
    default all tracks); ``traffic_agents`` (the AIS vessels present at the start are
    learning agents); ``time_step`` seconds per step; ``obstacles`` static obstacle
    vessels per episode; ``episode`` ``"goal"``/``"plan"`` (what ``info
    ["episode_terminated"]`` means for learning); ``max_cycles`` steps per episode. See
    docs/multi-vessel.md.
    """

    metadata = {"name": "multi_vessel_v0", "render_modes": ["rgb_array"], "render_fps": 10,
                "is_parallelizable": True}

    def __init__(
        self,
        map: Any = "halifax",
        map_params: dict[str, Any] | None = None,
        planner: Any = "floyd",
        planner_params: dict[str, Any] | None = None,
        simplifier: Any = "rdp",
        simplifier_params: dict[str, Any] | None = None,
        ego: int = 4,
        traffic: str | None = None,
        ais: Any = None,
        traffic_vessels: int | None = None,
        traffic_agents: bool = False,
        traffic_duration: float = 7200.0,
        traffic_speed: tuple[float, float] | list[float] = (5.0, 15.0),
        traffic_seed: int = 0,
        time_step: float = 20.0,
        ais_max_gap: float = 900.0,
        ais_max_speed: float = 50.0,
        obstacles: int = 0,
        reward_vessel: float | None = None,
        max_cycles: int | None = None,
        episode: str = "goal",
        infos: str = "full",
        render_mode: str | None = None,
        seed: int | None = None,
        **vessel_params: Any,
    ):
        unknown = sorted(set(vessel_params) - set(_NAV_PARAMS))
        if unknown:
            raise ConfigError(f"MultiVesselNav has no parameter {', '.join(_reprs(unknown))}; "
                              "see docs/multi-vessel.md for the parameters")
        self.n_ego = _number("ego", ego, low=0, strict=False, integer=True)
        self.episode_mode = _choice("episode", episode, ("goal", "plan"))
        self.info_format = _choice("infos", infos, INFO_FORMATS)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.time_step = float(_number("time_step", time_step, low=0.0))
        self.max_cycles = (None if max_cycles is None
                           else _number("max_cycles", max_cycles, low=0, integer=True))
        self.traffic_agents = bool(traffic_agents)
        if traffic is None:
            traffic = "ais" if ais is not None else "synthetic"
        self.traffic_kind = _choice("traffic", traffic, TRAFFIC_KINDS)
        if self.traffic_kind == "ais" and ais is None:
            raise ConfigError("traffic='ais' needs ais=<path to an AIS CSV or NMEA file>; "
                              "use traffic='synthetic' for maps without AIS data")
        if self.traffic_kind != "ais" and ais is not None:
            raise ConfigError(f"ais= is only used with traffic='ais' (got traffic={traffic!r})")
        self.traffic_vessels = (None if traffic_vessels is None else
                                _number("traffic_vessels", traffic_vessels, low=0, strict=False,
                                        integer=True))
        if self.n_ego == 0 and not self.traffic_agents:
            raise ConfigError("ego must be >= 1 (or set traffic_agents=True)")
        self._default_seed = None if seed is None else _number("seed", seed, low=0, strict=False,
                                                               integer=True)

        # -- the single-vessel env provides the map, planner, plans, goals and rasters ----
        self._nav = nav = VesselNavEnv(map=map, map_params=map_params, planner=planner,
                                       planner_params=planner_params, simplifier=simplifier,
                                       simplifier_params=simplifier_params, obstacles=obstacles,
                                       episode="plan", **vessel_params)
        self.geomap = nav.geomap
        self.action_type = nav.action_type
        self.action_directions = nav.action_directions
        self.view_channels = nav.view_channels
        self.view_size, self.half, self.pad = nav.view_size, nav.half, nav.pad
        self.velocity = nav.velocity
        self.agent_radius, self.obstacle_radius = nav.agent_radius, nav.obstacle_radius
        self.goal_radius, self.goal_draw_scale = nav.goal_radius, nav.goal_draw_scale
        self.max_steps, self.max_episodes = nav.max_steps, nav.max_episodes
        self.rewards = dict(nav.rewards)
        self.rewards["reward_vessel"] = float(_number("reward_vessel", reward_vessel)) \
            if reward_vessel is not None else self.rewards["reward_obstacle"]
        self.n_obstacles = nav.n_obstacles
        self._md = nav._md
        self._sat = _land_sat(self.geomap, self._md.land, self.pad)
        self._wp = self._md.base.shape[1]
        self._delta_table = np.asarray(nav._deltas, float) if nav._deltas else None
        # the largest move of any vessel in one step (px): traffic up to 40 kn
        self._max_move_px = (math.sqrt(2) * nav.velocity
                             + 40.0 * self.time_step / 216_000.0 / math.cos(math.radians(
                                 min(abs(self.geomap.bbox[2]), abs(self.geomap.bbox[3]), 85.0)))
                             ) / nav.resolution
        self._r_contact = nav._r_obs_contact  # px: every other vessel is an obstacle vessel
        self._r_goal_contact = nav._r_goal_contact
        self._r_draw = nav._r_obs_draw
        self._clear_o, self._clear_d = nav._clearances()
        self._base_flat = self._md.base.reshape(-1)
        self._ep_raster = self._md.base.copy()  # + the episode's static obstacles
        self._ep_flat = self._ep_raster.reshape(-1)
        self._work = self._md.base.copy()  # + every vessel, for the step's views
        self._work_flat = self._work.reshape(-1)
        self._windows = window_view(self._work, self.view_size)
        self._static_patch = np.zeros(0, np.intp)
        self._static_y = self._static_x = np.zeros(0)
        self._static = np.zeros((0, 2))

        # -- traffic -------------------------------------------------------------------
        self.traffic = None
        if self.traffic_kind == "synthetic":
            from harness.ais import resample_tracks, synthetic_traffic

            n = 20 if self.traffic_vessels is None else self.traffic_vessels
            if n:
                speed = tuple(float(v) for v in traffic_speed)
                data = synthetic_traffic(self.geomap, n, float(traffic_duration),
                                         seed=int(traffic_seed), speed_kn=speed,  # type: ignore[arg-type]
                                         report_interval=self.time_step, planner=nav.planner)
                self.traffic = resample_tracks(data, self.time_step, max_gap_s=ais_max_gap)
        elif self.traffic_kind == "ais":
            from harness.ais import Tracks, load_traffic

            if isinstance(ais, Tracks):
                if abs(ais.time_step - self.time_step) > 1e-9:
                    raise ConfigError(f"the AIS tracks were resampled to {ais.time_step} s, the "
                                      f"env's time_step is {self.time_step} s")
                self.traffic = ais
            else:
                self.traffic = load_traffic(ais, self.geomap, self.time_step,
                                            max_gap_s=float(ais_max_gap),
                                            max_speed_kn=float(ais_max_speed))
        self.traffic_report = None if self.traffic is None else self.traffic.report
        if self.traffic is not None:
            counts = self.traffic.counts()
            self._traffic_counts = counts
            peak = int(counts.max()) if counts.size else 0
        else:
            self._traffic_counts = np.zeros(0, np.int64)
            peak = 0
        if self.traffic_agents:
            if self.traffic is None:
                raise ConfigError("traffic_agents=True needs traffic ('synthetic' or 'ais')")
            self.n_ais_agents = peak if self.traffic_vessels is None else min(peak, self.traffic_vessels)
        else:
            self.n_ais_agents = 0

        # -- agents and spaces -------------------------------------------------------------
        self.possible_agents = ([f"ego_{i}" for i in range(self.n_ego)]
                                + [f"ais_{j}" for j in range(self.n_ais_agents)])
        self.agent_name_mapping = {a: i for i, a in enumerate(self.possible_agents)}
        obs_space = nav.observation_space
        self.observation_spaces = {a: spaces.Box(0, 255, obs_space.shape, np.uint8)
                                   for a in self.possible_agents}
        self.action_spaces = {a: (spaces.Discrete(nav.action_space.n)
                                  if isinstance(nav.action_space, spaces.Discrete)
                                  else spaces.Box(-1.0, 1.0, (2,), np.float32))
                              for a in self.possible_agents}
        self.agents: list[str] = []
        n = len(self.possible_agents)
        self._pos = np.zeros((n, 2))
        self._goals = np.zeros((n, 2))
        self._dests = np.zeros((n, 2))
        self._vessels: list[_Vessel | None] = [None] * n
        self._live = np.zeros(0, np.intp)
        self._scripted = np.zeros(0, np.int64)
        self._records: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._plan_seed = 0
        self._seeded = False
        self._episode_index = 0
        self._plan_counter = 0
        self._s0 = 0
        self._t = 0
        self.plans_ended = 0
        self.plans_succeeded = 0
        self._agent_envs: dict[str, AgentEnv] = {}

    # ==================================================================================
    # PettingZoo API
    # ==================================================================================
    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    @property
    def unwrapped(self) -> MultiVesselNavEnv:
        return self

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode: ``ego`` new plans (the plan sequence depends only on the seed of
        the last seeded reset and the episode number), traffic from a start step drawn the
        same way. ``options``: ``plans`` — a list of plan dicts (keys of
        :meth:`VesselNavEnv.set_plan`) for the egos; ``obstacles`` — the static obstacles;
        ``traffic_start`` — the traffic step to start at."""
        if seed is None and self._default_seed is not None and not self._seeded:
            seed = self._default_seed
        if seed is not None or not self._seeded:
            ss = np.random.SeedSequence(seed) if seed is not None else np.random.SeedSequence()
            self._plan_seed = int(np.random.default_rng(ss).integers(0, 2**63 - 1))
            self._seeded = True
            self._episode_index = 0
            self._plan_counter = 0
            nav = self._nav
            nav._plan_seed, nav._batch, nav._pending_plan = self._plan_seed, None, None
        options = dict(options or {})
        e = self._episode_index
        self._episode_index += 1
        rng = np.random.default_rng(np.random.SeedSequence(self._plan_seed, spawn_key=(1 << 20, e)))
        self._t = 0
        self._records = []

        # -- traffic -------------------------------------------------------------------
        tr = self.traffic
        agent_tracks = np.zeros(0, np.int64)
        self._scripted = np.zeros(0, np.int64)
        self._s0 = 0
        if tr is not None:
            s0 = options.get("traffic_start")
            self._s0 = int(s0) if s0 is not None else self._draw_start(rng)
            present = tr.present(self._s0)
            if self.traffic_vessels is not None and self.traffic_kind == "ais":
                k = min(self.traffic_vessels, len(present))
                chosen = np.sort(rng.choice(present, k, replace=False)) if k else present[:0]
            else:
                chosen = np.arange(len(tr))
            if self.traffic_agents:
                agent_tracks = np.intersect1d(chosen, present)[:self.n_ais_agents]
            self._scripted = np.setdiff1d(chosen, agent_tracks)
        tk0, tq0 = self._traffic_now(self._s0)

        # -- plans ---------------------------------------------------------------------
        given = options.get("plans")
        plans: list[Plan] = []
        static = options.get("obstacles")
        static = None if static is None else np.asarray(static, float).reshape(-1, 2)
        nav = self._nav
        if given is not None:
            if len(given) != self.n_ego:
                raise ConfigError(f"options['plans'] has {len(given)} plans for {self.n_ego} egos")
            for p in given:
                p = dict(p)
                nav.set_plan(p.pop("origin"), p.pop("destination"), **p)
                plan, _ = nav._make_plan(self._plan_counter)
                self._plan_counter += 1
                plans.append(plan)
            if static is None:
                static = plans[0].obstacles if plans else np.zeros((0, 2))
        else:
            _, tq_next = self._traffic_now(self._s0 + 1)
            plans, static = self._sample_plans(static, np.vstack([tq0, tq_next]))
        self._install_static(static)

        # -- vessels ---------------------------------------------------------------------
        self._vessels = [None] * len(self.possible_agents)
        live = []
        for i, plan in enumerate(plans):
            self._start_vessel(i, f"ego_{i}", "ego", plan)
            live.append(i)
        for j, ti in enumerate(agent_tracks):
            assert tr is not None
            self._start_vessel(self.n_ego + j, f"ais_{j}", "ais", self._track_plan(int(ti)),
                               mmsi=int(tr.mmsi[ti]))
            live.append(self.n_ego + j)
        self._live = np.asarray(live, np.intp)
        self.agents = [self.possible_agents[i] for i in live]
        keys = np.concatenate([self._live, len(self.possible_agents) + tk0]).astype(np.int64)
        q = np.vstack([self._pos[self._live], tq0])
        self._records.append((keys, q, q))
        obs = self._observe(self._live, q, len(self._live))
        infos = {}
        for i in self._live:
            v = self._vessels[i]
            assert v is not None
            v.pos_time[tuple(self._pos[i])] = 0
            infos[v.name] = {"plan_id": v.plan.plan_id, "position": tuple(self._pos[i]),
                             "goal": v.goal, "destination": v.plan.destination,
                             "episode_in_plan": v.episode_in_plan, "role": v.role,
                             "mmsi": v.mmsi}
        if self.info_format == "numeric":
            infos = {a: numeric_info(i) for a, i in infos.items()}
        return {self.possible_agents[i]: obs[k] for k, i in enumerate(self._live)}, infos

    def step(self, actions: dict[str, Any]):
        """Move every agent in ``agents`` by its action (all at once) and the traffic by one
        step; returns PettingZoo's five dicts for the agents that were alive. ``infos[a]``
        has VesselNav's keys plus ``episode_terminated`` / ``episode_truncated`` /
        ``episode_ended`` (what a single-agent env in the episode mode would say), ``t``,
        ``role`` and ``hit`` (the vessel hit, or "")."""
        if not self.agents:
            raise RuntimeError("step() called with no agents left; call reset() first")
        live = self._live
        n = len(live)
        nav = self._nav
        names = self.possible_agents
        stray = set(actions) - set(self.agent_name_mapping)
        if stray:
            raise ValueError(f"actions for unknown agents {sorted(stray)}")
        try:
            acts = [actions[names[i]] for i in live.tolist()]
        except KeyError as exc:
            raise ValueError(f"no action for agent {exc.args[0]!r}; every agent in env.agents "
                             "must act") from None
        table = self._delta_table
        if table is not None and all(type(a) in _INT_TYPES for a in acts):
            idx = np.asarray(acts, dtype=np.intp)
            if idx.size and (idx.min() < 0 or idx.max() >= len(table)):
                nav._action_delta(acts[int(np.flatnonzero((idx < 0) | (idx >= len(table)))[0])])
            deltas = table[idx]
        else:
            deltas = np.array([nav._action_delta(a) for a in acts], dtype=float).reshape(n, 2)
        p0 = self._pos[live]
        p1 = p0 + deltas
        goals = self._goals[live]
        s = self._s0 + self._t
        tk1, tq1 = self._traffic_now(s + 1)
        # movers: the controlled vessels first, then the traffic present at the step's end
        q0 = np.vstack([p0, self._traffic_at(s, tk1)]) if len(tk1) else p0
        q1 = np.vstack([p1, tq1]) if len(tk1) else p1
        rewards, codes, hit = self._evaluate(p0, p1, goals, self._dests[live], q0, q1,
                                             np.arange(n))
        self._t += 1
        t = self._t
        self._pos[live] = p1
        keys = np.concatenate([live, len(names) + tk1]).astype(np.int64)
        self._records.append((keys, q0, q1))
        obs, rew, terms, truncs, infos = {}, {}, {}, {}, {}
        ended: set[int] = set()
        mode_goal = self.episode_mode == "goal"
        cycles_over = self.max_cycles is not None and t >= self.max_cycles
        p0l, p1l, gl = p0.tolist(), p1.tolist(), goals.tolist()
        codes_l, rew_l, hit_l = codes.tolist(), rewards.tolist(), hit.tolist()
        vessels, max_steps = self._vessels, self.max_steps
        for k, i in enumerate(live.tolist()):
            v = vessels[i]
            assert v is not None
            code = codes_l[k]
            pos = (p1l[k][0], p1l[k][1])
            v.step_in_episode += 1
            term = trunc = plan_ended = success = ep_term = ep_trunc = False
            if code == _NORMAL:
                if v.step_in_episode >= max_steps:
                    code = _TIMEOUT
                    trunc = plan_ended = ep_trunc = True
            elif code == _TARGET:
                if v.episode_in_plan >= self.max_episodes:
                    trunc = plan_ended = True
                    ep_term, ep_trunc = mode_goal, not mode_goal
                else:
                    ep_term = mode_goal
                    self._next_goal(v, pos)
            elif code == _DEST:
                term = plan_ended = success = ep_term = True
            else:  # hit_land, hit_obstacle, hit_vessel, vanish_target
                term = plan_ended = ep_term = True
            if cycles_over and not plan_ended:
                trunc = plan_ended = ep_trunc = True
                ep_term = False
                if code == _NORMAL:
                    code = _TIMEOUT
            v.pos_time[pos] = t
            if v.trajectory is not None:
                v.trajectory.append(pos)
            if plan_ended:
                v.alive = False
                ended.add(i)
                if v.role == "ego":
                    self.plans_ended += 1
                    self.plans_succeeded += success
            name = names[i]
            h = hit_l[k]
            rew[name] = rew_l[k]
            terms[name] = term
            truncs[name] = trunc
            infos[name] = {
                "outcome": OUTCOMES[code], "plan_id": v.plan.plan_id, "plan_ended": plan_ended,
                "plan_success": success, "position": pos, "prev_position": (p0l[k][0], p0l[k][1]),
                "goal": (gl[k][0], gl[k][1]), "episode_in_plan": v.episode_in_plan,
                "step_in_episode": v.step_in_episode, "episode_terminated": ep_term,
                "episode_truncated": ep_trunc, "episode_ended": ep_term or ep_trunc,
                "t": t, "role": v.role, "hit": self._vessel_name(int(keys[h])) if h >= 0 else "",
            }
        # the views come after the bookkeeping: a reached goal is replaced by the next one
        obs_batch = self._observe(live, q1, n)
        for k, i in enumerate(live.tolist()):
            obs[names[i]] = obs_batch[k]
        if ended:
            self._live = np.asarray([i for i in live.tolist() if i not in ended], np.intp)
            self.agents = [names[i] for i in self._live]
        if self.info_format == "numeric":
            infos = {a: numeric_info(i) for a, i in infos.items()}
        return obs, rew, terms, truncs, infos

    def render(self) -> np.ndarray | None:
        """``render_mode="rgb_array"``: the map with every vessel, the egos' plans and goals,
        beside the local views of up to four agents."""
        if self.render_mode != "rgb_array":
            return None
        return render_multi_frame(self)

    def close(self) -> None:
        return None

    def state(self) -> np.ndarray:
        """``(n, 2)`` lon/lat of every vessel present (agents first, then traffic)."""
        return self._records[-1][2].copy() if self._records else np.zeros((0, 2))

    # ==================================================================================
    # single-agent views of one controlled vessel (agents, augmentations)
    # ==================================================================================
    def agent_env(self, agent: str | None = None) -> AgentEnv:
        """The single-agent interface of ``agent`` (default: the first possible agent):
        spaces, ``action_type``, ``rotate_action`` and, for goal relabelling,
        ``local_view`` / ``evaluate_transition`` / ``goal_in_view`` with the other vessels
        where they were at that moment. Build agents with ``make_agent(name, env.agent_env())``."""
        agent = self.possible_agents[0] if agent is None else agent
        if agent not in self.agent_name_mapping:
            raise ConfigError(f"no agent {agent!r}; possible agents: {self.possible_agents}")
        ae = self._agent_envs.get(agent)
        if ae is None:
            ae = self._agent_envs[agent] = AgentEnv(self, agent)
        return ae

    def rotate_action(self, action: Any, k: int) -> Any:
        return self._nav.rotate_action(action, k)

    def vessel_positions(self) -> dict[str, tuple[float, float]]:
        """Every vessel present now: agent names and ``mmsi_<MMSI>`` for traffic."""
        if not self._records:
            return {}
        keys, _, q1 = self._records[-1]
        return {self._vessel_name(int(k)): (float(p[0]), float(p[1])) for k, p in zip(keys, q1)}

    @property
    def vessels(self) -> dict[str, _Vessel]:
        """The controlled vessels of the episode (plans, goals), alive or not."""
        return {v.name: v for v in self._vessels if v is not None}

    @property
    def time(self) -> int:
        """Steps since the reset."""
        return self._t

    @property
    def record_step(self) -> int:
        """The step of the traffic record now (the episode's start step + :attr:`time`)."""
        return self._s0 + self._t

    @property
    def scripted_traffic(self) -> np.ndarray:
        """Indices (into :attr:`traffic`) of the traffic vessels replayed this episode."""
        return self._scripted

    @property
    def static_obstacles(self) -> np.ndarray:
        """``(K, 2)`` lon/lat of the episode's static obstacles."""
        return self._static

    @property
    def positions(self) -> np.ndarray:
        """``(N, 2)`` lon/lat of every controlled vessel, by vessel index (a copy)."""
        return self._pos.copy()

    # ==================================================================================
    # internals: traffic
    # ==================================================================================
    def _draw_start(self, rng: np.random.Generator) -> int:
        """A start step among those with at least half the busiest moment's vessels, in
        the first half of the traffic's time span (so that it keeps going)."""
        counts = self._traffic_counts
        if not counts.size or counts.max() == 0:
            return 0
        ok = counts >= math.ceil(0.5 * counts.max())
        first_half = np.arange(counts.size) <= max(counts.size // 2, int(np.argmax(ok)))
        cand = np.flatnonzero(ok & first_half)
        if not cand.size:
            cand = np.flatnonzero(counts > 0)
        return int(cand[rng.integers(cand.size)])

    def _traffic_now(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """``(track ids, positions)`` of the scripted traffic present at step ``s``."""
        tr = self.traffic
        if tr is None or not len(self._scripted):
            return np.zeros(0, np.int64), np.zeros((0, 2))
        ids = tr.present(s, self._scripted)
        return ids, tr.positions(s, ids)

    def _traffic_at(self, s: int, ids: np.ndarray) -> np.ndarray:
        """Positions at ``s`` of tracks ``ids`` (their first sample when they start later:
        a vessel that appears during a step stands still in it)."""
        tr = self.traffic
        assert tr is not None
        step = np.clip(s, tr.start[ids], tr.start[ids] + tr.length[ids] - 1)
        return tr.lonlat[tr.offset[ids] + (step - tr.start[ids])]

    def _track_plan(self, ti: int) -> Plan:
        """A learning AIS vessel's plan: its own track from the start step to its end."""
        tr = self.traffic
        assert tr is not None
        path = tr.track(ti)[self._s0 - int(tr.start[ti]):]
        if len(path) < 2:
            path = np.vstack([path, path])
        origin = (float(path[0, 0]), float(path[0, 1]))
        dest = (float(path[-1, 0]), float(path[-1, 1]))
        wp = self._nav._simplify(path)
        return self._nav._finish_plan(int(ti), origin, dest, self._static, path, wp,
                                      mmsi=int(tr.mmsi[ti]), track=int(ti))

    # ==================================================================================
    # internals: plans and vessels
    # ==================================================================================
    def _sample_plans(self, static: np.ndarray | None,
                      traffic_now: np.ndarray) -> tuple[list[Plan], np.ndarray]:
        nav = self._nav
        plans: list[Plan] = []
        co, cd = self._clear_o, self._clear_d
        tries = 0
        while len(plans) < self.n_ego:
            pid = self._plan_counter
            self._plan_counter += 1
            plan, _ = nav._make_plan(pid)
            if static is None:
                static = plan.obstacles
            o = np.asarray(plan.origin)
            dst = np.asarray(plan.destination)
            others = [np.asarray(p.origin) for p in plans]
            bad = False
            if others and (((np.asarray(others) - o) ** 2).sum(-1) <= (2 * co) ** 2).any():
                bad = True
            if not bad and len(traffic_now) and (((traffic_now - o) ** 2).sum(-1) <= co * co).any():
                bad = True
            if not bad and len(static) and static is not plan.obstacles:
                bad = bool((((static - o) ** 2).sum(-1) <= co * co).any()
                           or (((static - dst) ** 2).sum(-1) <= cd * cd).any())
            if bad:
                tries += 1
                if tries > nav.plan_attempts:
                    raise MapError(f"could not place {self.n_ego} ego vessels clear of each other "
                                   f"and of the traffic on map {self.geomap.name!r} after "
                                   f"{nav.plan_attempts} attempts; use fewer egos or vessels")
                continue
            plans.append(plan)
        return plans, (np.zeros((0, 2)) if static is None else static)

    def _install_static(self, static: np.ndarray | None) -> None:
        """Erase the last episode's static obstacles, draw these."""
        old = self._static_patch
        self._ep_flat[old] = self._base_flat[old]
        self._work_flat[old] = self._base_flat[old]
        self._static = np.zeros((0, 2)) if static is None else np.asarray(static, float).reshape(-1, 2)
        if len(self._static):
            drawn, _near, oy, ox = self._nav._obstacle_pixels(self._static)
        else:
            drawn, oy, ox = np.zeros(0, np.intp), np.zeros(0), np.zeros(0)
        self._ep_flat[drawn] = OBSTACLE
        self._work_flat[drawn] = OBSTACLE
        self._static_patch, self._static_y, self._static_x = drawn, oy, ox

    def _start_vessel(self, i: int, name: str, role: str, plan: Plan, mmsi: int = 0) -> None:
        wp0 = plan.waypoints[0]
        wp_next = int(len(plan.waypoints) > 1 and wp0[0] == plan.origin[0]
                      and wp0[1] == plan.origin[1])
        v = _Vessel(name=name, index=i, role=role, plan=plan, waypoints=plan.waypoints,
                    wp_next=wp_next, mmsi=mmsi, pos_time={},
                    trajectory=[plan.origin] if self.render_mode else None)
        self._vessels[i] = v
        self._pos[i] = plan.origin
        self._dests[i] = plan.destination
        self._next_goal(v, plan.origin)

    def _next_goal(self, v: _Vessel, pos: tuple[float, float]) -> None:
        from harness.planning import intermediate_goal

        nav = self._nav
        ig = intermediate_goal(pos, v.waypoints[v.wp_next:], nav._goal_box_deg)
        v.wp_next += ig.n_reached
        v.goal = (float(ig.point[0]), float(ig.point[1]))
        self._goals[v.index] = v.goal
        v.goal_patch = nav._goal_stamp(v.goal)
        v.episode_in_plan += 1
        v.step_in_episode = 0

    def _vessel_name(self, key: int) -> str:
        n = len(self.possible_agents)
        if key < n:
            return self.possible_agents[key]
        tr = self.traffic
        return f"mmsi_{int(tr.mmsi[key - n])}" if tr is not None else f"vessel_{key}"

    # ==================================================================================
    # internals: moves (vectorised over agents)
    # ==================================================================================
    def _px(self, lonlat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._nav._to_px(lonlat[:, 0], lonlat[:, 1])

    def _evaluate(self, p0: np.ndarray, p1: np.ndarray, goals: np.ndarray, dests: np.ndarray,
                  q0: np.ndarray, q1: np.ndarray, self_col: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rewards, outcome codes and the mover hit (column of ``q``, -1) of the moves
        ``p0 -> p1`` while the movers go ``q0 -> q1`` (``self_col[i]``: agent ``i``'s own
        column in ``q``, or -1). Same rules and order as ``VesselNavEnv._evaluate``: the
        earliest event along the move wins (ties: land, obstacle, vessel, destination,
        goal); without one, a goal outside the new view is ``vanish_target``."""
        n = len(p0)
        y0, x0 = self._px(p0)
        y1, x1 = self._px(p1)
        best_t = np.full(n, 2.0)
        code = np.zeros(n, np.int64)
        hit = np.full(n, -1, np.int64)
        # -- land: a summed-area box test, the exact traversal only where land is near
        # (the pixels the segment's box touches, with the edge tolerance of the traversal)
        eps = 1e-9
        r_lo = np.floor(np.minimum(y0, y1) - eps).astype(np.intp)
        r_hi = np.floor(np.maximum(y0, y1) + eps).astype(np.intp) + 1
        c_lo = np.floor(np.minimum(x0, x1) - eps).astype(np.intp)
        c_hi = np.floor(np.maximum(x0, x1) + eps).astype(np.intp) + 1
        sat = self._sat
        near = (sat[r_hi, c_hi] - sat[r_lo, c_hi] - sat[r_hi, c_lo] + sat[r_lo, c_lo]) > 0
        sus = np.flatnonzero(near)
        if sus.size:
            land = self._md.land
            hits = sus[~_segments_clear(land, y0[sus], x0[sus], y1[sus], x1[sus])]
            for k in hits.tolist():  # the exact first contact only for real hits
                t = geometry.first_cell_hit(land, y0[k], x0[k], y1[k], x1[k])
                if t is not None:
                    best_t[k], code[k] = t, _LAND
        # -- static obstacles, then moving vessels (relative swept segments)
        r = self._r_contact
        if self._static_y.size:
            t = _contacts(y0, x0, y1 - y0, x1 - x0, self._static_y, self._static_x,
                          np.zeros_like(self._static_y), np.zeros_like(self._static_x), r,
                          reach=self._max_move_px + 1.0)[0]
            m = t < best_t
            best_t[m], code[m] = t[m], _OBST
        if len(q0):
            qy0, qx0 = self._px(q0)
            qy1, qx1 = self._px(q1)
            t, j = _contacts(y0, x0, y1 - y0, x1 - x0, qy0, qx0, qy1 - qy0, qx1 - qx0, r, self_col,
                             reach=self._max_move_px + 1.0)
            m = t < best_t
            best_t[m], code[m], hit[m] = t[m], _VESSEL, j[m]
        # -- destination and goal
        inv, pad = self._nav._inv_res, self.pad
        lon0, lat1 = self._nav._lon_min, self._nav._lat_max
        dy, dx = (lat1 - dests[:, 1]) * inv + pad, (dests[:, 0] - lon0) * inv + pad
        gy, gx = (lat1 - goals[:, 1]) * inv + pad, (goals[:, 0] - lon0) * inv + pad
        yy, xx = np.concatenate([y0, y0]), np.concatenate([x0, x0])
        tt = _circle_contact(yy, xx, np.concatenate([y1, y1]), np.concatenate([x1, x1]),
                             np.concatenate([dy, gy]), np.concatenate([dx, gx]),
                             self._r_goal_contact)
        t = tt[:n]
        m = t < best_t
        best_t[m], code[m] = t[m], _DEST
        own = (goals[:, 0] != dests[:, 0]) | (goals[:, 1] != dests[:, 1])
        m = own & (tt[n:] < best_t)
        code[m] = _TARGET
        rw = self.rewards
        reward = np.zeros(n)
        reward[code == _LAND] = rw["reward_land"]
        reward[code == _OBST] = rw["reward_obstacle"]
        reward[code == _VESSEL] = rw["reward_vessel"]
        reward[(code == _DEST) | (code == _TARGET)] = rw["reward_arrive"]
        free = code == _NORMAL
        if free.any():
            h = self.half
            yi, xi = y1.astype(np.intp), x1.astype(np.intp)
            vanish = free & ((np.abs(np.floor(gy).astype(np.intp) - yi) > h)
                             | (np.abs(np.floor(gx).astype(np.intp) - xi) > h))
            code[vanish] = _VANISH
            reward[vanish] = rw["reward_vanish"]
            free &= ~vanish
            dl = self._md.dland
            dg0 = np.hypot(goals[:, 0] - p0[:, 0], goals[:, 1] - p0[:, 1])
            dg1 = np.hypot(goals[:, 0] - p1[:, 0], goals[:, 1] - p1[:, 1])
            shaping = (rw["reward_goal_coef"] * (dg0 - dg1)
                       - rw["reward_land_coef"] * (dl[y0.astype(np.intp), x0.astype(np.intp)]
                                                   - dl[yi, xi])
                       + rw["reward_step"])
            reward[free] = shaping[free]
        return reward, code, hit

    # ==================================================================================
    # internals: observations (one batched cut)
    # ==================================================================================
    def _observe(self, live: np.ndarray, q: np.ndarray, n_agents: int) -> np.ndarray:
        """Views of the ``n_agents`` first movers ``q`` (agents ``live``), every other mover
        drawn; each agent's own goal painted on water."""
        if not n_agents:
            return np.zeros((0,) + self.observation_spaces[self.possible_agents[0]].shape, np.uint8)
        w, h = self._wp, self.half
        qy, qx = self._px(q)
        r, c, owner = disc_pixels_many(qy, qx, self._r_draw)
        flat = r * w + c
        water = self._ep_flat[flat] == WATER  # land and static obstacles stay
        flat, r, c, owner = flat[water], r[water], c[water], owner[water]
        self._work_flat[flat] = OBSTACLE
        rows = qy[:n_agents].astype(np.intp)
        cols = qx[:n_agents].astype(np.intp)
        views = local_views(self._work, rows, cols, self.view_size, windows=self._windows)
        self._work_flat[flat] = self._ep_flat[flat]
        # an agent's own vessel is not drawn in its own view (unless another covers it)
        mine = owner < n_agents
        if mine.any():
            order = np.argsort(flat, kind="stable")
            sf = flat[order]
            same = sf[1:] == sf[:-1]
            shared = np.zeros(flat.size, bool)
            shared[order[1:][same]] = True
            shared[order[:-1][same]] = True
            alone = mine & ~shared
            o = owner[alone]
            views[o, r[alone] - rows[o] + h, c[alone] - cols[o] + h] = WATER
        # goals: water -> goal (land and vessels stay on top)
        patches = [self._vessels[i].goal_patch for i in live[:n_agents]]  # type: ignore[union-attr]
        sizes = np.fromiter((len(p) for p in patches), np.intp, len(patches))
        if sizes.sum():
            gp = np.concatenate(patches)
            o = np.repeat(np.arange(n_agents), sizes)
            vr = gp // w - rows[o] + h
            vc = gp % w - cols[o] + h
            n = self.view_size
            ok = (vr >= 0) & (vr < n) & (vc >= 0) & (vc < n)
            o, vr, vc = o[ok], vr[ok], vc[ok]
            views[o, vr, vc] = _GOAL_PAINT[views[o, vr, vc]]
        if self.view_channels == "single":
            return views[:, None]
        return _layers_batch(views)


def _contacts(y0: np.ndarray, x0: np.ndarray, dy: np.ndarray, dx: np.ndarray,
              qy: np.ndarray, qx: np.ndarray, qdy: np.ndarray, qdx: np.ndarray, radius: float,
              self_col: np.ndarray | None = None, reach: float | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Earliest contact (``t`` in [0, 1], ``inf`` for none) of each mover ``i`` (from
    ``(y0, x0)`` by ``(dy, dx)``) with any mover ``j`` (from ``(qy, qx)`` by ``(qdy, qdx)``),
    both moving uniformly during the step: the relative segment comes closer than
    ``radius``. The same formula as :func:`harness.envs.geometry.circle_contact`. Pairs
    further apart than ``radius + reach`` (``reach``: the largest relative move) at the
    start are skipped."""
    n = len(y0)
    fy = y0[:, None] - qy[None, :]
    fx = x0[:, None] - qx[None, :]
    c = fy * fy + fx * fx - radius * radius
    if self_col is not None:
        rows = np.flatnonzero(self_col >= 0)
        c[rows, self_col[rows]] = np.inf
    best = np.full(n, np.inf)
    hit = np.full(n, -1, np.int64)
    if reach is None:
        i, j = np.nonzero(np.isfinite(c))
    else:
        i, j = np.nonzero(c < (radius + reach) ** 2 - radius * radius)
    if not i.size:
        return best, hit
    fy, fx, c = fy[i, j], fx[i, j], c[i, j]
    gy = dy[i] - qdy[j]
    gx = dx[i] - qdx[j]
    a = gy * gy + gx * gx
    b = fy * gy + fx * gx
    disc = b * b - a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / a
    t = np.where((a > 0) & (disc > 0) & (t >= 0) & (t <= 1), t, np.inf)
    t = np.where(c < 0, 0.0, t)
    order = np.lexsort((t, i))  # per row, the earliest first
    i, j, t = i[order], j[order], t[order]
    first = np.ones(i.size, bool)
    first[1:] = i[1:] != i[:-1]
    i, j, t = i[first], j[first], t[first]
    ok = np.isfinite(t)
    best[i[ok]] = t[ok]
    hit[i[ok]] = j[ok]
    return best, hit


def _segments_clear(land: np.ndarray, y0: np.ndarray, x0: np.ndarray, y1: np.ndarray,
                    x1: np.ndarray) -> np.ndarray:
    """Vectorised exact land check of moves (padded px; the shared traversal of
    :mod:`harness.planning`): True where no land pixel touches the segment."""
    from harness.planning import segments_clear_chunk

    ncol = np.maximum(np.ceil(np.maximum(x0, x1)) - np.floor(np.minimum(x0, x1)) - 1, 0)
    nrow = np.maximum(np.ceil(np.maximum(y0, y1)) - np.floor(np.minimum(y0, y1)) - 1, 0)
    h, w = land.shape
    return segments_clear_chunk(land, h, w, y0, x0, y1, x1, ncol.astype(np.int64),
                                 nrow.astype(np.int64))


def _circle_contact(y0: np.ndarray, x0: np.ndarray, y1: np.ndarray, x1: np.ndarray,
                    cy: np.ndarray, cx: np.ndarray, radius: float) -> np.ndarray:
    """:func:`harness.envs.geometry.circle_contact` per row (``inf`` for no contact)."""
    fy, fx = y0 - cy, x0 - cx
    c = fy * fy + fx * fx - radius * radius
    dy, dx = y1 - y0, x1 - x0
    a = dy * dy + dx * dx
    b = fy * dy + fx * dx
    disc = b * b - a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / a
    t = np.where((a > 0) & (disc > 0) & (t >= 0) & (t <= 1), t, np.inf)
    return np.where(c < 0, 0.0, t)


def _layers_batch(views: np.ndarray) -> np.ndarray:
    out = np.empty((views.shape[0], 3) + views.shape[1:], np.uint8)
    np.multiply(views == LAND, 255, out=out[:, 0], casting="unsafe")
    np.multiply(views == OBSTACLE, 255, out=out[:, 1], casting="unsafe")
    np.multiply(views == GOAL, 255, out=out[:, 2], casting="unsafe")
    return out


def _reprs(names: list[str]) -> list[str]:
    return [repr(n) for n in names]


# ======================================================================================
# one controlled vessel as a single-agent environment
# ======================================================================================
class AgentEnv:
    """One controlled vessel of a :class:`MultiVesselNavEnv` behind the single-agent
    interface that agents (:func:`harness.agent.make_agent`) and augmentations use.

    ``local_view(position, goal)`` and ``evaluate_transition(prev, position, goal)`` use
    the other vessels *where they were when this vessel was at* ``position`` (looked up in
    its track of the current episode; the latest step otherwise), the vessel's own
    destination and the episode's static obstacles. Call them before the next ``reset()``.
    """

    def __init__(self, env: MultiVesselNavEnv, agent: str):
        self.env = env
        self.agent = agent
        self.index = env.agent_name_mapping[agent]
        self.observation_space = env.observation_space(agent)
        self.action_space = env.action_space(agent)
        self.action_type = env.action_type
        self.action_directions = env.action_directions
        self.view_channels = env.view_channels
        self.goal_value = GOAL
        self.episode_mode = env.episode_mode

    @property
    def unwrapped(self) -> AgentEnv:
        return self

    def rotate_action(self, action: Any, k: int) -> Any:
        return self.env.rotate_action(action, k)

    def _vessel(self) -> _Vessel:
        v = self.env._vessels[self.index]
        if v is None:
            raise RuntimeError(f"agent {self.agent!r} has no plan yet; call env.reset() first")
        return v

    def _record(self, position: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        env = self.env
        t = self._vessel().pos_time.get(position, len(env._records) - 1)
        keys, q0, q1 = env._records[t]
        keep = keys != self.index
        return keys[keep], q0[keep], q1[keep]

    def evaluate_transition(self, prev_position: Any, position: Any, goal: Any
                            ) -> tuple[float, bool, str]:
        """``(reward, terminated, outcome)`` of the move had the goal been ``goal`` (the
        step limit is not applied; ``terminated`` follows the episode mode)."""
        env = self.env
        prev = (float(prev_position[0]), float(prev_position[1]))
        pos = (float(position[0]), float(position[1]))
        _, q0, q1 = self._record(pos)
        v = self._vessel()
        reward, code, _ = env._evaluate(np.array([prev]), np.array([pos]),
                                        np.array([[float(goal[0]), float(goal[1])]]),
                                        np.array([v.plan.destination]), q0, q1, np.array([-1]))
        outcome = OUTCOMES[int(code[0])]
        terminated = outcome != "normal" and not (outcome == "arrive_target"
                                                  and env.episode_mode == "plan")
        return float(reward[0]), terminated, outcome

    def local_view(self, position: Any, goal: Any) -> np.ndarray:
        """The observation at ``position`` with goal ``goal`` (other vessels as they were)."""
        env = self.env
        pos = (float(position[0]), float(position[1]))
        _, _, q1 = self._record(pos)
        nav = env._nav
        y, x = nav._check_in_raster(pos, "position")
        r0, c0 = int(y) - env.half, int(x) - env.half
        n, w = env.view_size, env._wp
        view = env._ep_raster[r0:r0 + n, c0:c0 + n].copy()
        if len(q1):
            qy, qx = env._px(q1)
            rr, cc, _ = disc_pixels_many(qy, qx, env._r_draw)
            vr, vc = rr - r0, cc - c0
            ok = (vr >= 0) & (vr < n) & (vc >= 0) & (vc < n)
            vr, vc = vr[ok], vc[ok]
            vals = view[vr, vc]
            view[vr, vc] = np.where(vals == WATER, OBSTACLE, vals)
        flat = nav._goal_stamp((float(goal[0]), float(goal[1])))
        gr, gc = flat // w - r0, flat % w - c0
        ok = (gr >= 0) & (gr < n) & (gc >= 0) & (gc < n)
        gr, gc = gr[ok], gc[ok]
        view[gr, gc] = _GOAL_PAINT[view[gr, gc]]
        return view[None] if env.view_channels == "single" else _layers_batch(view[None])[0]

    def goal_in_view(self, position: Any, goal: Any) -> bool:
        return self.env._nav.goal_in_view(position, goal)
