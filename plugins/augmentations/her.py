"""``her`` — Hindsight Experience Replay (Andrychowicz et al. 2017), "future" strategy.

For each real transition, up to ``k`` goals are drawn (without replacement) from the
positions the agent reached at that step or later in the same episode; a goal outside the
local view of the transition's start position is skipped (``env.goal_in_view``). Positions
where the agent hit land or an obstacle are not used as goals. For each goal the
environment redraws state and next state with that goal (``env.local_view``) and recomputes
reward and termination (``env.evaluate_transition``). The originals are kept, so up to
``1 + k`` transitions are stored per step. Runs before symmetry augmentations (stage 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.augment import BaseAugmentation, Transition
from harness.config import PluginConfig, configure, hp
from harness.errors import ConfigError

#: outcomes whose position makes no sense as a goal
COLLISIONS = frozenset({"hit_land", "hit_obstacle"})


@dataclass
class HERConfig(PluginConfig):
    """``her``'s parameters."""

    k: int = hp(4, "goals relabelled per real transition (>= 1): up to 1 + k stored per step")
    seed: int | None = hp(0, "seed of the goal draws")

    def __post_init__(self) -> None:
        k = self.k
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ConfigError(f"k must be a positive integer, got {k!r}")


class HER(BaseAugmentation):
    """Hindsight Experience Replay, 'future' strategy with k relabelled goals per step."""

    name: ClassVar[str] = "her"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"}}
    stage: ClassVar[int] = 0
    Config: ClassVar[type] = HERConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "augmentation", args, params)
        self.k = self.config.k
        self.rng = np.random.default_rng(self.config.seed)

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        u = env.unwrapped
        for attr in ("local_view", "evaluate_transition", "goal_in_view"):
            if not hasattr(u, attr):
                raise ConfigError(f"augmentation 'her' needs env.unwrapped.{attr}(); "
                                  f"{type(u).__name__} does not provide it")
        out = list(episode)
        real = [i for i, t in enumerate(episode) if not t.info.get("augmented")]
        usable = [i for i in real if str(episode[i].info.get("outcome")) not in COLLISIONS]
        for i in real:
            t = episode[i]
            future = [j for j in usable if j >= i]
            if not future:
                continue
            picks = self.rng.choice(future, size=min(self.k, len(future)), replace=False)
            prev, pos = t.info["prev_position"], t.info["position"]
            for j in sorted(int(p) for p in picks):
                goal = episode[j].info["position"]
                if not u.goal_in_view(prev, goal):
                    continue
                reward, terminated, outcome = u.evaluate_transition(prev, pos, goal)
                info = dict(t.info)
                info.update(goal=goal, outcome=outcome, augmented="her")
                out.append(Transition(u.local_view(prev, goal), t.action, float(reward),
                                      u.local_view(pos, goal), bool(terminated), False, info))
        return out
