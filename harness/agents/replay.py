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
#: the largest replay capacity (``buffer_size``) an agent may ask for: 100 x the paper's;
#: 2 x 10 M x 2,601 B = 52 GB of views at full capacity (pages are committed as they fill)
MAX_CAPACITY = 10_000_000


class ReplayBuffer:
    """Ring buffer of ``(obs, action, reward, next_obs, terminated)``.

    ``action_shape == ()`` stores discrete actions as int64, otherwise float32 vectors.
    Sampling is uniform with replacement from a seeded ``numpy`` generator.
    """

    def __init__(self, capacity: int, obs_shape: Sequence[int], action_shape: Sequence[int] = (),
                 seed: int = 0, discounts: bool = False):
        if not 1 <= int(capacity) <= MAX_CAPACITY:
            raise ConfigError(f"replay capacity (buffer_size) must be in [1, {MAX_CAPACITY:,}] "
                              f"transitions, got {capacity:,}")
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
        #: per-transition bootstrap discounts (n-step returns), when asked for
        self.discounts = np.zeros(self.capacity, dtype=np.float32) if discounts else None
        self.pos = 0
        self.full = False
        self.added = 0  # transitions ever added
        self.rng = np.random.default_rng(seed)

    def __len__(self) -> int:
        return self.capacity if self.full else self.pos

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays at full capacity."""
        arrays = [self.obs, self.next_obs, self.actions, self.rewards, self.terminated]
        if self.discounts is not None:
            arrays.append(self.discounts)
        return sum(a.nbytes for a in arrays)

    def add(self, obs: np.ndarray, action: Any, reward: float, next_obs: np.ndarray,
            terminated: bool, discount: float | None = None) -> None:
        i = self.pos
        if (discount is None) != (self.discounts is None):
            raise ConfigError("add(): pass a discount exactly when the buffer stores discounts")
        if self.discounts is not None:
            self.discounts[i] = discount
        self.obs[i] = obs
        self.next_obs[i] = next_obs
        self.actions[i] = action
        self.rewards[i] = reward
        self.terminated[i] = float(terminated)
        self.pos = (i + 1) % self.capacity
        self.full = self.full or self.pos == 0
        self.added += 1

    def extend(self, transitions: Sequence[Transition],
               discounts: Sequence[float] | None = None) -> None:
        """Add many transitions (vectorised copies into the ring).

        ``discounts``: the bootstrap discount of each (``gamma ** k`` for k-step returns),
        required exactly when the buffer was built with ``discounts=True``.
        """
        n = len(transitions)
        if n == 0:
            return
        if (discounts is None) != (self.discounts is None):
            raise ConfigError("extend(): pass discounts exactly when the buffer stores discounts")
        if discounts is not None and len(discounts) != n:
            raise ConfigError("extend(): one discount per transition expected")
        if n > self.capacity:
            transitions = transitions[-self.capacity:]
            discounts = None if discounts is None else discounts[-self.capacity:]
            self.added += n - self.capacity
            n = self.capacity
        idx = (self.pos + np.arange(n)) % self.capacity
        self.obs[idx] = np.stack([t.obs for t in transitions])
        self.next_obs[idx] = np.stack([t.next_obs for t in transitions])
        self.actions[idx] = np.asarray([t.action for t in transitions],
                                       dtype=self.actions.dtype).reshape(n, *self.action_shape)
        self.rewards[idx] = [t.reward for t in transitions]
        self.terminated[idx] = [float(t.terminated) for t in transitions]
        if self.discounts is not None:
            self.discounts[idx] = discounts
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
                           self.next_obs[idx], self.terminated[idx],
                           None if self.discounts is None else self.discounts[idx])

    def state_dict(self) -> dict[str, Any]:
        """Counters only (the contents are not checkpointed: 520 MB at full size)."""
        return {"pos": self.pos, "full": self.full, "added": self.added}


def n_step_transitions(transitions: Sequence[Transition], n: int,
                       gamma: float) -> tuple[list[Transition], list[float]]:
    """n-step returns within each stream of one episode's (augmented) transitions.

    A *stream* is the sequence of transitions with the same provenance
    (``info["augmented"]`` and ``info["symmetry"]``): the real steps, or their copies under
    one symmetry, in order. Relabelled transitions (HER, provenance containing ``"her"``)
    are not sequences and stay 1-step. Each output transition ``t`` carries the reward
    ``sum_j gamma^j r_{t+j}`` over up to ``n`` steps (stopping at a terminal step), the state
    after the last of them, and the bootstrap discount ``gamma^k`` (k steps taken).
    """
    if n <= 1:
        return list(transitions), [gamma] * len(transitions)
    streams: dict[Any, list[int]] = {}
    for i, t in enumerate(transitions):
        tag = t.info.get("augmented") if t.info else None
        key: Any = ("single", i) if tag and "her" in str(tag) else (tag, t.info.get("symmetry")
                                                                      if t.info else None)
        streams.setdefault(key, []).append(i)
    out: list[Transition | None] = [None] * len(transitions)
    disc = [gamma] * len(transitions)
    for idx in streams.values():
        seq = [transitions[i] for i in idx]
        for j, i in enumerate(idx):
            ret, g, k = 0.0, 1.0, 0
            last = seq[j]
            for step in seq[j:j + n]:
                ret += g * step.reward
                g *= gamma
                k += 1
                last = step
                if step.terminated:
                    break
            t = seq[j]
            out[i] = t._replace(reward=ret, next_obs=last.next_obs, terminated=last.terminated)
            disc[i] = gamma ** k
    return [t for t in out if t is not None], disc
