"""``harness/VesselNav-v0``: the paper's vessel simulator with planner and local view.

A *plan* is an origin and a destination circle in water, at most ``d_max`` apart and
connected by the path planner, with ``obstacles`` static vessels; it is split into
*episodes*, each towards an intermediate goal inside the 51 x 51 local view chosen by the
intermediate-goal rule; the next episode starts where the last one ended. See
docs/environments.md for every parameter, the observation values, the action geometry,
the outcomes, the ``info`` keys and the two episode modes.

This module is the Gymnasium layer (settings, reset, step, the episode bookkeeping): the map,
planner, coordinates, action geometry and drawing helpers are
:class:`~harness.envs.nav.core.NavCore`, the plans :class:`~harness.envs.nav.plans.PlanSampler`,
the settings :class:`~harness.envs.nav.settings.NavSettings`, and the per-plan rasters, views
and move evaluation :class:`~harness.envs.nav.episode.PlanState`.

Coordinates: positions and goals are ``(lon, lat)`` degrees. Internally the environment
works in continuous *padded pixel* coordinates ``(y, x)`` of the map raster padded by
``pad`` pixels of land (``y`` grows southwards, ``x`` eastwards).
"""

from __future__ import annotations

import difflib
from typing import Any

import gymnasium as gym
import numpy as np

from harness.dynamics import make_dynamics
from harness.envs.nav.core import NavCore
from harness.envs.nav.episode import PlanState
from harness.envs.nav.plans import PlanSampler
from harness.envs.nav.settings import NavSettings, checked_action
from harness.envs.nav.traffic import PlanTraffic, TrafficSettings
from harness.envs.render import render_vessel_frame
from harness.envs.views import GOAL, LAND, reset_options
from harness.errors import ConfigError
from harness.maps import GeoMap, MapSource
from harness.planning import PathPlanner, Simplifier

__all__ = ["VesselNavEnv"]

#: the scalar settings copied from :class:`NavSettings` onto the env (public attributes)
_SETTING_ATTRS = ("action_type", "episode_mode", "view_channels", "render_mode", "velocity",
                  "d_max", "agent_radius", "goal_radius", "obstacle_radius", "d_min",
                  "n_obstacles", "view_size", "half", "goal_box", "max_steps", "max_episodes",
                  "goal_draw_scale", "plan_attempts")
_NOT_SETTINGS = ("self", "map", "map_params", "planner", "planner_params", "simplifier",
                 "simplifier_params", "ais", "dynamics", "dynamics_params")
#: the moving-traffic settings (checked by :class:`TrafficSettings`)
_TRAFFIC_PARAMS = ("traffic", "traffic_ais", "traffic_vessels", "traffic_pattern", "traffic_duration",
                   "traffic_speed", "traffic_seed", "time_step", "frames", "near_miss",
                   "risk_domain", "risk_horizon", "traffic_behaviour", "traffic_behaviour_params",
                   "reward_colreg")


class VesselNavEnv(PlanState, gym.Env):
    """The paper's vessel-navigation simulator (``harness/VesselNav-v0``).

    A *plan* is an origin and a destination in water at most ``d_max`` apart that the path
    planner connects, with ``obstacles`` static vessels; the simplified path is split into
    *episodes*, each heading for an intermediate goal (the paper's rule). docs/environments.md
    has the details, figures and measured speeds.

    Observation
        ``Box(0, 255, (1, view_size, view_size), uint8)``: the local view centred on the
        vessel, water 0, land 128, obstacle vessels 77, the goal 255 (``view_channels=
        "layers"``: three 0/255 channels land, obstacles, goal); ``frames`` copies of it with
        moving traffic drawn as it was 0, 1, ... steps ago.
    Action
        ``Discrete(8)`` compass moves of ``velocity`` degrees per axis, or (``action_type=
        "continuous"``) ``Box(-1, 1, (2,), float32)`` scaled by ``velocity``; a NaN action is
        refused.
    Reward
        ``reward_arrive`` on reaching the goal or destination; ``reward_land``,
        ``reward_obstacle``, ``reward_vanish`` on those outcomes (``hit_vessel``, a moving
        traffic vessel: ``reward_obstacle``); otherwise shaping
        ``reward_goal_coef`` x (goal distance before - after) - ``reward_land_coef`` x (land
        distance before - after) + ``reward_step``.
    Episode end
        ``episode="goal"``: terminated on reaching the intermediate goal (the next reset goes on
        with the plan) or on hit_land / hit_obstacle / hit_vessel / vanish_target /
        arrive_destination;
        truncated after ``max_steps`` steps (timeout). ``episode="plan"``: one episode per plan.
        ``info["plan_ended"]`` / ``info["plan_success"]`` say how the plan ended.

    Arguments
    ``map`` (default ``"halifax"``)
        a nav map plugin name, a MapSource or a GeoMap (see docs/maps.md)
    ``map_params`` (default ``None``)
        parameters of the map plugin, e.g. {"resolution": 0.0005}
    ``planner`` (default ``"floyd"``)
        a path-planner plugin name (floyd, modified-floyd, astar) or a PathPlanner
    ``planner_params`` (default ``None``)
        parameters of the planner plugin
    ``simplifier`` (default ``"rdp"``)
        a simplifier plugin name (rdp, lardp, none) or a Simplifier
    ``simplifier_params`` (default ``None``)
        parameters of the simplifier, e.g. {"tolerance": 0.001}
    ``action_type`` (default ``"discrete"``)
        "discrete" (8 compass moves) or "continuous"
    ``velocity`` (default ``0.001``)
        degrees moved per axis per step (agents B1/B2: 0.0005)
    ``d_max`` (default ``0.02``)
        maximum origin-destination distance, degrees
    ``d_min`` (default ``goal_radius + agent_radius``)
        minimum origin-destination distance (a plan never starts inside its destination)
    ``obstacles`` (default ``30``)
        obstacle vessels per plan
    ``ais`` (default ``None``)
        AIS source for obstacle positions: a CSV path, a harness.ais.AISData or an (N, 2)
        lon/lat array; None: the synthetic sampler
    ``agent_radius`` (default ``0.00009``)
        vessel radius, degrees
    ``goal_radius`` (default ``0.001``)
        goal / destination circle radius, degrees
    ``obstacle_radius`` (default ``0.00019``)
        obstacle vessel radius, degrees
    ``view_size`` (default ``51``)
        side of the local view in pixels (odd)
    ``goal_box`` (default ``24``)
        half side, in pixels, of the intermediate-goal box
    ``max_steps`` (default ``100``)
        steps per episode before timeout
    ``max_episodes`` (default ``100``)
        episodes per plan
    ``episode`` (default ``"goal"``)
        episode mode, "goal" or "plan"
    ``view_channels`` (default ``"single"``)
        "single": one channel with the values below; "layers": three 0/255 channels (land,
        obstacles, goal)
    ``goal_draw_scale`` (default ``0.5``)
        the goal is drawn with radius goal_radius x goal_draw_scale (the original drew it at
        half its radius: 5 x 5 px)
    ``reward_arrive`` (default ``5.0``)
        reaching the intermediate goal or the destination
    ``reward_land`` (default ``-5.0``)
        hit_land
    ``reward_obstacle`` (default ``-5.0``)
        hit_obstacle
    ``reward_vanish`` (default ``-5.0``)
        vanish_target
    ``reward_goal_coef`` (default ``1000.0``)
        shaping: x (distance to the goal before - after), degrees
    ``reward_land_coef`` (default ``20.0``)
        shaping: x (distance to land before - after) is subtracted
    ``reward_step`` (default ``-0.01``)
        added to every non-terminal step
    ``plan_attempts`` (default ``1000``)
        origin/destination pairs tried per plan before giving up (MapError)
    ``traffic`` (default ``None``)
        moving traffic: "none" (the default: the paper's static obstacles only), "synthetic"
        or "ais" (the default when traffic_ais is given); docs/environments.md "Moving traffic"
    ``traffic_ais`` (default ``None``)
        AIS tracks for traffic="ais": a CSV/NMEA path, an AISData or resampled Tracks
    ``traffic_vessels`` (default ``None``)
        synthetic: vessels generated (default 20; 0: no moving traffic); AIS: at most this
        many tracks (default all)
    ``traffic_pattern`` (default ``"random"``)
        synthetic traffic: "random" (planner paths between random water points), "lanes"
        (two-way flows on 3 fixed lanes), "head-on" (one two-way lane through the middle),
        "crossing" (two lanes crossing at right angles)
    ``traffic_duration`` (default ``7200.0``)
        seconds of synthetic traffic generated
    ``traffic_speed`` (default ``(5.0, 15.0)``)
        synthetic vessels' speed range, knots
    ``traffic_seed`` (default ``0``)
        seed of the synthetic traffic record
    ``time_step`` (default ``20.0``)
        seconds per env step (the traffic is resampled to it)
    ``frames`` (default ``1``)
        observation copies per step; copy j shows the traffic as it was j steps ago
    ``near_miss`` (default ``100.0``)
        metres between centres below which a pass is a near miss (plan_risk)
    ``risk_domain`` (default ``500.0``)
        metres: a DCPA below this (0 <= TCPA <= risk_horizon) is a risk of collision
    ``risk_horizon`` (default ``600.0``)
        seconds: the largest TCPA that makes an encounter
    ``traffic_behaviour`` (default ``"replay"``)
        how the traffic moves: "replay" (its record, blind to everyone) or "colreg" (target
        ships that give way and stand on as COLREG rules 13 - 17 ask and then rejoin their
        record; :mod:`harness.reactive`); docs/environments.md "Reactive traffic"
    ``traffic_behaviour_params`` (default ``None``)
        settings of "colreg" (:class:`harness.reactive.ColregParams`)
    ``reward_colreg`` (default ``0.0``)
        the COLREG reward term: this is subtracted from a step's reward when its move breaks
        a rule against a target at risk (:func:`harness.colregs.step_violation`; 0: off)
    ``dynamics`` (default ``"kinematic"``)
        a dynamics plugin name, class or instance: "kinematic" (the paper's: an action sets
        the velocity), "nomoto" (first-order steering, an action is a heading to steer),
        "nomoto-rudder" (an action is a rudder command); docs/environments.md "Dynamics"
    ``dynamics_params`` (default ``None``)
        parameters of the dynamics plugin, e.g. {"vessel": "large"}
    ``render_mode`` (default ``None``)
        None or "rgb_array"
    ``seed`` (default ``None``)
        seed used by the first reset() when it gets none

    Version history
        v0: the paper's environment as in the authors' original code (see
        ../shared/docs/paper-and-original-environment.md for the numbers the paper omits).

    Augmentations use :attr:`action_type`, :attr:`action_directions`, :meth:`rotate_action`,
    :meth:`local_view`, :meth:`evaluate_transition` and :meth:`goal_in_view`; tests and
    scripted scenarios use :meth:`set_plan`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    #: the view's pixel values an agent may read (:meth:`harness.agents.EnvSpec.from_env`)
    goal_value = GOAL
    wall_value = LAND

    @classmethod
    def check_settings(cls, **settings: Any) -> None:
        """Validate env settings (the keyword arguments of ``harness/VesselNav-v0`` other than
        the map, planner, simplifier and AIS source) without building the env: unknown keys
        and bad values raise :class:`ConfigError`. The suite loader checks every cell with it."""
        cls.make_settings(**settings)

    @classmethod
    def make_settings(cls, **settings: Any) -> NavSettings:
        """The checked :class:`NavSettings` of these keyword arguments (the env's defaults for
        the others; the map, planner, simplifier and AIS arguments are ignored)."""
        import inspect

        sig = inspect.signature(cls.__init__)
        known = [k for k in sig.parameters if k != "self"]
        for key in settings:
            if key not in known:
                close = difflib.get_close_matches(key, known, n=1)
                raise ConfigError(f"harness/VesselNav-v0 has no setting {key!r}"
                                  + (f"; did you mean {close[0]!r}?" if close else
                                     f"; settings: {', '.join(known)}"))
        bound = sig.bind_partial(None, **settings)
        bound.apply_defaults()
        args = bound.arguments
        TrafficSettings.check(**{k: args[k] for k in _TRAFFIC_PARAMS})
        make_dynamics(args["dynamics"], args["dynamics_params"])
        return NavSettings.check(**{k: v for k, v in args.items()
                                    if k not in _NOT_SETTINGS and k not in _TRAFFIC_PARAMS})

    def __init__(
        self,
        map: str | GeoMap | MapSource = "halifax",
        map_params: dict[str, Any] | None = None,
        planner: str | PathPlanner = "floyd",
        planner_params: dict[str, Any] | None = None,
        simplifier: str | Simplifier = "rdp",
        simplifier_params: dict[str, Any] | None = None,
        action_type: str = "discrete",
        velocity: float = 0.001,
        d_max: float = 0.02,
        d_min: float | None = None,
        obstacles: int = 30,
        ais: Any = None,
        agent_radius: float = 0.00009,
        goal_radius: float = 0.001,
        obstacle_radius: float = 0.00019,
        view_size: int = 51,
        goal_box: int = 24,
        max_steps: int = 100,
        max_episodes: int = 100,
        episode: str = "goal",
        view_channels: str = "single",
        goal_draw_scale: float = 0.5,
        reward_arrive: float = 5.0,
        reward_land: float = -5.0,
        reward_obstacle: float = -5.0,
        reward_vanish: float = -5.0,
        reward_goal_coef: float = 1000.0,
        reward_land_coef: float = 20.0,
        reward_step: float = -0.01,
        plan_attempts: int = 1000,
        traffic: str | None = None,
        traffic_ais: Any = None,
        traffic_vessels: int | None = None,
        traffic_pattern: str = "random",
        traffic_duration: float = 7200.0,
        traffic_speed: tuple[float, float] | list[float] = (5.0, 15.0),
        traffic_seed: int = 0,
        time_step: float = 20.0,
        frames: int = 1,
        near_miss: float = 100.0,
        risk_domain: float = 500.0,
        risk_horizon: float = 600.0,
        traffic_behaviour: str = "replay",
        traffic_behaviour_params: dict[str, Any] | None = None,
        reward_colreg: float = 0.0,
        dynamics: Any = "kinematic",
        dynamics_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        seed: int | None = None,
    ):

        # -- parameters (checked without building anything: check_settings) --------------
        settings = NavSettings.check(action_type=action_type, episode=episode,
            view_channels=view_channels, render_mode=render_mode, velocity=velocity,
            d_max=d_max, agent_radius=agent_radius, goal_radius=goal_radius,
            obstacle_radius=obstacle_radius, d_min=d_min, obstacles=obstacles,
            view_size=view_size, goal_box=goal_box, max_steps=max_steps,
            max_episodes=max_episodes, goal_draw_scale=goal_draw_scale,
            plan_attempts=plan_attempts, reward_arrive=reward_arrive, reward_land=reward_land,
            reward_obstacle=reward_obstacle, reward_vanish=reward_vanish,
            reward_goal_coef=reward_goal_coef, reward_land_coef=reward_land_coef,
            reward_step=reward_step, seed=seed)
        for name in _SETTING_ATTRS:
            setattr(self, name, getattr(settings, name))
        self.rewards = dict(settings.rewards)
        self._default_seed = settings.default_seed
        tset = TrafficSettings.check(
            traffic=traffic, traffic_ais=traffic_ais, traffic_vessels=traffic_vessels,
            traffic_pattern=traffic_pattern, traffic_duration=traffic_duration, traffic_speed=traffic_speed,
            traffic_seed=traffic_seed, time_step=time_step, frames=frames, near_miss=near_miss,
            risk_domain=risk_domain, risk_horizon=risk_horizon,
            traffic_behaviour=traffic_behaviour, traffic_behaviour_params=traffic_behaviour_params,
            reward_colreg=reward_colreg)
        self.traffic_settings = tset
        self.traffic_kind, self.frames, self.time_step = tset.kind, tset.frames, tset.time_step

        # -- map, planner, simplifier, obstacle source, spaces: the navigation core -------
        self.core = core = NavCore(settings, map=map, map_params=map_params, planner=planner,
                                   planner_params=planner_params, simplifier=simplifier,
                                   simplifier_params=simplifier_params, ais=ais)
        self.plan_sampler = PlanSampler(core)
        self.geomap, self.planner_name = core.geomap, core.planner_name
        self.planner, self.simplifier, self.ais = core.planner, core.simplifier, core.ais
        self.resolution, self.pad = core.resolution, core.pad
        self.observation_space = core.observation_space
        if self.frames > 1:
            c, n = core.observation_space.shape[0], self.view_size
            self.observation_space = gym.spaces.Box(0, 255, (c * self.frames, n, n), np.uint8)
        self.action_space = core.action_space
        self.action_directions = core.action_directions
        # -- vessel dynamics (kinematic by default: the step's own fast path below) ---------
        self.dynamics = make_dynamics(dynamics, dynamics_params)
        lat_mid = 0.5 * (core.geomap.bbox[2] + core.geomap.bbox[3])
        self.dynamics.bind(action_type=self.action_type, velocity=self.velocity,
                           time_step=tset.time_step, latitude=lat_mid)
        self.control = type(self.dynamics).capabilities.get("control", "direction")
        self._kinematic = type(self.dynamics).name == "kinematic"
        if not self._kinematic:
            self.action_space = self.dynamics.action_space()
            self.action_directions = self.dynamics.action_directions()
        # the step's hot path reads these directly
        self._md = md = core.md
        self._inv_res, self._lon_min, self._lat_max = core.inv_res, core.lon_min, core.lat_max
        self._r_obs_contact, self._r_goal_contact = core.r_obs_contact, core.r_goal_contact

        self._init_plan_state(md)

        # -- moving traffic (none by default: the paper's static obstacles only) -----------
        moving = tset.kind != "none" and not (tset.kind == "synthetic" and tset.vessels == 0)
        self.traffic: PlanTraffic | None = None
        if moving and tset.behaviour == "colreg":
            from harness.envs.nav.reactive import ReactiveTraffic

            self.traffic = ReactiveTraffic(core, tset, traffic_ais, dict(tset.behaviour_params))
        elif moving:
            self.traffic = PlanTraffic(core, tset, traffic_ais)
        self._t = 0  # steps since the plan started (the traffic clock)
        self._track: list[tuple[float, float]] = []  # the plan's positions, per step
        self._pos_step: dict[tuple[float, float], int] = {}  # position -> its step (relabelling)

    # ==================================================================================
    # action geometry (for augmentations)
    # ==================================================================================
    def rotate_action(self, action: Any, k: int) -> Any:
        """The action that matches ``action`` on the map turned by ``k`` quarter turns
        counter-clockwise (the observation ``np.rot90(obs, k, axes=(-2, -1))``): its
        direction ``(east, north)`` turned by ``k * 90`` degrees counter-clockwise,
        ``(e, n) -> (-n, e)`` per quarter turn. Works on one action or an array of them
        (discrete: integers; continuous: ``(..., 2)`` floats). Refused under rudder control
        (a rudder command does not turn with the map)."""
        if self.control == "rudder":
            raise ConfigError(f"dynamics {type(self.dynamics).name!r} takes rudder commands: "
                              "they do not rotate with the map (no SAR / D4 with it)")
        return self.core.rotate_action(action, k)

    # ==================================================================================
    # Gymnasium API
    # ==================================================================================
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start the next episode: in ``episode="goal"`` mode the next intermediate goal of
        the plan in progress, or a new plan when it ended; in ``episode="plan"`` mode a new
        plan. ``seed`` restarts the plan sequence (plan ids from 0). ``options``:
        ``new_plan=True`` abandons the plan in progress; ``plan={...}`` starts the given plan
        (keys of :meth:`set_plan`); ``traffic_start=s`` starts a new plan's moving traffic at
        record step ``s`` instead of a drawn one. A reset before the episode ended abandons
        its plan."""
        if seed is None and self._default_seed is not None and not self._seeded:
            seed = self._default_seed
        options = reset_options(options)
        super().reset(seed=seed)
        if seed is not None or not self._seeded:
            # the plan sequence depends on this seed only (one generator per plan id)
            self.plan_sampler.reseed(int(self.np_random.integers(0, 2**63 - 1)))
            self._seeded = True
            self._plan_counter = 0
            self._plan_alive = False
        if "plan" in options:
            p = dict(options["plan"])
            self.set_plan(p.pop("origin"), p.pop("destination"), **p)
        if (not self._plan_alive or self.episode_mode == "plan" or not self._episode_over
                or options.get("new_plan") or self.plan_sampler.pending is not None):
            self._start_plan(options.get("traffic_start"))
        self._next_goal()
        self._episode_over = False
        assert self.plan is not None
        info = {"plan_id": self.plan.plan_id, "position": self._pos, "goal": self._goal,
                "destination": self._dest, "episode_in_plan": self._episode_in_plan}
        return self._observe(), info

    def step(self, action: Any):
        if self._episode_over:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        if self._kinematic:
            dlon, dlat = self.core.action_delta(action)
        else:
            dlon, dlat = self.dynamics.step(checked_action(self.action_space, action))
        prev = self._pos
        pos = (prev[0] + dlon, prev[1] + dlat)
        goal = self._goal
        if self.traffic is None:
            reward, outcome = self._evaluate(prev, pos, goal)
        else:
            reward, outcome = self._evaluate(prev, pos, goal, self._t)
            if self.traffic_settings.reward_colreg and self._t and outcome == "normal":
                reward -= self.traffic_settings.reward_colreg * self._colreg_violation(pos)
            self._t += 1
            self._track.append(pos)
            self._pos_step[pos] = self._t
        self._pos = pos
        self._step_in_episode += 1
        terminated = truncated = plan_ended = success = False
        if outcome == "normal":
            if self._step_in_episode >= self.max_steps:
                outcome = "timeout"
                truncated = plan_ended = True
        elif outcome == "arrive_target":
            if self._episode_in_plan >= self.max_episodes:
                plan_ended = True  # out of episodes: the plan fails
                if self.episode_mode == "goal":
                    terminated = True
                else:
                    truncated = True
            elif self.episode_mode == "goal":
                terminated = True
            else:
                self._next_goal()
        elif outcome == "arrive_destination":
            terminated = plan_ended = success = True
        else:  # hit_land, hit_obstacle, hit_vessel, vanish_target
            terminated = plan_ended = True
        if plan_ended:
            self._plan_alive = False
            self.plans_ended += 1
            self.plans_succeeded += success
        if terminated or truncated:
            self._episode_over = True
        if self.render_mode is not None:
            self._trajectory.append(pos)
        info = {"outcome": outcome, "plan_id": self._plan_counter - 1, "plan_ended": plan_ended,
                "plan_success": success, "position": pos, "prev_position": prev, "goal": goal,
                "episode_in_plan": self._episode_in_plan, "step_in_episode": self._step_in_episode}
        if not self._kinematic:
            info["vessel_state"] = self.dynamics.state()
        return self._observe(), reward, terminated, truncated, info

    # ==================================================================================
    # rendering and read-only state
    # ==================================================================================
    def render(self) -> np.ndarray | None:
        """``render_mode="rgb_array"``: the global map (vessel, obstacles, path, goal)
        beside the local view, as an ``(H, W, 3)`` uint8 image."""
        if self.render_mode != "rgb_array":
            return None
        return render_vessel_frame(self)

    @property
    def position(self) -> tuple[float, float]:
        return self._pos

    @property
    def goal(self) -> tuple[float, float]:
        return self._goal

    @property
    def destination(self) -> tuple[float, float]:
        return self._dest

    @property
    def trajectory(self) -> list[tuple[float, float]]:
        """Positions of the current plan so far (recorded when ``render_mode`` is set)."""
        return list(self._trajectory)

    @property
    def plan_seed(self) -> int:
        return self.plan_sampler.plan_seed
