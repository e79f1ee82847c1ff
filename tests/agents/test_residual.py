"""Residual policy (``TD3Config.prior``, the ``residual-td3`` agent): the prior is greedy's
(or avoid's) action, greedy's commutes with SAR's symmetries, and the untrained agent sails
as its prior."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from gymnasium import spaces

import harness  # noqa: F401
from harness.agents.spec import EnvSpec
from harness.augment import Transition, transform_obs, vector_matrix
from harness.errors import ConfigError
from harness.registry import get_registry
from harness_plugins.agents.td3 import greedy_prior

OBS = spaces.Box(0, 255, (1, 51, 51), np.uint8)
CONTINUOUS = spaces.Box(-1.0, 1.0, (2,), np.float32)
GOAL = 255


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """One torch thread (conftest.one_torch_thread)."""


def build(name: str, spec: EnvSpec | None = None, **hp):
    return get_registry().create("agent", name, observation_space=OBS, action_space=CONTINUOUS,
                                 seed=0, env_spec=spec or EnvSpec("continuous"), **hp)


def views(n: int, seed: int = 0) -> np.ndarray:
    """Random land / water views, each with a goal blob somewhere (the last one has none)."""
    rng = np.random.default_rng(seed)
    out = np.where(rng.random((n, 1, 51, 51)) < 0.2, 128, 0).astype(np.uint8)
    for i in range(n - 1):
        r, c = rng.integers(0, 49, 2)
        out[i, 0, r:r + rng.integers(1, 3), c:c + rng.integers(1, 3)] = GOAL
    return out


def test_prior_is_greedys_action():
    greedy = build("greedy")
    obs = views(40)
    prior = greedy_prior(torch.from_numpy(obs), 0, GOAL).numpy()
    for o, p in zip(obs[:-1], prior[:-1], strict=True):
        np.testing.assert_allclose(p, greedy.act(o), atol=1e-5)
    assert np.all(prior[-1] == 0)  # no goal in view: no prior


@pytest.mark.parametrize("sym", [(flip, k) for flip in (False, True) for k in range(4)])
def test_prior_commutes_with_the_symmetries_of_sar(sym):
    obs = views(20, seed=1)
    prior = greedy_prior(torch.from_numpy(obs), 0, GOAL).numpy()
    turned = greedy_prior(torch.from_numpy(transform_obs(obs, sym)), 0, GOAL).numpy()
    np.testing.assert_allclose(turned, prior @ vector_matrix(sym).T, atol=1e-5)


@pytest.mark.parametrize("sym", [(flip, k) for flip in (False, True) for k in range(4)])
def test_avoids_prior_commutes_with_the_symmetries_of_sar(sym):
    agent = build("td3", prior="avoid")
    obs = views(20, seed=6)
    prior = agent._avoid_prior(torch.from_numpy(obs)).numpy()
    turned = agent._avoid_prior(torch.from_numpy(transform_obs(obs, sym))).numpy()
    np.testing.assert_allclose(turned, prior @ vector_matrix(sym).T, atol=1e-5)


def test_untrained_residual_agent_is_greedy_and_then_learns():
    agent, greedy = build("residual-td3", batch_size=8, learning_starts=8, net="small"), build("greedy")
    assert agent.config.prior == "greedy"
    obs = views(12, seed=2)
    for o in obs[:-1]:
        np.testing.assert_allclose(agent.act(o), greedy.act(o), atol=1e-6)
    np.testing.assert_allclose(agent.act(obs[-1]), 0.0, atol=1e-6)
    rng = np.random.default_rng(3)
    agent.observe([Transition(obs[i % 11], rng.uniform(-1, 1, 2).astype(np.float32), 1.0,
                              obs[(i + 1) % 11], False) for i in range(40)])
    for _ in range(20):
        agent.update()
    moved = [np.abs(agent.act(o) - greedy.act(o)).max() for o in obs[:-1]]
    assert max(moved) > 1e-4  # the residual learns (gradient flows through the clipped sum)


def test_untrained_residual_over_avoid_is_avoid_and_then_learns():
    """prior='avoid': before learning the agent sails as the classical avoider (the views have
    land in them, so avoid leaves greedy's line), and the residual learns through its prior."""
    agent = build("residual-td3", prior="avoid", batch_size=8, learning_starts=8, net="small")
    avoid, greedy = build("avoid"), build("greedy")
    obs = views(16, seed=4)
    for o in obs[:-1]:
        np.testing.assert_allclose(agent.act(o), avoid.act(o), atol=1e-6)
    np.testing.assert_allclose(agent.act(obs[-1]), 0.0, atol=1e-6)  # no goal: no prior
    assert any(np.abs(avoid.act(o) - greedy.act(o)).max() > 0.1 for o in obs[:-1])
    rng = np.random.default_rng(5)
    agent.observe([Transition(obs[i % 15], rng.uniform(-1, 1, 2).astype(np.float32), 1.0,
                              obs[(i + 1) % 15], False) for i in range(40)])
    for _ in range(20):
        agent.update()
    assert max(np.abs(agent.act(o) - avoid.act(o)).max() for o in obs[:-1]) > 1e-4


def test_avoids_prior_is_remembered_per_view_and_bounded(monkeypatch):
    """The memo of avoid's action per view gives exactly what computing it gives, for repeated
    and changed views alike, and holds at most AVOID_MEMO_SIZE views (oldest out first)."""
    from harness_plugins.agents import td3

    agent, avoid = build("td3", prior="avoid"), build("avoid")
    obs = views(12, seed=7)
    batch = obs[[0, 1, 0, 2, 11, 1, 11]]  # repeats and the view without a goal
    want = np.stack([avoid.act(o) if i not in (4, 6) else np.zeros(2) for i, o in enumerate(batch)])
    for _ in range(2):  # computed, then looked up
        np.testing.assert_array_equal(agent._avoid_prior(torch.from_numpy(batch)).numpy(), want)
    assert len(agent._avoid_memo) == 4
    changed = batch.copy()
    changed[0, 0, 25, 25] = 128  # one pixel of land more: another view, computed afresh
    np.testing.assert_array_equal(agent._avoid_prior(torch.from_numpy(changed[:1])).numpy()[0],
                                  avoid.act(changed[0]))
    assert len(agent._avoid_memo) == 5
    monkeypatch.setattr(td3, "AVOID_MEMO_SIZE", 5)
    agent._avoid_prior(torch.from_numpy(obs))
    assert len(agent._avoid_memo) == 5


def test_critic_burn_in_keeps_the_actor_and_its_prior_until_it_ends():
    """critic_burn_in=N: the first N updates train the critics only, so the residual agent
    still sails as its prior; after them the actor learns."""
    agent = build("residual-td3", prior="avoid", batch_size=8, learning_starts=8, net="small",
                  critic_burn_in=10, update_ratio=1.0)
    avoid = build("avoid")
    obs = views(16, seed=4)
    rng = np.random.default_rng(5)
    agent.observe([Transition(obs[i % 15], rng.uniform(-1, 1, 2).astype(np.float32), 1.0,
                              obs[(i + 1) % 15], False) for i in range(40)])
    critic = [p.detach().clone() for p in agent.critics[0].parameters()]
    for _ in range(10):
        agent.update()
    assert agent.updates == 10
    assert any(not torch.equal(a, b) for a, b in zip(critic, agent.critics[0].parameters()))
    for o in obs[:-1]:
        np.testing.assert_allclose(agent.act(o), avoid.act(o), atol=1e-6)
    for _ in range(10):
        agent.update()
    assert max(np.abs(agent.act(o) - avoid.act(o)).max() for o in obs[:-1]) > 1e-4


def test_plain_td3_has_no_prior_and_a_random_last_layer():
    agent = build("td3")
    assert agent.config.prior == "none"
    assert agent.actor.head[-1].weight.abs().sum() > 0
    assert build("td3", prior="greedy").actor.head[-1].weight.abs().sum() == 0


def test_prior_needs_an_agent_centred_view():
    with pytest.raises(ConfigError, match="agent-centred"):
        build("residual-td3", EnvSpec("continuous", agent_value=5))
    with pytest.raises(ConfigError, match="prior"):
        build("td3", prior="potential-field")


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_residual_scale_bounds_the_correction(scale):
    """A saturated actor (tanh = +1 / -1) moves the action exactly residual_scale from greedy's
    (before the clip), so with scale < 1 the prior's larger component never reverses."""
    greedy, obs = build("greedy"), views(12, seed=4)[:-1]
    for sign in (1.0, -1.0):
        agent = build("residual-td3", net="small", residual_scale=scale)
        with torch.no_grad():
            agent.actor.head[-1].bias.fill_(sign * 50.0)
        for o in obs:
            g = greedy.act(o)
            np.testing.assert_allclose(agent.act(o), np.clip(g + sign * scale, -1, 1), atol=1e-5)
            if scale < 1:
                big = np.argmax(np.abs(g))
                assert np.sign(agent.act(o)[big]) == np.sign(g[big])


def test_residual_scale_is_checked():
    with pytest.raises(ConfigError, match=r"residual_scale must be in \(0.0, 1.0\]"):
        build("residual-td3", residual_scale=0.0)
    with pytest.raises(ConfigError, match=r"residual_scale must be in"):
        build("residual-td3", residual_scale=1.5)
    with pytest.raises(ConfigError, match="prior is 'none'"):
        build("td3", residual_scale=0.5)
