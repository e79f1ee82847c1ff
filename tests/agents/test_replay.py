"""Replay buffer: ring semantics, dtypes, typed batches, seeded sampling, memory."""

from __future__ import annotations

import numpy as np
import pytest

from harness.agents.replay import DEFAULT_CAPACITY, ReplayBuffer
from harness.augment import SampleBatch, Transition
from harness.errors import ConfigError


def _t(i: int, shape=(1, 5, 5), action=None) -> Transition:
    obs = np.full(shape, i % 256, dtype=np.uint8)
    nxt = np.full(shape, (i + 1) % 256, dtype=np.uint8)
    return Transition(obs, i % 8 if action is None else action, float(i), nxt, i % 3 == 0)


def test_defaults_are_the_papers():
    assert DEFAULT_CAPACITY == 100_000


def test_ring_overwrites_oldest_and_keeps_pairs_aligned():
    buf = ReplayBuffer(10, (1, 5, 5), seed=0)
    for i in range(25):
        buf.add(*_t(i)[:5])
    assert len(buf) == 10 and buf.full and buf.added == 25
    # slots hold transitions 15..24, obs/next_obs/reward of the same transition together
    assert sorted(buf.rewards.tolist()) == [float(i) for i in range(15, 25)]
    for j in range(10):
        i = int(buf.rewards[j])
        assert buf.obs[j, 0, 0, 0] == i and buf.next_obs[j, 0, 0, 0] == i + 1
        assert buf.actions[j] == i % 8 and buf.terminated[j] == float(i % 3 == 0)


def test_extend_matches_add_and_wraps():
    a = ReplayBuffer(7, (1, 5, 5), seed=0)
    b = ReplayBuffer(7, (1, 5, 5), seed=0)
    ts = [_t(i) for i in range(17)]
    for t in ts:
        a.add(*t[:5])
    b.extend(ts[:5])
    b.extend(ts[5:12])
    b.extend(ts[12:])
    assert a.pos == b.pos and a.full == b.full and len(a) == len(b) == 7
    for name in ("obs", "next_obs", "actions", "rewards", "terminated"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = ReplayBuffer(4, (1, 5, 5))
    c.extend(ts)  # more than the capacity at once: the last 4 survive
    assert sorted(c.rewards.tolist()) == [13.0, 14.0, 15.0, 16.0] and c.added == 17


def test_dtypes_and_typed_batch():
    buf = ReplayBuffer(100, (1, 51, 51), seed=0)
    buf.extend([_t(i, (1, 51, 51)) for i in range(50)])
    b = buf.sample(32)
    assert isinstance(b, SampleBatch)
    assert b.obs.dtype == np.uint8 and b.obs.shape == (32, 1, 51, 51)
    assert b.next_obs.dtype == np.uint8 and b.actions.dtype == np.int64 and b.actions.shape == (32,)
    assert b.rewards.dtype == np.float32 and b.terminated.dtype == np.float32
    # each sampled row is one stored transition: obs value i, next i + 1, reward i
    np.testing.assert_array_equal(b.obs[:, 0, 0, 0].astype(int), b.rewards.astype(int) % 256)
    np.testing.assert_array_equal(b.next_obs[:, 0, 0, 0].astype(int), (b.rewards.astype(int) + 1) % 256)


def test_continuous_actions_stored_as_float_vectors():
    buf = ReplayBuffer(10, (1, 3, 3), action_shape=(2,))
    buf.extend([_t(i, (1, 3, 3), np.array([0.25 * i, -0.5], np.float32)) for i in range(4)])
    b = buf.sample(8)
    assert b.actions.dtype == np.float32 and b.actions.shape == (8, 2)
    np.testing.assert_allclose(b.actions[:, 0], b.rewards * 0.25)


def test_sampling_is_seeded():
    def batch(seed):
        buf = ReplayBuffer(100, (1, 5, 5), seed=seed)
        buf.extend([_t(i) for i in range(100)])
        return buf.sample(16).rewards

    np.testing.assert_array_equal(batch(3), batch(3))
    assert not np.array_equal(batch(3), batch(4))


def test_bad_use_is_refused():
    with pytest.raises(ConfigError, match="capacity"):
        ReplayBuffer(0, (1, 5, 5))
    with pytest.raises(ConfigError, match="empty"):
        ReplayBuffer(5, (1, 5, 5)).sample(2)


def test_full_size_buffer_memory_is_under_550_mb():
    buf = ReplayBuffer(DEFAULT_CAPACITY, (1, 51, 51))
    assert buf.nbytes <= 550 * 10**6
    assert buf.nbytes >= 2 * DEFAULT_CAPACITY * 51 * 51  # images really stored (uint8, twice)


def test_n_step_returns_within_streams():
    from harness.agents.replay import n_step_transitions

    def step(i, term=False, **info):
        return Transition(np.full((1, 2, 2), i, np.uint8), i % 4, float(i + 1),
                          np.full((1, 2, 2), i + 1, np.uint8), term, False, info)

    real = [step(i) for i in range(4)] + [step(4, term=True)]
    rot = [t._replace(info={"augmented": "sar", "symmetry": (False, 1)}) for t in real]
    her = [step(9, term=True, augmented="her")]
    mixed = [x for pair in zip(real, rot) for x in pair] + her
    out, disc = n_step_transitions(mixed, 3, 0.5)
    assert len(out) == len(mixed) == len(disc)
    first = out[0]  # real step 0: r0 + .5 r1 + .25 r2, next state after step 2
    assert first.reward == pytest.approx(1 + 0.5 * 2 + 0.25 * 3) and disc[0] == pytest.approx(0.125)
    assert first.next_obs[0, 0, 0] == 3 and not first.terminated
    assert out[1].reward == first.reward  # its rotated copy: same stream structure
    near_end = out[2 * 3]  # real step 3: r3 + .5 r4, stops at the terminal step 4
    assert near_end.reward == pytest.approx(4 + 0.5 * 5) and near_end.terminated
    assert disc[6] == pytest.approx(0.25)
    assert out[-1].reward == 10.0 and disc[-1] == 0.5  # HER: one step
    one, d1 = n_step_transitions(real, 1, 0.9)
    assert one == real and d1 == [0.9] * 5


def test_discounts_stored_and_sampled():
    plain = ReplayBuffer(10, (1, 5, 5), seed=0)
    plain.extend([_t(i) for i in range(6)])
    assert plain.sample(4).discounts is None
    with pytest.raises(ConfigError, match="discounts"):
        plain.extend([_t(0)], discounts=[0.5])
    buf = ReplayBuffer(10, (1, 5, 5), seed=0, discounts=True)
    buf.extend([_t(i) for i in range(6)], discounts=[0.5, 0.25] * 3)
    b = buf.sample(64)
    np.testing.assert_allclose(b.discounts, np.where(b.rewards % 2 == 0, 0.5, 0.25))
    with pytest.raises(ConfigError, match="discounts"):
        buf.extend([_t(0)])
