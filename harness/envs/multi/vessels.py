"""The controlled vessels of ``harness/MultiVesselNav-v0`` below its PettingZoo API
(:mod:`harness.envs.multi.env`): their plans, goals and views, the single-agent interface of
one of them (for agents and augmentations) and the read-only state of an episode."""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.envs.multi.agents import AgentEnv, Vessel
from harness.envs.multi.traffic import track_path
from harness.envs.nav.plans import Plan, PlanSampler, first_waypoint
from harness.errors import ConfigError

__all__ = ["VesselState"]


class VesselState:
    """The controlled vessels of an episode and what agents may ask of one (the base of
    :class:`~harness.envs.multi.env.MultiVesselNavEnv`, whose ``__init__`` and ``reset`` set
    the attributes read here)."""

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
        return self.core.rotate_action(action, k)

    def controlled_vessel(self, index: int) -> Vessel | None:
        """Controlled vessel ``index`` (its plan, goal, counters) this episode, or None."""
        return self._vessels[index]

    def movers_when(self, index: int, position: tuple[float, float]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(keys, q0, q1)`` of every other mover during the step at whose end controlled
        vessel ``index`` was at ``position`` (the latest step when it never was there)."""
        v = self._vessels[index]
        assert v is not None
        t = v.pos_time.get(position, len(self._records) - 1)
        keys, q0, q1 = self._records[t]
        keep = keys != index
        return keys[keep], q0[keep], q1[keep]

    def vessel_positions(self) -> dict[str, tuple[float, float]]:
        """Every vessel present now: agent names and ``mmsi_<MMSI>`` for traffic."""
        if not self._records:
            return {}
        keys, _, q1 = self._records[-1]
        return {self._vessel_name(int(k)): (float(p[0]), float(p[1])) for k, p in zip(keys, q1)}

    @property
    def vessels(self) -> dict[str, Vessel]:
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
    def _track_plan(self, ti: int) -> Plan:
        """A learning AIS vessel's plan: its own track from the start step to its end."""
        tr = self.traffic
        assert tr is not None
        path = track_path(tr, ti, self._s0)
        origin = (float(path[0, 0]), float(path[0, 1]))
        dest = (float(path[-1, 0]), float(path[-1, 1]))
        wp = self.plan_sampler.simplify(path)
        return PlanSampler.finish_plan(int(ti), origin, dest, self._static, path, wp,
                                       mmsi=int(tr.mmsi[ti]), track=int(ti))

    # ==================================================================================
    # internals: plans and vessels
    # ==================================================================================
    def _take_plan_id(self) -> int:
        pid = self._plan_counter
        self._plan_counter += 1
        return pid

    def _install_static(self, static: np.ndarray | None) -> None:
        """Erase the last episode's static obstacles, draw these."""
        self._static = np.zeros((0, 2)) if static is None else np.asarray(static, float).reshape(-1, 2)
        self.move_checker.static_y, self.move_checker.static_x = self.rasters.install_static(self._static)

    def _start_vessel(self, i: int, name: str, role: str, plan: Plan, mmsi: int = 0) -> None:
        wp_next = first_waypoint(plan)
        v = Vessel(name=name, index=i, role=role, plan=plan, waypoints=plan.waypoints,
                    wp_next=wp_next, mmsi=mmsi, pos_time={},
                    trajectory=[plan.origin] if self.render_mode else None)
        self._vessels[i] = v
        self._pos[i] = plan.origin
        self._dests[i] = plan.destination
        self._next_goal(v, plan.origin)

    def _next_goal(self, v: Vessel, pos: tuple[float, float]) -> None:
        from harness.planning import intermediate_goal

        core = self.core
        ig = intermediate_goal(pos, v.waypoints[v.wp_next:], core.goal_box_deg)
        v.wp_next += ig.n_reached
        v.goal = (float(ig.point[0]), float(ig.point[1]))
        self._goals[v.index] = v.goal
        v.goal_patch = core.goal_stamp(v.goal)
        v.episode_in_plan += 1
        v.step_in_episode = 0

    def _vessel_name(self, key: int) -> str:
        n = len(self.possible_agents)
        if key < n:
            return self.possible_agents[key]
        tr = self.traffic
        return f"mmsi_{int(tr.mmsi[key - n])}" if tr is not None else f"vessel_{key}"

    # ==================================================================================
    # internals: observations (one batched cut)
    # ==================================================================================
    def _observe(self, live: np.ndarray, q: np.ndarray, n_agents: int) -> np.ndarray:
        """Views of the ``n_agents`` first movers ``q`` (agents ``live``), every other mover
        drawn; each agent's own goal painted on water."""
        if not n_agents:
            return np.zeros((0,) + self.observation_spaces[self.possible_agents[0]].shape, np.uint8)
        patches = [self._vessels[i].goal_patch for i in live[:n_agents]]  # type: ignore[union-attr]
        return self.rasters.views(q, n_agents, patches)
