"""``harness/MultiVesselNav-v0``: a PettingZoo ParallelEnv where every vessel is an agent.

``ego`` learning vessels sail plans exactly as in ``harness/VesselNav-v0`` (origin,
destination, planner path, intermediate goals, the same actions, rewards and outcomes; the
map, plans, goals and view rasters come from the same navigation core,
:class:`~harness.envs.nav.core.NavCore` and :class:`~harness.envs.nav.plans.PlanSampler`,
with VesselNav's settings), among AIS vessels that follow their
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
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from harness.config import check_number
from harness.envs.multi.agents import INFO_FORMATS, AgentEnv, Vessel, numeric_info
from harness.envs.multi.moves import (
    CODE_DEST,
    CODE_NORMAL,
    CODE_TARGET,
    CODE_TIMEOUT,
    OUTCOMES,
    MoveChecker,
)
from harness.envs.multi.traffic import (
    build_traffic,
    draw_start,
    present_traffic,
    traffic_positions,
)
from harness.envs.multi.vessels import VesselState
from harness.envs.multi.views import EpisodeRasters
from harness.envs.nav.core import NavCore
from harness.envs.nav.env import VesselNavEnv
from harness.envs.nav.plans import Plan, PlanSampler
from harness.envs.nav.settings import PLAN_FAILURES, check_choice, check_render_mode
from harness.envs.render import render_multi_frame
from harness.envs.views import GOAL, LAND, reset_options
from harness.errors import ConfigError

__all__ = ["MultiVesselNavEnv", "MULTI_PLAN_FAILURES", "TRAFFIC_KINDS", "GOAL_VALUE"]

GOAL_VALUE = GOAL  # the goal's pixel value (harness.agents.EnvSpec reads module GOAL)

MULTI_PLAN_FAILURES = PLAN_FAILURES | {"hit_vessel"}
TRAFFIC_KINDS = ("synthetic", "ais", "none")

_INT_TYPES = (int, np.int64, np.int32, np.intp)


class MultiVesselNavEnv(VesselState, ParallelEnv):
    """Vessel navigation with moving traffic (``harness/MultiVesselNav-v0``).

    Parameters (besides every VesselNav parameter of :data:`NAV_PARAMS`, which mean the
    same here): ``ego`` learning vessels; ``traffic`` ``"synthetic"`` (default without
    ``ais``), ``"ais"`` (``ais``: a CSV/NMEA path, an :class:`~harness.ais.AISData` or
    :class:`~harness.ais.Tracks`) or ``"none"``; ``traffic_pattern`` (synthetic:
    ``"random"``, ``"lanes"``, ``"head-on"``, ``"crossing"``: see VesselNav-v0);
    ``traffic_vessels`` (synthetic: vessels
    generated, default 20; AIS: at most this many of the vessels present at the start,
    default all tracks); ``traffic_agents`` (the AIS vessels present at the start are
    learning agents); ``traffic_behaviour`` ``"replay"`` (default) or ``"colreg"`` (the
    replayed vessels keep the rules of the road against every controlled vessel and each
    other, :mod:`harness.reactive`; ``traffic_behaviour_params`` its settings);
    ``time_step`` seconds per step; ``obstacles`` static obstacle
    vessels per episode; ``episode`` ``"goal"``/``"plan"`` (what ``info
    ["episode_terminated"]`` means for learning); ``max_cycles`` steps per episode. See
    docs/multi-vessel.md.
    """

    metadata = {"name": "multi_vessel_v0", "render_modes": ["rgb_array"], "render_fps": 10,
                "is_parallelizable": True}
    #: the view's pixel values an agent may read (:meth:`harness.agents.EnvSpec.from_env`)
    goal_value = GOAL
    wall_value = LAND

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
        traffic_pattern: str = "random",
        traffic_behaviour: str = "replay",
        traffic_behaviour_params: dict[str, Any] | None = None,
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
        from harness.envs.multi.settings import check_multi_settings

        check_multi_settings(  # the checks the suite loader runs, before anything is built
            ego=ego, traffic=traffic, ais=ais, traffic_vessels=traffic_vessels,
            traffic_behaviour=traffic_behaviour, traffic_behaviour_params=traffic_behaviour_params,
            traffic_duration=traffic_duration, traffic_speed=traffic_speed,
            traffic_seed=traffic_seed, time_step=time_step, ais_max_gap=ais_max_gap,
            ais_max_speed=ais_max_speed, obstacles=obstacles, reward_vessel=reward_vessel,
            max_cycles=max_cycles, seed=seed, **vessel_params)
        self.n_ego = check_number("ego", ego, low=0, strict=False, integer=True)
        self.episode_mode = check_choice("episode", episode, ("goal", "plan"))
        self.info_format = check_choice("infos", infos, INFO_FORMATS)
        self.render_mode = check_render_mode(render_mode)
        self.time_step = float(check_number("time_step", time_step, low=0.0))
        self.max_cycles = (None if max_cycles is None
                           else check_number("max_cycles", max_cycles, low=0, integer=True))
        self.traffic_agents = bool(traffic_agents)
        if traffic is None:
            traffic = "ais" if ais is not None else "synthetic"
        self.traffic_kind = check_choice("traffic", traffic, TRAFFIC_KINDS)
        if self.traffic_kind == "ais" and ais is None:
            raise ConfigError("traffic='ais' needs ais=<path to an AIS CSV or NMEA file>; "
                              "use traffic='synthetic' for maps without AIS data")
        if self.traffic_kind != "ais" and ais is not None:
            raise ConfigError(f"ais= is only used with traffic='ais' (got traffic={traffic!r})")
        from harness.ais.synth import PATTERNS

        if traffic_pattern != "random" and (traffic_pattern not in PATTERNS
                                             or self.traffic_kind != "synthetic"):
            raise ConfigError(f"traffic_pattern must be one of {', '.join(repr(p) for p in PATTERNS)} "
                              f"and needs traffic='synthetic', got {traffic_pattern!r} with "
                              f"traffic={self.traffic_kind!r}")
        self.traffic_vessels = (None if traffic_vessels is None else
                                check_number("traffic_vessels", traffic_vessels, low=0,
                                             strict=False, integer=True))
        if self.n_ego == 0 and not self.traffic_agents:
            raise ConfigError("ego must be >= 1 (or set traffic_agents=True)")
        self._default_seed = None if seed is None else check_number("seed", seed, low=0,
                                                                    strict=False, integer=True)

        # -- the navigation core: map, planner, plans, goals, drawing (as VesselNav's) -----
        nav = VesselNavEnv.make_settings(obstacles=obstacles, episode="plan", **vessel_params)
        self.core = core = NavCore(nav, map=map, map_params=map_params, planner=planner,
                                   planner_params=planner_params, simplifier=simplifier,
                                   simplifier_params=simplifier_params)
        self.plan_sampler = PlanSampler(core)
        self.geomap = core.geomap
        self.action_type = nav.action_type
        self.action_directions = core.action_directions
        self.view_channels = nav.view_channels
        self.view_size, self.half, self.pad = nav.view_size, nav.half, core.pad
        self.velocity = nav.velocity
        self.agent_radius, self.obstacle_radius = nav.agent_radius, nav.obstacle_radius
        self.goal_radius, self.goal_draw_scale = nav.goal_radius, nav.goal_draw_scale
        self.max_steps, self.max_episodes = nav.max_steps, nav.max_episodes
        self.rewards = dict(nav.rewards)
        self.rewards["reward_vessel"] = float(check_number("reward_vessel", reward_vessel)) \
            if reward_vessel is not None else self.rewards["reward_obstacle"]
        self.n_obstacles = nav.n_obstacles
        self._delta_table = np.asarray(core.deltas, float) if core.deltas else None
        # the largest move of any vessel in one step (px): traffic up to 40 kn
        self._max_move_px = (math.sqrt(2) * nav.velocity
                             + 40.0 * self.time_step / 216_000.0 / math.cos(math.radians(
                                 min(abs(self.geomap.bbox[2]), abs(self.geomap.bbox[3]), 85.0)))
                             ) / core.resolution
        self.move_checker = MoveChecker(core, self.rewards, self._max_move_px)
        self.rasters = EpisodeRasters(core)
        self._static = np.zeros((0, 2))

        # -- traffic -------------------------------------------------------------------
        self.traffic = build_traffic(
            self.traffic_kind, self.geomap, self.time_step, vessels=self.traffic_vessels,
            duration=traffic_duration, speed=traffic_speed, seed=traffic_seed, ais=ais,
            max_gap=ais_max_gap, max_speed=ais_max_speed, planner=core.planner,
            pattern=traffic_pattern)
        self.traffic_report = None if self.traffic is None else self.traffic.report
        from harness.envs.multi.reactive import make_fleet

        self._fleet = make_fleet(self, traffic_behaviour, traffic_behaviour_params)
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
        obs_space = core.observation_space
        self.observation_spaces = {a: spaces.Box(0, 255, obs_space.shape, np.uint8)
                                   for a in self.possible_agents}
        self.action_spaces = {a: (spaces.Discrete(core.action_space.n)
                                  if isinstance(core.action_space, spaces.Discrete)
                                  else spaces.Box(-1.0, 1.0, (2,), np.float32))
                              for a in self.possible_agents}
        self.agents: list[str] = []
        n = len(self.possible_agents)
        self._pos = np.zeros((n, 2))
        self._goals = np.zeros((n, 2))
        self._dests = np.zeros((n, 2))
        self._vessels: list[Vessel | None] = [None] * n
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
            self.plan_sampler.reseed(self._plan_seed, drop_pending=True)
        options = reset_options(options)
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
            self._s0 = int(s0) if s0 is not None else draw_start(self._traffic_counts, rng)
            present = tr.present(self._s0)
            if self.traffic_vessels is not None and self.traffic_kind == "ais":
                k = min(self.traffic_vessels, len(present))
                chosen = np.sort(rng.choice(present, k, replace=False)) if k else present[:0]
            else:
                chosen = np.arange(len(tr))
            if self.traffic_agents:
                agent_tracks = np.intersect1d(chosen, present)[:self.n_ais_agents]
            self._scripted = np.setdiff1d(chosen, agent_tracks)
        if self._fleet is not None:
            self._fleet.begin(self._s0, self._scripted, len(self.possible_agents))
        tk0, tq0 = self._present(self._s0)

        # -- plans ---------------------------------------------------------------------
        given = options.get("plans")
        plans: list[Plan] = []
        static = options.get("obstacles")
        static = None if static is None else np.asarray(static, float).reshape(-1, 2)
        sampler = self.plan_sampler
        if given is not None:
            if len(given) != self.n_ego:
                raise ConfigError(f"options['plans'] has {len(given)} plans for {self.n_ego} egos")
            for p in given:
                p = dict(p)
                sampler.set_plan(p.pop("origin"), p.pop("destination"), **p)
                plan, _ = sampler.make_plan(self._plan_counter)
                self._plan_counter += 1
                plans.append(plan)
            if static is None:
                static = plans[0].obstacles if plans else np.zeros((0, 2))
        else:
            _, tq_next = present_traffic(self.traffic, self._scripted, self._s0 + 1)  # the record's
            plans, static = self.plan_sampler.make_plans_apart(
                self.n_ego, self._take_plan_id, static, np.vstack([tq0, tq_next]))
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
        core = self.core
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
                core.action_delta(acts[int(np.flatnonzero((idx < 0) | (idx >= len(table)))[0])])
            deltas = table[idx]
        else:
            deltas = np.array([core.action_delta(a) for a in acts], dtype=float).reshape(n, 2)
        p0 = self._pos[live]
        p1 = p0 + deltas
        goals = self._goals[live]
        s = self._s0 + self._t
        if self._fleet is not None:  # the rule-following traffic decides its step
            self._fleet.advance(self._t, p0)
        tk1, tq1 = self._present(s + 1)
        # movers: the controlled vessels first, then the traffic present at the step's end
        q0 = np.vstack([p0, self._positions(s, tk1)]) if len(tk1) else p0
        q1 = np.vstack([p1, tq1]) if len(tk1) else p1
        rewards, codes, hit = self.move_checker.evaluate(p0, p1, goals, self._dests[live], q0, q1,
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
            if code == CODE_NORMAL:
                if v.step_in_episode >= max_steps:
                    code = CODE_TIMEOUT
                    trunc = plan_ended = ep_trunc = True
            elif code == CODE_TARGET:
                if v.episode_in_plan >= self.max_episodes:
                    trunc = plan_ended = True
                    ep_term, ep_trunc = mode_goal, not mode_goal
                else:
                    ep_term = mode_goal
                    self._next_goal(v, pos)
            elif code == CODE_DEST:
                term = plan_ended = success = ep_term = True
            else:  # hit_land, hit_obstacle, hit_vessel, vanish_target
                term = plan_ended = ep_term = True
            if cycles_over and not plan_ended:
                trunc = plan_ended = ep_trunc = True
                ep_term = False
                if code == CODE_NORMAL:
                    code = CODE_TIMEOUT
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

    def _present(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """``(track ids, lon/lat)`` of the scripted traffic present at record step ``s``."""
        if self._fleet is not None:
            return self._fleet.present(s)
        return present_traffic(self.traffic, self._scripted, s)

    def _positions(self, s: int, ids: np.ndarray) -> np.ndarray:
        """Lon/lat at step ``s`` of tracks ``ids`` (one that appears later: where it appears)."""
        if self._fleet is not None:
            return self._fleet.positions(s, ids)
        return traffic_positions(self.traffic, s, ids)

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
