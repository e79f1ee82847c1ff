"""A fixed-capacity ring replay buffer with uint8 images and typed sample batches.

Observations are stored as uint8 twice (``obs`` and ``next_obs``) rather than once with
"next index" tricks: augmentations store rotated copies and HER relabels, whose next state
is not the next stored state. 100,000 transitions of one 51 x 51 channel take
2 x 100,000 x 2,601 B = 520 MB (+ 1.3 MB of actions, rewards and flags). The arrays are
allocated with ``np.zeros`` so the operating system commits pages only as they are filled.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from harness.augment import SampleBatch, Transition
from harness.errors import ConfigError

#: the paper's replay capacity
DEFAULT_CAPACITY = 100_000


class ReplayBuffer:
    """Ring buffer of ``(obs, action, reward, next_obs, terminated)``.

    ``action_shape == ()`` stores discrete actions as int64, otherwise float32 vectors.
    Sampling is uniform with replacement from a seeded ``numpy`` generator.
    """

    def __init__(self, capacity: int, obs_shape: Sequence[int], action_shape: Sequence[int] = (),
                 seed: int = 0):
        if int(capacity) < 1:
            raise ConfigError(f"replay capacity must be >= 1, got {capacity}")
        self.capacity = int(capacity)
        self.obs_shape = tuple(int(s) for s in obs_shape)
        self.action_shape = tuple(int(s) for s in action_shape)
        self.discrete = self.action_shape == ()
        self.obs = np.zeros((self.capacity, *self.obs_shape), dtype=np.uint8)
        self.next_obs = np.zeros((self.capacity, *self.obs_shape), dtype=np.uint8)
        self.actions = np.zeros((self.capacity, *self.action_shape),
                                dtype=np.int64 if self.discrete else np.float32)
        self.rewards = np.zeros(self.capacity, dtype=np.float32)
        self.terminated = np.zeros(self.capacity, dtype=np.float32)
        self.pos = 0
        self.full = False
        self.added = 0  # transitions ever added
        self.rng = np.random.default_rng(seed)

    def __len__(self) -> int:
        return self.capacity if self.full else self.pos

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays at full capacity."""
        return sum(a.nbytes for a in (self.obs, self.next_obs, self.actions, self.rewards,
                                      self.terminated))

    def add(self, obs: np.ndarray, action: Any, reward: float, next_obs: np.ndarray,
            terminated: bool) -> None:
        i = self.pos
        self.obs[i] = obs
        self.next_obs[i] = next_obs
        self.actions[i] = action
        self.rewards[i] = reward
        self.terminated[i] = float(terminated)
        self.pos = (i + 1) % self.capacity
        self.full = self.full or self.pos == 0
        self.added += 1

    def extend(self, transitions: Sequence[Transition]) -> None:
        """Add many transitions (vectorised copies into the ring)."""
        n = len(transitions)
        if n == 0:
            return
        if n > self.capacity:
            transitions = transitions[-self.capacity:]
            self.added += n - self.capacity
            n = self.capacity
        idx = (self.pos + np.arange(n)) % self.capacity
        self.obs[idx] = np.stack([t.obs for t in transitions])
        self.next_obs[idx] = np.stack([t.next_obs for t in transitions])
        self.actions[idx] = np.asarray([t.action for t in transitions],
                                       dtype=self.actions.dtype).reshape(n, *self.action_shape)
        self.rewards[idx] = [t.reward for t in transitions]
        self.terminated[idx] = [float(t.terminated) for t in transitions]
        self.full = self.full or self.pos + n >= self.capacity
        self.pos = int((self.pos + n) % self.capacity)
        self.added += n

    def sample(self, batch_size: int) -> SampleBatch:
        """``batch_size`` transitions drawn uniformly (with replacement)."""
        size = len(self)
        if size == 0:
            raise ConfigError("cannot sample from an empty replay buffer")
        idx = self.rng.integers(0, size, size=batch_size)
        return SampleBatch(self.obs[idx], self.actions[idx], self.rewards[idx],
                           self.next_obs[idx], self.terminated[idx])

    def state_dict(self) -> dict[str, Any]:
        """Counters only (the contents are not checkpointed: 520 MB at full size)."""
        return {"pos": self.pos, "full": self.full, "added": self.added}
