"""Shared machinery of the symmetry augmentations ``sar`` (rotations) and ``d4`` (all 8).

``mode="store"``: each transition is stored with its transformed copies (the paper's SAR:
4 per step; d4: 8). ``mode="sample"``: each transition is stored once and every sampled
transition gets one symmetry drawn uniformly from the group (the identity included), so the
replay holds |G| times more distinct experience per byte, a minibatch mixes symmetries
instead of holding all copies of few transitions, and the buffer's 100,000 slots span |G|
times more environment steps. In expectation both train on the same distribution.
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
from harness.config import PluginConfig, configure, hp
from harness.errors import ConfigError

MODES = ("store", "sample")


@dataclass
class SymmetryConfig(PluginConfig):
    """The symmetry augmentations' parameter."""

    mode: str = hp("store", "store: each transition with its transformed copies; sample: "
                            "stored once, one random symmetry per sampled transition")

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ConfigError(f"mode must be 'store' or 'sample', got {self.mode!r}")


class SymmetryAugmentation(BaseAugmentation):
    """Base: a group of symmetries (``symmetries``, identity first), stored or sampled."""

    stage: ClassVar[int] = 10
    # rotations and reflections turn directions: not a rudder command (dynamics control)
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "controls": {"direction"}}
    symmetries: ClassVar[tuple[Symmetry, ...]] = ((False, 0),)
    Config: ClassVar[type] = SymmetryConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "augmentation", args, params)
        self.mode = self.config.mode
        self.geom: ActionGeometry | None = None

    def bind(self, env: Any) -> None:
        self.geom = ActionGeometry(env)

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        if self.mode == "sample":
            return list(episode)
        if self.geom is None:
            self.bind(env)
        assert self.geom is not None
        out: list[Transition] = []
        for t in episode:
            out.append(t)
            for sym in self.symmetries[1:]:
                out.append(transform_transition(t, sym, self.geom, self.name))
        return out

    def sample_transform(self) -> SampleTransform | None:
        if self.mode != "sample":
            return None
        syms = self.symmetries

        def transform(batch: SampleBatch, rng: np.random.Generator) -> SampleBatch:
            if self.geom is None:
                raise ConfigError(f"augmentation {self.name!r} was not bound to an environment "
                                  "(training.train binds it)")
            which = rng.integers(0, len(syms), size=len(batch.obs))
            obs, next_obs = batch.obs.copy(), batch.next_obs.copy()
            actions = batch.actions.copy()
            for g in range(1, len(syms)):
                idx = np.nonzero(which == g)[0]
                if idx.size == 0:
                    continue
                obs[idx] = transform_obs(batch.obs[idx], syms[g])
                next_obs[idx] = transform_obs(batch.next_obs[idx], syms[g])
                actions[idx] = self.geom.actions(batch.actions[idx], syms[g])
            return batch._replace(obs=obs, actions=actions, next_obs=next_obs)

        return transform
