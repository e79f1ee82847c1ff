"""The agent protocol and the environment description agents are built from.

:class:`Agent` is what the training loop and the suite runner rely on (see
:mod:`harness.agents` for the construction convention); :class:`EnvSpec` is what an agent
may know about its environment beyond the spaces (action geometry, pixel values).
Import these from :mod:`harness.agents`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from harness.augment import SampleTransform, Transition
from harness.errors import ConfigError

#: pixel value of the intermediate goal in the observation when the env does not say
DEFAULT_GOAL_VALUE = 255
#: pixel value of land / walls (what lies outside the field) when the env does not say
DEFAULT_PAD_VALUE = 128


@runtime_checkable
class Agent(Protocol):
    """The protocol the training loop and the suite runner rely on (see the module docstring)."""

    name: ClassVar[str]
    capabilities: ClassVar[dict[str, Any]]
    sample_transform: SampleTransform | None

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        """The action for ``obs`` (an int, or a float32 array in [-1, 1] for continuous)."""

    def begin_episode(self) -> None:
        """Called by the training loop at every ``env.reset()``."""

    def observe(self, transitions: Sequence[Transition]) -> None:
        """Store transitions (the augmentation's output for one finished episode)."""

    def update(self) -> dict[str, float]:
        """One learning step; returns metrics (``{}`` when it did nothing)."""

    def set_progress(self, fraction: float) -> None:
        """Fraction in [0, 1] of the whole training run done (plans), for schedules."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to restore the agent: tensors and plain values only.

        A snapshot: later training must not change it (the runner keeps the best batch's
        ``state_dict()`` in memory and restores it after the last batch)."""

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore from :meth:`state_dict`; a mismatch raises :class:`CheckpointError`."""

    def save(self, path: str | Path) -> None: ...

    def load(self, path: str | Path) -> None: ...


# -- environment description --------------------------------------------------------------

@dataclass(frozen=True)
class EnvSpec:
    """What an agent may know about the environment beyond its spaces.

    ``action_directions``: (n_actions, 2) (east, north) per discrete action, ``None`` for
    continuous. ``goal_value``/``goal_channel``: the goal's pixel value and channel in the
    observation. ``agent_value``: the agent's pixel value when the view is not centred on
    the agent (GridWorld), else ``None`` (the agent is the centre pixel). ``pad_value``: the
    value of land / walls, used to pad re-centred views.

    :meth:`from_env` reads attributes ``goal_value``, ``goal_channel``, ``agent_value`` and
    ``wall_value`` of ``env.unwrapped`` when present, else the module constants
    ``GOAL``/``TARGET``, ``AGENT`` and ``WALL``/``LAND`` of the environment's module, else
    the defaults (255, channel 0 or 2 for a ``view_channels="layers"`` view, agent at the
    centre, 128).
    """

    action_type: str
    action_directions: np.ndarray | None = None
    goal_value: int = DEFAULT_GOAL_VALUE
    agent_value: int | None = None
    goal_channel: int = 0
    pad_value: int = DEFAULT_PAD_VALUE

    @classmethod
    def from_env(cls, env: Any) -> EnvSpec:
        import sys

        u = getattr(env, "unwrapped", env)
        mod = sys.modules.get(type(u).__module__)
        action_type = getattr(u, "action_type", None) or action_type_of(env.action_space)
        dirs = getattr(u, "action_directions", None)
        goal = _first(getattr(u, "goal_value", None), getattr(mod, "GOAL", None),
                      getattr(mod, "TARGET", None), DEFAULT_GOAL_VALUE)
        agent = _first(getattr(u, "agent_value", None), getattr(mod, "AGENT", None))
        pad = _first(getattr(u, "wall_value", None), getattr(mod, "WALL", None),
                     getattr(mod, "LAND", None), DEFAULT_PAD_VALUE)
        channel = _first(getattr(u, "goal_channel", None),
                         2 if getattr(u, "view_channels", "single") == "layers" else 0)
        return cls(action_type=action_type,
                   action_directions=None if dirs is None else np.asarray(dirs, dtype=float),
                   goal_value=int(goal), agent_value=_opt_int(agent), goal_channel=int(channel),
                   pad_value=int(pad))


def _first(*values: Any) -> Any:
    return next((v for v in values if isinstance(v, (int, np.integer)) and not isinstance(v, bool)),
                None)


def _opt_int(v: Any) -> int | None:
    return None if v is None else int(v)


def action_type_of(action_space: Any) -> str:
    """``"discrete"`` for a Discrete space, ``"continuous"`` for a Box."""
    from gymnasium import spaces

    if isinstance(action_space, spaces.Discrete):
        return "discrete"
    if isinstance(action_space, spaces.Box):
        return "continuous"
    raise ConfigError(f"unsupported action space {action_space}; agents take Discrete or Box")
