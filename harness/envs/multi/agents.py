"""What one agent of ``harness/MultiVesselNav-v0`` sees: its single-agent interface and its infos.

:class:`AgentEnv` is one controlled vessel behind the single-agent interface that agents and
augmentations use (spaces, action geometry, goal relabelling with the other vessels where
they were); :class:`Vessel` is a controlled vessel's plan and counters; :func:`numeric_info` turns an info dict into the all-numbers form of
``infos="numeric"``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.envs.multi.moves import OUTCOMES
from harness.envs.nav.plans import Plan
from harness.envs.views import GOAL

__all__ = ["AgentEnv", "Vessel", "INFO_FORMATS", "ROLES", "numeric_info"]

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


@dataclass(eq=False)
class Vessel:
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


class AgentEnv:
    """One controlled vessel of a :class:`~harness.envs.multi.env.MultiVesselNavEnv` behind the single-agent
    interface that agents (:func:`harness.agents.make_agent`) and augmentations use.

    ``local_view(position, goal)`` and ``evaluate_transition(prev, position, goal)`` use
    the other vessels *where they were when this vessel was at* ``position`` (looked up in
    its track of the current episode; the latest step otherwise), the vessel's own
    destination and the episode's static obstacles. Call them before the next ``reset()``.
    """

    def __init__(self, env: Any, agent: str):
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

    def _vessel(self) -> Any:
        v = self.env.controlled_vessel(self.index)
        if v is None:
            raise RuntimeError(f"agent {self.agent!r} has no plan yet; call env.reset() first")
        return v

    def _record(self, position: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self._vessel()
        return self.env.movers_when(self.index, position)

    def evaluate_transition(self, prev_position: Any, position: Any, goal: Any
                            ) -> tuple[float, bool, str]:
        """``(reward, terminated, outcome)`` of the move had the goal been ``goal`` (the
        step limit is not applied; ``terminated`` follows the episode mode)."""
        env = self.env
        prev = (float(prev_position[0]), float(prev_position[1]))
        pos = (float(position[0]), float(position[1]))
        _, q0, q1 = self._record(pos)
        v = self._vessel()
        reward, code, _ = env.move_checker.evaluate(
            np.array([prev]), np.array([pos]), np.array([[float(goal[0]), float(goal[1])]]),
            np.array([v.plan.destination]), q0, q1, np.array([-1]))
        outcome = OUTCOMES[int(code[0])]
        terminated = outcome != "normal" and not (outcome == "arrive_target"
                                                  and env.episode_mode == "plan")
        return float(reward[0]), terminated, outcome

    def local_view(self, position: Any, goal: Any) -> np.ndarray:
        """The observation at ``position`` with goal ``goal`` (other vessels as they were)."""
        pos = (float(position[0]), float(position[1]))
        _, _, q1 = self._record(pos)
        return self.env.rasters.view_at(pos, goal, q1)

    def goal_in_view(self, position: Any, goal: Any) -> bool:
        return self.env.core.goal_in_view(position, goal)
