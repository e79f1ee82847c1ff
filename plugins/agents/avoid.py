"""``avoid`` — follow the plan and steer clear of land and vessels, without learning.

A classical reference for learned navigators (issue #17), on both action types: the heading
closest to the goal among those that are free for ``lookahead`` pixels (a velocity-obstacle
test against what the local view shows, over a short horizon), optionally bent by an
artificial potential field (Khatib 1986).

* **Look-ahead**: of the candidate headings (discrete: the env's action directions;
  continuous: ``headings`` evenly spaced directions at ``speed``), those whose ray from the
  vessel meets a hazard pixel (land / outside the map, obstacle or traffic vessel: any pixel
  that is neither water nor the goal) within ``lookahead`` pixels are dropped; of the rest,
  the one closest in angle to the steering vector is taken. When every heading is blocked,
  the one with the longest free ray. No goal in view: a random action, as ``greedy``.
* **Steering vector**: the unit vector to the goal in the view (``greedy``'s), plus, with
  ``gain > 0``, the repulsion of every hazard pixel within ``radius`` pixels,
  ``gain * (1/d - 1/radius) / d^2`` away from it (scaled so that ``gain = 1`` balances the
  attraction one pixel inside the radius of a wall).

Defaults measured on Halifax (d_max 0.02, 30 obstacles, 2 x 100 plans, docs/agents.md):
look-ahead alone (``gain=0``, ``lookahead=7``; one step is 5 pixels there) 97 % against
``greedy``'s 83 %; every repulsion gain tried (0.2 – 2) was worse (64 – 87 %: the field
pushes the vessel off the plan until the goal leaves the view, or into loops). With static
obstacles it is ``greedy`` that does not sail into what it can see; once traffic moves (the
vessels drawn where they are at each step) it reacts the same way. It knows no rules of the
road.

* **Moving vessels** (velocity obstacles on the view): with stacked frames (VesselNav's
  ``frames >= 2``, single-channel views) each vessel's displacement since the previous
  frame is its velocity, and the pixels it will sweep over the next ``motion_steps`` steps
  are hazards too (a time-free velocity obstacle over that horizon: conservative). With one
  frame it sees only where vessels are.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.agents import EnvSpec, check_range, hp
from harness.errors import ConfigError

from .greedy import Greedy, GreedyConfig


@dataclass
class AvoidConfig(GreedyConfig):
    radius: float = hp(10.0, "repulsion radius in view pixels (hazards farther away are ignored)")
    gain: float = hp(0.0, "potential-field repulsion relative to the attraction (0: look-ahead only, the measured best)")
    lookahead: float = hp(7.0, "pixels a heading must be free of hazards ahead of the vessel")
    headings: int = hp(32, "continuous actions: candidate headings (evenly spaced)")
    water_value: int = hp(0, "pixel value of water in the view")
    motion_steps: int = hp(1, "with stacked frames (env frames >= 2): vessels count as hazards where their observed motion takes them in this many steps (0: where they are now)")
    obstacle_value: int = hp(77, "pixel value of vessels in the view (for their motion)")

    def __post_init__(self) -> None:
        super().__post_init__()
        who = "agent 'avoid'"
        check_range(who, "radius", self.radius, 1.0, 1000.0)
        check_range(who, "gain", self.gain, 0.0, 1e6)
        check_range(who, "lookahead", self.lookahead, 0.0, 1000.0)
        check_range(who, "headings", self.headings, 4, 720)
        check_range(who, "water_value", self.water_value, 0, 255)
        check_range(who, "motion_steps", self.motion_steps, 0, 50)
        check_range(who, "obstacle_value", self.obstacle_value, 0, 255)


class Avoid(Greedy):
    """Look-ahead avoidance (and an optional potential field) on the local view: the plan,
    minus what it would hit."""

    name: ClassVar[str] = "avoid"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False, "env_kinds": {"nav"},
                                              "controls": {"direction"}}
    Config: ClassVar[type] = AvoidConfig

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        super().__init__(observation_space, action_space, seed, env_spec, **hyperparams)
        c: AvoidConfig = self.config
        if self.env_spec.agent_value is not None:
            raise ConfigError("agent 'avoid' needs an agent-centred view (VesselNav-v0); on the "
                              "grid world use greedy")
        if self.action_type == "discrete":
            self.candidates = self.unit_dirs
        else:
            ang = np.arange(c.headings) * (2 * np.pi / c.headings)
            self.candidates = np.column_stack([np.sin(ang), np.cos(ang)])  # (east, north)
        h, w = np.asarray(observation_space.shape)[-2:]
        self.centre = ((h - 1) / 2.0, (w - 1) / 2.0)
        # ray samples along each candidate, half a pixel apart
        steps = np.arange(1, max(int(np.ceil(c.lookahead * 2)), 1) + 1) / 2.0
        self.ray_steps = steps[steps <= c.lookahead] if c.lookahead > 0 else np.zeros(0)

    def hazards(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        img = obs[0]
        mask = (img != self.config.water_value) & (img != self.goal_value)
        if obs.shape[0] >= 2 and self.env_spec.goal_channel == 0 and self.config.motion_steps:
            mask |= self.predicted(obs[0] == self.config.obstacle_value,
                                   obs[1] == self.config.obstacle_value)
        return mask

    def predicted(self, now: np.ndarray, before: np.ndarray) -> np.ndarray:
        """Pixels that the vessels of ``now`` sweep over the next ``motion_steps`` steps,
        each moving on by its displacement since ``before`` (the previous frame: components
        matched by nearest centroid within 12 px; a static obstacle has no displacement)."""
        import cv2

        out = np.zeros_like(now)
        n0, lab0, _, cen0 = cv2.connectedComponentsWithStats(now.astype(np.uint8), connectivity=8)
        if n0 <= 1:
            return out
        n1, _, _, cen1 = cv2.connectedComponentsWithStats(before.astype(np.uint8), connectivity=8)
        if n1 <= 1:
            return out
        cen1 = cen1[1:]
        h, w = now.shape
        for k in range(1, n0):
            d = cen1 - cen0[k]
            j = int(np.argmin((d * d).sum(1)))
            v = cen0[k] - cen1[j]  # (x, y) px per step
            if (v * v).sum() > 144 or (v * v).sum() < 0.25:
                continue  # no match, or standing still
            ys, xs = np.nonzero(lab0 == k)
            m = self.config.motion_steps
            # sub-steps of at most a pixel, so that the swept band has no gaps
            for t in np.linspace(0.0, m, m * int(np.ceil(np.sqrt((v * v).sum()))) + 1)[1:]:
                yy = np.rint(ys + t * v[1]).astype(int)
                xx = np.rint(xs + t * v[0]).astype(int)
                ok = (yy >= 0) & (yy < h) & (xx >= 0) & (xx < w)
                out[yy[ok], xx[ok]] = True
        return out

    def _free_length(self, mask: np.ndarray) -> np.ndarray:
        """Per candidate: how far (pixels) its ray runs before a hazard (inf when free)."""
        n = len(self.candidates)
        if not self.ray_steps.size:
            return np.full(n, np.inf)
        r0, c0 = self.centre
        rows = np.rint(r0 - self.candidates[:, 1:2] * self.ray_steps[None]).astype(int)
        cols = np.rint(c0 + self.candidates[:, 0:1] * self.ray_steps[None]).astype(int)
        h, w = mask.shape
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        hit = np.zeros_like(rows, dtype=bool)
        hit[inside] = mask[rows[inside], cols[inside]]
        first = np.where(hit.any(1), hit.argmax(1), -1)
        return np.where(first >= 0, self.ray_steps[np.maximum(first, 0)], np.inf)

    def force(self, mask: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The steering vector: towards the goal, plus the hazards' repulsion (``gain > 0``)."""
        c: AvoidConfig = self.config
        attract = goal / np.linalg.norm(goal)
        if c.gain == 0:
            return attract
        rows, cols = np.nonzero(mask)
        if not rows.size:
            return attract
        r0, c0 = self.centre
        away = np.column_stack([c0 - cols, rows - r0]).astype(float)  # (east, north) from hazard
        d = np.linalg.norm(away, axis=1)
        near = (d > 0) & (d < c.radius)
        if not near.any():
            return attract
        d, away = d[near], away[near]
        mag = (1.0 / d - 1.0 / c.radius) / d ** 2
        # one pixel inside the radius of a straight wall ~ balances the attraction at gain 1
        norm = (1.0 / (c.radius - 1.0) - 1.0 / c.radius) / (c.radius - 1.0) ** 2 * c.radius
        repel = (away / d[:, None] * mag[:, None]).sum(0) / max(norm, 1e-12)
        return attract + c.gain * repel

    def choose(self, obs: np.ndarray, goal: np.ndarray) -> int:
        """Index into ``candidates`` of the heading to take."""
        mask = self.hazards(obs)
        f = self.force(mask, goal)
        free = self._free_length(mask)
        score = self.candidates @ (f / (np.linalg.norm(f) or 1.0))
        ok = np.isinf(free)
        if ok.any():
            return int(np.argmax(np.where(ok, score, -np.inf)))
        best = free.max()  # everything blocked: the longest free ray, then the best aligned
        return int(np.argmax(np.where(free == best, score, -np.inf)))

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        goal = self.goal_vector(obs)
        if goal is None:
            return self.random_action()
        k = self.choose(obs, goal)
        if self.action_type == "discrete":
            return k
        a = self.candidates[k] / np.abs(self.candidates[k]).max() * self.config.speed
        return np.clip(a, self.action_low, self.action_high).astype(np.float32)
