"""Plans and plan sampling for the navigation environments.

A :class:`Plan` is an origin and a destination in water at most ``d_max`` apart that the
path planner connects, with the plan's static obstacle vessels, the planner's path and the
simplified path (the waypoints). :class:`PlanSampler` draws them over a
:class:`~harness.envs.nav.core.NavCore`: plan ``i`` depends on the sampler's plan seed and
``i`` only.

Plans are drawn in batches of :data:`PLAN_BATCH` with numpy (batch ``b`` from its own
generator seeded by (plan seed, b)): per plan the obstacles, :data:`ORIGIN_TRIES` origins on
water clear of the obstacles and, for each, the first of :data:`DEST_TRIES` destination
candidates (uniform in the disc of radius d_max, >= d_min away, on water, off the
obstacles). The first origin the planner connects to its destination makes the plan; when
none does, the plan's own generator (seeded by (plan seed, i)) draws further pairs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.envs.nav.core import NavCore
from harness.envs.views import WATER, disc_pixels_many
from harness.errors import ConfigError, MapError

__all__ = ["Plan", "PlanSampler", "PLAN_BATCH", "ORIGIN_TRIES", "DEST_TRIES"]

#: plans sampled together; origins per plan in a batch; destination candidates per origin
PLAN_BATCH = 32
ORIGIN_TRIES = 4
DEST_TRIES = 16


@dataclass(frozen=True, eq=False)
class Plan:
    """One plan: origin, destination, the static obstacles and the planned path."""

    plan_id: int
    origin: tuple[float, float]
    destination: tuple[float, float]
    obstacles: np.ndarray  # (K, 2) lon/lat
    path: np.ndarray  # (N, 2) planner path, origin ... destination
    waypoints: np.ndarray  # (M, 2) simplified path, origin ... destination
    meta: dict[str, Any] = field(default_factory=dict)


class PlanSampler:
    """The plans of one navigation core: :meth:`make_plan` gives plan ``plan_id`` for the
    current :attr:`plan_seed` (set by :meth:`reseed`), or the plan given to
    :meth:`set_plan` once. Sampled plans come with their obstacles' pixels precomputed."""

    def __init__(self, core: NavCore):
        self.core = core
        self.plan_seed = 0
        self.pending: dict[str, Any] | None = None
        self._batch: dict[str, Any] | None = None

    def reseed(self, plan_seed: int, *, drop_pending: bool = False) -> None:
        """Restart the plan sequence from ``plan_seed`` (``drop_pending``: forget a plan
        given to :meth:`set_plan` and not made yet)."""
        self.plan_seed, self._batch = int(plan_seed), None
        if drop_pending:
            self.pending = None

    def set_plan(self, origin: tuple[float, float], destination: tuple[float, float],
                 obstacles: Any = None, path: Any = None) -> None:
        """Make the next :meth:`make_plan` return this plan (see :meth:`VesselNavEnv.set_plan`)."""
        core = self.core
        origin = core.check_point("origin", origin)
        destination = core.check_point("destination", destination)
        obs = None
        if obstacles is not None:
            obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
            if not np.isfinite(obs).all():
                raise ConfigError("obstacle positions must be finite lon/lat pairs")
        wp = None
        if path is not None:
            wp = np.asarray(path, dtype=float).reshape(-1, 2)
            if len(wp) < 1 or not np.isfinite(wp).all():
                raise ConfigError("path must be a non-empty (N, 2) array of finite lon/lat")
        self.pending = {"origin": origin, "destination": destination,
                        "obstacles": obs, "path": wp}

    def _plan_batch(self, b: int) -> dict[str, Any]:
        if self._batch is not None and self._batch["b"] == b and self._batch["seed"] == self.plan_seed:
            return self._batch
        core, s = self.core, self.core.settings
        B, K, D, n = PLAN_BATCH, ORIGIN_TRIES, DEST_TRIES, s.n_obstacles
        rng = np.random.default_rng(np.random.SeedSequence(self.plan_seed, spawn_key=(b,)))
        if n and core.ais is not None:  # a random subset of the AIS positions per plan
            pos = core.ais_positions
            m = len(pos)
            if m <= 4 * n:
                idx = np.argsort(rng.random((B, m)), axis=1)[:, :n]
            else:
                idx = np.stack([rng.choice(m, n, replace=False) for _ in range(B)])
            obs = pos[idx]
        else:
            obs = core.water_points(rng, B * n).reshape(B, n, 2)
        org = core.water_points(rng, B * K).reshape(B, K, 2)
        u = rng.random((B, K, D, 2))
        rad = s.d_max * np.sqrt(u[..., 0])
        ang = 2.0 * np.pi * u[..., 1]
        dst = org[:, :, None, :] + np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=-1)
        valid = (rad >= s.d_min) & core.on_water(dst)
        first = valid.argmax(axis=2)
        ok = valid.any(axis=2)
        dest = np.take_along_axis(dst, first[:, :, None, None], axis=2)[:, :, 0, :]
        if obs.shape[1]:  # origins and destinations clear of the plan's obstacles
            co, cd = core.clearances()
            ox_, oy_ = obs[:, None, :, 0], obs[:, None, :, 1]
            d_o = (org[:, :, None, 0] - ox_) ** 2 + (org[:, :, None, 1] - oy_) ** 2
            d_d = (dest[:, :, None, 0] - ox_) ** 2 + (dest[:, :, None, 1] - oy_) ** 2
            ok &= (d_o.min(-1) > co * co) & (d_d.min(-1) > cd * cd)
        # obstacle stamps (flat padded indices), split per plan
        wp = core.md.base.shape[1]
        m = obs.shape[1]
        oy, ox = core.to_px(obs[..., 0].ravel(), obs[..., 1].ravel())
        r, c, owner = disc_pixels_many(oy, ox, core.r_obs_draw)
        drawn = r * wp + c
        keep = core.md.base.reshape(-1)[drawn] == WATER  # land stays land
        drawn, owner = drawn[keep], owner[keep]
        cuts = np.searchsorted(owner, np.arange(0, B * m + 1, max(m, 1))) if m else np.zeros(B + 1, int)
        near = (core.near_offsets[None, :]
                + (oy.astype(np.intp) * wp + ox.astype(np.intp))[:, None]).reshape(B, -1)
        self._batch = {
            "b": b, "seed": self.plan_seed, "obstacles": obs, "origins": org, "dest": dest,
            "ok": ok, "oy": oy.reshape(B, m), "ox": ox.reshape(B, m), "near": near,
            "drawn": [drawn[cuts[j]:cuts[j + 1]] for j in range(B)],
        }
        return self._batch

    def make_plan(self, plan_id: int) -> tuple[Plan, tuple[Any, ...] | None]:
        """The plan and its precomputed obstacle pixels (``None``: compute them with
        :meth:`NavCore.obstacle_pixels`)."""
        pending, self.pending = self.pending, None
        if pending is not None:
            return self._pending_to_plan(plan_id, pending), None
        core, s = self.core, self.core.settings
        batch = self._plan_batch(plan_id // PLAN_BATCH)
        j = plan_id % PLAN_BATCH
        obstacles = batch["obstacles"][j]
        px = (batch["drawn"][j], batch["near"][j], batch["oy"][j], batch["ox"][j])
        for k in range(ORIGIN_TRIES):
            if not batch["ok"][j, k]:
                continue
            origin = (float(batch["origins"][j, k, 0]), float(batch["origins"][j, k, 1]))
            dest = (float(batch["dest"][j, k, 0]), float(batch["dest"][j, k, 1]))
            plan = self._connect(plan_id, origin, dest, obstacles, attempts=k + 1)
            if plan is not None:
                return plan, px
        # rare: keep drawing pairs from the plan's own generator
        rng = np.random.default_rng(np.random.SeedSequence(self.plan_seed, spawn_key=(plan_id, 1)))
        co, cd = core.clearances()
        for attempt in range(ORIGIN_TRIES + 1, s.plan_attempts + 1):
            o = core.water_points(rng, 1)[0]
            u = rng.random((DEST_TRIES, 2))
            rad = s.d_max * np.sqrt(u[:, 0])
            ang = 2.0 * np.pi * u[:, 1]
            cand = o + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
            valid = (rad >= s.d_min) & core.on_water(cand)
            if len(obstacles):
                if (((obstacles - o) ** 2).sum(-1) <= co * co).any():
                    continue
                valid &= (((cand[:, None, :] - obstacles[None]) ** 2).sum(-1) > cd * cd).all(-1)
            if not valid.any():
                continue
            d = cand[int(valid.argmax())]
            plan = self._connect(plan_id, (float(o[0]), float(o[1])), (float(d[0]), float(d[1])),
                                 obstacles, attempts=attempt)
            if plan is not None:
                return plan, px
        lon0, lon1, lat0, lat1 = core.geomap.bbox
        across = float(np.hypot(lon1 - lon0, lat1 - lat0))
        if s.d_max > across:  # destinations fall off the map, not short of water
            raise MapError(f"no connected origin/destination pair found on map "
                           f"{core.geomap.name!r} after {s.plan_attempts} attempts: d_max="
                           f"{s.d_max:g} is larger than the map ({across:.3g} degrees across), so "
                           f"almost every destination falls off it; use d_max <= {across:.3g}")
        raise MapError(f"no connected origin/destination pair within d_max={s.d_max} found on "
                       f"map {core.geomap.name!r} after {s.plan_attempts} attempts; increase "
                       "d_max or plan_attempts, or check that the map has connected water")

    def _connect(self, plan_id: int, origin: tuple[float, float], dest: tuple[float, float],
                 obstacles: np.ndarray, **meta: Any) -> Plan | None:
        result = self.core.planner.plan(origin, dest)
        if not result.reachable or len(result.path) == 0:
            return None
        path = np.asarray(result.path, dtype=float)
        return self.finish_plan(plan_id, origin, dest, obstacles, path, self.simplify(path), **meta)

    def _pending_to_plan(self, plan_id: int, pending: dict[str, Any]) -> Plan:
        origin, dest = pending["origin"], pending["destination"]
        if pending["path"] is not None:
            path = waypoints = pending["path"]
        else:
            result = self.core.planner.plan(origin, dest)
            if not result.reachable:
                raise ConfigError(f"the planner cannot connect {origin} to {dest}: {result.reason}")
            path = np.asarray(result.path, dtype=float)
            waypoints = self.simplify(path)
        obstacles = pending["obstacles"]
        if obstacles is None:  # the obstacles the sampled plan of this id would have
            obstacles = self._plan_batch(plan_id // PLAN_BATCH)["obstacles"][plan_id % PLAN_BATCH]
        return self.finish_plan(plan_id, origin, dest, obstacles, path, waypoints, given=True)

    def simplify(self, path: np.ndarray) -> np.ndarray:
        """The simplifier's waypoints of a ``(N, 2)`` lon/lat path (paths of <= 2 points as given)."""
        if len(path) <= 2:
            return path
        return np.asarray(self.core.simplifier.simplify(path, self.core.geomap), dtype=float)

    def make_plans_apart(self, n: int, next_id: Callable[[], int], static: np.ndarray | None,
                         others: np.ndarray) -> tuple[list[Plan], np.ndarray]:
        """``n`` plans (ids from ``next_id()``) whose origins are clear of each other and of
        the ``(M, 2)`` lon/lat ``others``, and, when ``static`` obstacles are given, origins
        and destinations clear of those; returns the plans and the static obstacles (the
        first plan's when none were given). MapError after ``plan_attempts`` rejections."""
        core = self.core
        plans: list[Plan] = []
        co, cd = core.clearances()
        tries = 0
        while len(plans) < n:
            plan, _ = self.make_plan(next_id())
            if static is None:
                static = plan.obstacles
            o = np.asarray(plan.origin)
            dst = np.asarray(plan.destination)
            taken = [np.asarray(p.origin) for p in plans]
            bad = False
            if taken and (((np.asarray(taken) - o) ** 2).sum(-1) <= (2 * co) ** 2).any():
                bad = True
            if not bad and len(others) and (((others - o) ** 2).sum(-1) <= co * co).any():
                bad = True
            if not bad and len(static) and static is not plan.obstacles:
                bad = bool((((static - o) ** 2).sum(-1) <= co * co).any()
                           or (((static - dst) ** 2).sum(-1) <= cd * cd).any())
            if bad:
                tries += 1
                if tries > core.settings.plan_attempts:
                    raise MapError(f"could not place {n} ego vessels clear of each other "
                                   f"and of the traffic on map {core.geomap.name!r} after "
                                   f"{core.settings.plan_attempts} attempts; use fewer "
                                   "egos or vessels")
                continue
            plans.append(plan)
        return plans, (np.zeros((0, 2)) if static is None else static)

    @staticmethod
    def finish_plan(plan_id: int, origin: tuple[float, float], dest: tuple[float, float],
                    obstacles: Any, path: np.ndarray, waypoints: np.ndarray,
                    **meta: Any) -> Plan:
        """A :class:`Plan` whose waypoints end at ``dest`` (appended when they do not)."""
        wp = np.asarray(waypoints, dtype=float).reshape(-1, 2)
        if len(wp) == 0 or wp[-1, 0] != dest[0] or wp[-1, 1] != dest[1]:
            wp = np.vstack([wp, dest])
        obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 2)
        return Plan(plan_id, origin, dest, obstacles, path.reshape(-1, 2), wp, meta)


def first_waypoint(plan: Plan) -> int:
    """The index of the first waypoint to aim for: the origin itself is never an
    intermediate goal."""
    wp0 = plan.waypoints[0]
    return int(len(plan.waypoints) > 1 and wp0[0] == plan.origin[0]
               and wp0[1] == plan.origin[1])
