"""``random`` — uniformly random actions: the floor every leaderboard needs."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from harness.agents import BaseAgent


class RandomAgent(BaseAgent):
    """Uniformly random actions (discrete or continuous); learns nothing."""

    name: ClassVar[str] = "random"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "learns": False}

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        return self.random_action()
