"""The off-policy base class (:class:`harness.agents.OffPolicyAgent`) that dqn and td3 (so
ddpg and residual-td3) share: what it builds, samples and checkpoints; checkpoints written
before it existed still load; and the same seeds give, bit for bit, the runs recorded
before it existed (``tests/agents/off_policy_cases.py``)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from off_policy_cases import (
    CASES,
    DATA,
    EQUIVALENCE,
    as_recorded,
    digest,
    greedy_actions,
    machine,
    tiny_agent,
    train_tiny,
)

import harness  # noqa: F401
from harness.agents.base import CHECKPOINT_VERSION, BaseAgent, load_checkpoint
from harness.agents.off_policy import OffPolicyAgent, ReplayBufferSamples
from harness.augment import SampleBatch
from harness_plugins.agents.ddpg import DDPG
from harness_plugins.agents.dqn import DQN
from harness_plugins.agents.residual_td3 import ResidualTD3
from harness_plugins.agents.td3 import TD3

RECORDED = json.loads(EQUIVALENCE.read_text())


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """One torch thread (conftest.one_torch_thread), as the fingerprints were recorded."""


# -- the shared base -------------------------------------------------------------------------

@pytest.mark.parametrize("cls", [DQN, TD3, DDPG, ResidualTD3])
def test_the_learners_are_off_policy_agents_and_hold_only_their_algorithm(cls):
    assert issubclass(cls, OffPolicyAgent) and issubclass(cls, BaseAgent)
    held_by_the_base = ("sample", "gradient_step", "update_targets", "update", "act", "inference")
    assert not set(held_by_the_base) & set(vars(cls))
    assert not {"__init__", "_state", "_load_state"} & set(vars(DQN))
    for own in ("_networks", "_optimizers", "_act", "_act_batch", "_update"):
        assert own in vars(DQN) and own in vars(TD3)


def test_importing_harness_agents_does_not_import_torch():
    code = ("import sys, harness.agents as a; assert 'torch' not in sys.modules; "
            "assert a.OffPolicyAgent.__name__ == 'OffPolicyAgent'; assert 'torch' in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)
    assert "OffPolicyAgent" in __import__("harness.agents").agents.__all__


@pytest.mark.parametrize("name", ["dqn", "td3"])
def test_networks_targets_optimisers_and_replay_are_built_by_the_base(name):
    agent = tiny_agent(name)
    expected = ("q",) if name == "dqn" else ("actor", "critics")
    assert agent.network_names == expected
    assert agent.optimizer_names == (("optimizer",) if name == "dqn" else ("actor_opt", "critic_opt"))
    for net in expected:
        online, target = getattr(agent, net), getattr(agent, f"{net}_target")
        assert target is not online
        for p, q in zip(online.parameters(), target.parameters(), strict=True):
            assert torch.equal(p, q) and p.requires_grad and not q.requires_grad
    assert agent.replay.action_shape == (() if name == "dqn" else (2,))
    assert agent.replay.rng.bit_generator.state == np.random.default_rng(1).bit_generator.state
    assert agent.updates == 0 and agent.device.type == "cpu"


def test_residual_actor_and_its_target_start_at_zero():
    from gymnasium import spaces

    from harness.agents.spec import EnvSpec
    from harness.registry import get_registry

    agent = get_registry().create(
        "agent", "residual-td3", observation_space=spaces.Box(0, 255, (1, 4, 4), np.uint8),
        action_space=spaces.Box(-1.0, 1.0, (2,), np.float32), seed=0,
        env_spec=EnvSpec("continuous"), net="small")
    for actor in (agent.actor, agent.actor_target):
        assert not actor.head[-1].weight.any() and not actor.head[-1].bias.any()


def test_sample_waits_for_learning_starts_then_gives_typed_device_batches():
    agent = tiny_agent("dqn")
    assert agent.sample() is None and agent.update() == {}
    seen: list[int] = []

    def transform(batch: SampleBatch, rng: np.random.Generator) -> SampleBatch:
        seen.append(len(batch.obs))
        return batch._replace(rewards=batch.rewards + 1.0)

    train_tiny(agent, updates=0)
    agent.sample_transform = transform
    b = agent.sample()
    assert isinstance(b, ReplayBufferSamples) and seen == [8]
    assert b.observations.dtype == torch.uint8 and b.actions.dtype == torch.int64
    assert b.discounts is None and set(b.not_done.tolist()) <= {0.0, 1.0}
    assert b.rewards.dtype == torch.float32 and b.observations.device == agent.device


def test_n_step_dqn_samples_discounts():
    from gymnasium import spaces

    from harness.agents.spec import EnvSpec
    from harness.registry import get_registry

    agent = get_registry().create(
        "agent", "dqn", observation_space=spaces.Box(0, 255, (1, 4, 4), np.uint8),
        action_space=spaces.Discrete(4), seed=0, env_spec=EnvSpec("discrete"), net="small",
        n_step=3, learning_starts=8, batch_size=8)
    train_tiny(agent, updates=2)
    assert agent.replay.discounts is not None and agent.sample().discounts is not None
    assert agent.updates == 1  # update_ratio 0.5 (the grid row)


# -- checkpoints written before the base class -----------------------------------------------

@pytest.mark.parametrize("name", ["dqn", "td3"])
def test_a_checkpoint_written_before_loads_and_acts_the_same(name):
    path = DATA / f"{name}.pt"
    raw = torch.load(path, map_location="cpu", weights_only=True)
    assert raw["version"] == CHECKPOINT_VERSION and raw["agent"] == name
    # the format is the same: an agent trained alike today has exactly the old one's keys
    recorded = RECORDED["tiny"][name]["state"]
    keys = sorted(recorded)
    today = as_recorded(digest(train_tiny(tiny_agent(name)).state_dict()), recorded)
    assert sorted(today) == keys
    if machine() == RECORDED["machine"]:  # and, where floats are bit-exact, the same values
        assert today == RECORDED["tiny"][name]["state"]
    assert sorted(digest(load_checkpoint(path))) == keys
    fresh = tiny_agent(name)
    fresh.load(path)
    assert as_recorded(digest(fresh.state_dict()), recorded) == recorded  # every tensor, bit for bit
    actions = greedy_actions(fresh)
    np.testing.assert_allclose(np.asarray(actions, dtype=float),
                               np.asarray(RECORDED["tiny"][name]["greedy_actions"], dtype=float),
                               rtol=0, atol=1e-5)
    train_tiny(fresh, updates=2)  # and it trains on from there
    assert fresh.updates > int(RECORDED["tiny"][name]["state"]["/state/updates"])


# -- the same seeds, the same runs --------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_same_seeds_give_the_recorded_run_bit_for_bit(case):
    """dqn / td3 / ddpg / residual-td3 through train, train_vectorised and train_multi:
    every tensor of ``state_dict()``, the training counts and the evaluation's RATD as
    recorded before the off-policy base class (bit-exact floats hold on the CPU and torch
    build they were recorded with)."""
    if machine() != RECORDED["machine"]:
        pytest.skip(f"fingerprints recorded on another CPU / torch build: {RECORDED['machine']}")
    got, want = CASES[case](), RECORDED["cases"][case]
    state = as_recorded(got["state"], want["state"])
    differ = sorted(k for k in set(state) | set(want["state"]) if state.get(k) != want["state"].get(k))
    assert not differ, f"{len(differ)} entries differ, first {differ[:5]}"
    assert (got["train"], got["ratd"], got["plan_results"]) == \
        (want["train"], want["ratd"], want["plan_results"])
