"""``mirror``: reflections of whole transitions, east-west and/or north-south.

A mirrored copy flips state and next state (``np.fliplr`` / ``np.flipud`` of the view, row
0 north) and maps the action to the mirrored move (discrete: the move whose direction is
reflected; continuous: ``v_east`` or ``v_north`` negated). Reward and termination stay: the
reward depends only on distances. Built from the public helpers of :mod:`harness.augment`
(``ActionGeometry``, ``transform_transition``): a reflection is the symmetry ``(flip=True,
quarter_turns=0)`` (east-west) or ``(True, 2)`` (north-south).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from harness.augment import (
    ActionGeometry,
    BaseAugmentation,
    SampleBatch,
    SampleTransform,
    Symmetry,
    Transition,
    transform_obs,
    transform_transition,
)
from harness.config import PluginConfig, check_choice, configure, hp
from harness.errors import ConfigError

AXES: dict[str, tuple[Symmetry, ...]] = {
    "east-west": ((True, 0),),
    "north-south": ((True, 2),),
    "both": ((True, 0), (True, 2)),
}
MODES = ("store", "sample")


@dataclass
class MirrorConfig(PluginConfig):
    """``mirror``'s parameters (``harness list --params mirror`` shows them)."""

    axes: str = hp("both", "which reflections: east-west, north-south or both")
    mode: str = hp("store", "store: the mirrored copies are stored; sample: one drawn per "
                            "sampled transition")

    def __post_init__(self) -> None:
        check_choice(None, "axes", self.axes, tuple(AXES))
        check_choice(None, "mode", self.mode, MODES)


class Mirror(BaseAugmentation):
    """Mirror transitions east-west and/or north-south (state, next state and action)."""

    name: ClassVar[str] = "mirror"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"}}
    stage: ClassVar[int] = 10
    Config: ClassVar[type] = MirrorConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        c = self.config = configure(self, "augmentation", args, params)
        self.axes, self.mode = c.axes, c.mode
        self.symmetries = AXES[c.axes]
        self.geom: ActionGeometry | None = None

    def bind(self, env: Any) -> None:
        self.geom = ActionGeometry(env)

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        if self.mode == "sample":
            return list(episode)
        if self.geom is None:
            self.bind(env)
        out: list[Transition] = []
        for t in episode:
            out.append(t)
            out.extend(transform_transition(t, s, self.geom, self.name) for s in self.symmetries)
        return out

    def sample_transform(self) -> SampleTransform | None:
        if self.mode != "sample":
            return None
        syms: tuple[Symmetry, ...] = ((False, 0), *self.symmetries)

        def transform(batch: SampleBatch, rng: np.random.Generator) -> SampleBatch:
            if self.geom is None:
                raise ConfigError("augmentation 'mirror' was not bound to an environment")
            which = rng.integers(0, len(syms), size=len(batch.obs))
            obs, next_obs, actions = batch.obs.copy(), batch.next_obs.copy(), batch.actions.copy()
            for g in range(1, len(syms)):
                idx = np.flatnonzero(which == g)
                if idx.size:
                    obs[idx] = transform_obs(batch.obs[idx], syms[g])
                    next_obs[idx] = transform_obs(batch.next_obs[idx], syms[g])
                    actions[idx] = self.geom.actions(batch.actions[idx], syms[g])
            return SampleBatch(obs, actions, batch.rewards, next_obs, batch.terminated)

        return transform
