"""The per-plan state of ``harness/VesselNav-v0``, below its Gymnasium API
(:mod:`harness.envs.nav.env`): the plan's rasters with its obstacles and goal drawn, the
intermediate goals, the observation, and the evaluation of a move (reward and outcome),
which goal relabelling asks for too. Its ``__init__`` calls :meth:`PlanState._init_plan_state` once the navigation core is built.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.config import check_number
from harness.dynamics import heading_of
from harness.envs import geometry
from harness.envs.nav.core import GOAL_PAINT, layers, layers_batch
from harness.envs.nav.plans import Plan, first_waypoint
from harness.envs.nav.traffic import plan_risk
from harness.envs.views import OBSTACLE, WATER
from harness.planning import intermediate_goal

__all__ = ["HEADING", "PlanState"]

#: the pixel value of the heading marker drawn ahead of the vessel under rudder control
HEADING = 200


class PlanState:
    """A vessel on a plan: per-plan rasters, goals, views and move evaluation (the base of
    :class:`~harness.envs.nav.env.VesselNavEnv`)."""

    def _init_plan_state(self, md: Any) -> None:
        """The per-plan rasters (copies of the map's ``md.base``) and the vessel's state."""
        self._plan_raster = md.base.copy()  # land + the plan's obstacles
        self._ep_raster = md.base.copy()  # + the current goal
        self._hazard = md.land.astype(np.uint8)  # bit 1: land; bit 2: near an obstacle
        self._plan_flat = self._plan_raster.reshape(-1)
        self._ep_flat = self._ep_raster.reshape(-1)
        self._hazard_flat = self._hazard.reshape(-1)
        # flat indices of what the current plan drew: obstacles, their "near" squares, goal
        self._obs_patch = self._near_patch = self._goal_patch = np.zeros(0, np.intp)
        self._obs_y = np.zeros(0)
        self._obs_x = np.zeros(0)

        self.plan: Plan | None = None
        self._seeded = False
        self._plan_counter = 0
        self._plan_alive = False
        self._episode_over = True
        self._pos = (0.0, 0.0)
        self._goal = (0.0, 0.0)
        self._dest = (0.0, 0.0)
        self._waypoints = np.zeros((0, 2))
        self._wp_next = 0
        self._episode_in_plan = 0
        self._step_in_episode = 0
        self._trajectory: list[tuple[float, float]] = []
        self.plans_ended = 0
        self.plans_succeeded = 0

    # -- per-plan rasters -------------------------------------------------------------
    def set_plan(self, origin: tuple[float, float], destination: tuple[float, float],
                 obstacles: Any = None, path: Any = None) -> None:
        """Make the next :meth:`reset` start this plan (abandoning any plan in progress).

        ``obstacles``: ``(K, 2)`` lon/lat centres (``None``: those the sampled plan of that
        id would have, ``()``: none).
        ``path``: ``(N, 2)`` lon/lat waypoints from origin to destination, used as the
        simplified path as given (``None``: the planner and simplifier make it).
        ``reset(options={"plan": {...}})`` with the same keys does the same.
        """
        self.plan_sampler.set_plan(origin, destination, obstacles, path)

    def _install_plan(self, plan: Plan, px: tuple[Any, ...] | None = None) -> None:
        """Erase the last plan's obstacles and goal, draw the new plan's obstacles."""
        base_flat, plan_flat, ep_flat = self._md.base.reshape(-1), self._plan_flat, self._ep_flat
        gp = self._goal_patch
        ep_flat[gp] = plan_flat[gp]
        d = self._obs_patch
        plan_flat[d] = ep_flat[d] = base_flat[d]
        self._hazard_flat[self._near_patch] &= 1
        drawn, near, self._obs_y, self._obs_x = px or self.core.obstacle_pixels(plan.obstacles)
        plan_flat[drawn] = ep_flat[drawn] = OBSTACLE
        # a square around each obstacle that the vessel's centre must enter to touch it
        # (contact radius + 1 px): the step's fast path skips every move that avoids them
        self._hazard_flat[near] |= 2
        self._obs_patch, self._near_patch = drawn, near
        self._goal_patch = np.zeros(0, np.intp)

    def _set_goal(self, goal: tuple[float, float]) -> None:
        gp = self._goal_patch
        self._ep_flat[gp] = self._plan_flat[gp]
        self._goal = goal
        gp = self.core.goal_stamp(goal)
        # water -> goal; land and obstacles stay on top
        self._ep_flat[gp] = GOAL_PAINT[self._plan_flat[gp]]
        self._goal_patch = gp

    def _next_goal(self) -> None:
        ig = intermediate_goal(self._pos, self._waypoints[self._wp_next:], self.core.goal_box_deg)
        self._wp_next += ig.n_reached
        self._set_goal((float(ig.point[0]), float(ig.point[1])))
        self._episode_in_plan += 1
        self._step_in_episode = 0

    def _start_plan(self, traffic_start: int | None = None) -> None:
        plan, px = self.plan_sampler.make_plan(self._plan_counter)
        self._plan_counter += 1
        self.plan = plan
        self._install_plan(plan, px)
        self._pos = plan.origin
        self._dest = plan.destination
        self._waypoints = plan.waypoints
        self._wp_next = first_waypoint(plan)  # the origin itself is never an intermediate goal
        self._episode_in_plan = 0
        self._plan_alive = True
        self._trajectory = [self._pos]
        if not self._kinematic:  # pointing at the plan's first waypoint
            ahead = (self._waypoints[self._wp_next] if self._wp_next < len(self._waypoints)
                     else self._dest)
            c = math.cos(math.radians(self._pos[1]))
            self.dynamics.reset(heading_of((ahead[0] - self._pos[0]) * c, ahead[1] - self._pos[1]))
        if self.traffic is not None:
            if traffic_start is None:
                rng = np.random.default_rng(np.random.SeedSequence(
                    self.plan_sampler.plan_seed, spawn_key=(plan.plan_id, 7)))
                self.traffic.start_plan(rng, plan.origin)
            else:
                self.traffic.s0 = int(check_number("traffic_start", traffic_start, low=0,
                                                   strict=False, integer=True))
            self.traffic.begin_plan()
            self._t = 0
            self._track = [self._pos]
            self._pos_step = {self._pos: 0}

    def _observe(self) -> np.ndarray:
        y, x = self.core.to_px(*self._pos)
        r, c = int(y), int(x)  # padded coordinates are positive: int() is floor()
        h = self.half
        view = self._ep_raster[r - h:r + h + 1, c - h:c + h + 1]
        if self.traffic is None and self.frames == 1 and self.control != "rudder":
            if self.view_channels == "single":
                return view[None].copy()
            return layers(view)
        return self._with_traffic(view, r - h, c - h, self._t)

    def _with_traffic(self, view: np.ndarray, r0: int, c0: int, t: int) -> np.ndarray:
        """``frames`` copies of ``view`` (top-left padded pixel ``(r0, c0)``), copy ``j`` with
        the traffic of ``j`` steps before plan step ``t`` drawn, in the view's channels."""
        views = view[None].copy() if self.frames == 1 else np.repeat(view[None], self.frames, axis=0)
        if self.traffic is not None:
            s = self.traffic.s0 + t
            self.traffic.paint(views, r0, c0, [s - j for j in range(self.frames)])
        if self.control == "rudder":  # the heading: 2 - 4 px ahead of the vessel, over water
            psi = math.radians(self.dynamics.heading or 0.0)
            d = np.arange(2, 5)
            hr = np.rint(self.half - d * math.cos(psi)).astype(np.intp)
            hc = np.rint(self.half + d * math.sin(psi)).astype(np.intp)
            sel = views[:, hr, hc]
            views[:, hr, hc] = np.where(sel == WATER, HEADING, sel)
        if self.view_channels == "single":
            return views
        return layers_batch(views).reshape((3 * self.frames,) + view.shape)

    # ==================================================================================
    # transition evaluation (also for goal relabelling)
    # ==================================================================================
    def _evaluate(self, prev: tuple[float, float], pos: tuple[float, float],
                  goal: tuple[float, float], t_traffic: int | None = None) -> tuple[float, str]:
        """Reward and outcome of the move ``prev -> pos`` towards ``goal`` (no step limit),
        with the traffic's moves of plan step ``t_traffic`` (``None``: no traffic check).

        The earliest event along the swept segment wins (ties: land, obstacle, vessel,
        destination, goal); without one, a goal outside the new view is ``vanish_target``.
        """
        inv, pad, lon0, lat1 = self._inv_res, self.pad, self._lon_min, self._lat_max
        y0, x0 = (lat1 - prev[1]) * inv + pad, (prev[0] - lon0) * inv + pad
        y1, x1 = (lat1 - pos[1]) * inv + pad, (pos[0] - lon0) * inv + pad
        best_t, best = 2.0, ""
        r_lo, r_hi = (int(y0), int(y1)) if y0 <= y1 else (int(y1), int(y0))
        c_lo, c_hi = (int(x0), int(x1)) if x0 <= x1 else (int(x1), int(x0))
        # one slice decides for almost every move: no land and no obstacle anywhere near
        hz = self._hazard[r_lo - 1:r_hi + 2, c_lo - 1:c_hi + 2]
        if hz.any():
            bits = int(np.bitwise_or.reduce(hz, axis=None))
            if bits & 1:
                t = geometry.first_cell_hit(self._md.land, y0, x0, y1, x1)
                if t is not None:
                    best_t, best = t, "hit_land"
            if bits & 2:
                t = geometry.circles_contact(y0, x0, y1, x1, self._obs_y, self._obs_x,
                                             self._r_obs_contact)
                if t is not None and t < best_t:
                    best_t, best = t, "hit_obstacle"
        if t_traffic is not None:
            assert self.traffic is not None
            tv = self.traffic.contact(t_traffic, y0, x0, y1, x1)
            if tv is not None and tv < best_t:
                best_t, best = tv, "hit_vessel"
        dest = self._dest
        dy, dx = (lat1 - dest[1]) * inv + pad, (dest[0] - lon0) * inv + pad
        t = geometry.circle_contact(y0, x0, y1, x1, dy, dx, self._r_goal_contact)
        if t is not None and t < best_t:
            best_t, best = t, "arrive_destination"
        if goal[0] != dest[0] or goal[1] != dest[1]:
            gy, gx = (lat1 - goal[1]) * inv + pad, (goal[0] - lon0) * inv + pad
            t = geometry.circle_contact(y0, x0, y1, x1, gy, gx, self._r_goal_contact)
            if t is not None and t < best_t:
                best_t, best = t, "arrive_target"
        else:
            gy, gx = dy, dx
        rw = self.rewards
        if best:
            if best == "hit_land":
                return rw["reward_land"], best
            if best == "hit_obstacle" or best == "hit_vessel":
                return rw["reward_obstacle"], best
            return rw["reward_arrive"], best
        h = self.half
        if abs(math.floor(gy) - int(y1)) > h or abs(math.floor(gx) - int(x1)) > h:
            return rw["reward_vanish"], "vanish_target"
        dl = self._md.dland
        dg0 = math.hypot(goal[0] - prev[0], goal[1] - prev[1])
        dg1 = math.hypot(goal[0] - pos[0], goal[1] - pos[1])
        reward = (rw["reward_goal_coef"] * (dg0 - dg1)
                  - rw["reward_land_coef"] * (float(dl[int(y0), int(x0)]) - float(dl[int(y1), int(x1)]))
                  + rw["reward_step"])
        return reward, "normal"

    def _colreg_violation(self, pos: tuple[float, float]) -> float:
        """1.0 when the move of this step to ``pos`` breaks a rule against a target at risk
        (:func:`harness.colregs.step_violation`), else 0.0."""
        from harness.colregs import metres_per_degree, step_violation

        core, tset = self.core, self.traffic_settings
        k = metres_per_degree(core.geomap.bbox)
        o = np.array([core.lon_min, core.lat_max])

        def metres(lonlat: Any) -> np.ndarray:
            return (np.asarray(lonlat, float) - o) * k

        def traffic_m(s: int) -> np.ndarray:
            y, x = self.traffic.px_at(s)
            return np.column_stack([(x - core.pad) * core.resolution * k[0],
                                    -(y - core.pad) * core.resolution * k[1]])

        s = self.traffic.s0 + self._t
        return float(step_violation(metres(self._track[-2]), metres(self._track[-1]), metres(pos),
                                    traffic_m(s), traffic_m(s - 1), tset.time_step,
                                    domain=tset.risk_domain, horizon=tset.risk_horizon))

    def evaluate_transition(self, prev_position: tuple[float, float], position: tuple[float, float],
                            goal: tuple[float, float]) -> tuple[float, bool, str]:
        """``(reward, terminated, outcome)`` of the move ``prev_position -> position`` had the
        goal been ``goal``, with the current plan's obstacles and destination (a
        ``compute_reward`` for goal relabelling).

        The step limit is not applied (``timeout`` is never returned). ``terminated``
        follows the episode mode: with ``episode="plan"`` reaching an intermediate goal is
        not terminal. With moving traffic the move is checked against the traffic of the step
        at which the plan was at ``prev_position`` (none when it never was).
        """
        prev = (float(prev_position[0]), float(prev_position[1]))
        pos = (float(position[0]), float(position[1]))
        g = (float(goal[0]), float(goal[1]))
        self.core.check_in_raster(prev, "prev_position")
        self.core.check_in_raster(pos, "position")
        t = None if self.traffic is None else self._pos_step.get(prev)
        reward, outcome = self._evaluate(prev, pos, g, t)
        terminated = outcome != "normal" and not (outcome == "arrive_target"
                                                  and self.episode_mode == "plan")
        return reward, terminated, outcome

    def local_view(self, position: tuple[float, float], goal: tuple[float, float]) -> np.ndarray:
        """The observation with the vessel at ``position`` and the goal at ``goal``, with the
        current plan's obstacles (for goal relabelling; call it before the next reset) and
        the traffic of the step at which the plan was there (the current step otherwise)."""
        pos = (float(position[0]), float(position[1]))
        y, x = self.core.check_in_raster(pos, "position")
        r, c = int(y), int(x)
        h, n = self.half, self.view_size
        view = self._plan_raster[r - h:r + h + 1, c - h:c + h + 1].copy()
        w = self._md.base.shape[1]
        flat = self.core.goal_stamp((float(goal[0]), float(goal[1])))
        gr, gc = flat // w - (r - h), flat % w - (c - h)
        keep = (gr >= 0) & (gr < n) & (gc >= 0) & (gc < n)
        gr, gc = gr[keep], gc[keep]
        view[gr, gc] = GOAL_PAINT[view[gr, gc]]
        if self.traffic is not None or self.frames > 1 or self.control == "rudder":
            return self._with_traffic(view, r - h, c - h, self._pos_step.get(pos, self._t))
        return view[None] if self.view_channels == "single" else layers(view)

    def plan_risk(self) -> dict[str, Any] | None:
        """The collision-risk metrics of the plan in progress or just ended
        (:func:`harness.envs.nav.traffic.plan_risk`); ``None`` without moving traffic."""
        if self.traffic is None or not self._track:
            return None
        return plan_risk(np.asarray(self._track), self.traffic)

    def traffic_positions(self) -> np.ndarray:
        """``(n, 2)`` lon/lat of the traffic vessels now (empty without moving traffic)."""
        if self.traffic is None:
            return np.zeros((0, 2))
        return self.traffic.lonlat_at(self.traffic.s0 + self._t)[1].copy()

    def goal_in_view(self, position: tuple[float, float], goal: tuple[float, float]) -> bool:
        """Whether ``goal``'s pixel lies inside the view centred on ``position``."""
        return self.core.goal_in_view(position, goal)
