"""Hyper-parameter presets per map family, update_ratio, the actor-critic random warm-up, and
DDPG as a configuration of TD3."""

from __future__ import annotations

import dataclasses
import json

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces

import harness  # noqa: F401
from harness.agents import agent_presets, make_agent
from harness.agents.config import env_family, preset_names
from harness.agents.spec import EnvSpec
from harness.augment import Transition
from harness.cli import main
from harness.errors import ConfigError
from harness.registry import get_registry

NAV_OBS = spaces.Box(0, 255, (1, 51, 51), np.uint8)
CONTINUOUS = spaces.Box(-1.0, 1.0, (2,), np.float32)


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """Every test here runs on one torch thread (conftest.one_torch_thread)."""


def build(name, obs=NAV_OBS, action_space=CONTINUOUS, spec=None, **hp):
    return get_registry().create("agent", name, observation_space=obs, action_space=action_space,
                                 seed=0, env_spec=spec or EnvSpec("continuous"), **hp)


def test_family_from_the_environment():
    grid = gymnasium.make("harness/GridWorld-v0", map="toy-horizontal")
    assert env_family(grid.observation_space.shape, EnvSpec.from_env(grid)) == "grid"
    assert env_family((1, 51, 51), EnvSpec("discrete")) == "nav"
    assert env_family((1, 10, 10), None) == "grid"  # too small for the paper CNN
    a = make_agent("dqn", grid)
    assert (a.preset, a.family) == ("default", "grid")


def test_grid_defaults_are_the_table_and_params_override():
    grid = gymnasium.make("harness/GridWorld-v0", map="toy-horizontal")
    a = make_agent("dqn", grid)
    c = a.config
    assert (c.optimizer, c.lr, c.l2, c.batch_size, c.dueling, c.double_dqn) == \
        ("adam", 2e-3, 0.0, 64, True, True)
    assert (c.target_update_interval, c.eps_fraction, c.eps_end, c.update_ratio, c.value_planes, c.gamma) == \
        (50, 0.3, 0.05, 0.5, True, 0.85)
    b = make_agent("dqn", grid, lr=1e-3)  # params win over the table
    assert b.config.lr == 1e-3 and b.config.optimizer == "adam"
    p = make_agent("dqn", grid, preset="paper")  # the paper's values, by name
    assert p.preset == "paper" and p.config == type(p.config)()
    assert make_agent("dqn", grid, preset="auto").preset == "default"


def test_paper_preset_is_the_config_defaults_and_unknown_presets_fail():
    for name in ("dqn", "ddpg", "td3"):
        a = build(name, action_space=spaces.Discrete(8) if name == "dqn" else CONTINUOUS,
                  spec=EnvSpec("discrete") if name == "dqn" else None, preset="paper")
        assert dataclasses.asdict(a.config) == dataclasses.asdict(type(a.config)())
        assert "paper" in preset_names(type(a)) and "default" in preset_names(type(a))
    with pytest.raises(ConfigError, match="no preset 'papr'.*valid: default, paper"):
        build("td3", preset="papr")
    assert build("random", preset="default").preset == "default"  # agents without a table


def test_actor_critic_defaults_drop_l2_and_warm_up():
    for name in ("ddpg", "td3"):
        c = build(name).config  # a 51 x 51 view: the nav row
        assert (c.l2, c.actor_l2, c.random_steps, c.preact_penalty) == (0.0, 0.0, 32, 1e-3)
        assert c.update_ratio == 2.0  # two gradient steps per update call on real maps
        p = build(name, preset="paper").config
        assert (p.l2, p.actor_l2, p.random_steps, p.preact_penalty) == (0.001, 0.001, 0, 0.0)
        assert p.update_ratio == 1.0


def test_ddpg_is_td3_configured():
    d, t = build("ddpg", preset="paper").config, build("td3", preset="paper").config
    assert (d.n_critics, d.policy_delay, d.target_noise, d.noise, d.target_update) == (1, 1, 0.0, "ou", "hard")
    assert (t.n_critics, t.policy_delay, t.target_noise, t.noise, t.target_update) == (2, 2, 0.2, "gaussian", "soft")
    assert len(build("ddpg").critics) == 1 and len(build("td3").critics) == 2
    smoothed = build("ddpg", target_noise=0.2)  # TD3's smoothing as an option of ddpg
    assert smoothed.config.target_noise == 0.2


def test_random_warm_up_is_uniform_then_the_actor():
    a = build("td3", random_steps=50, exploration_noise=0.0)
    obs = np.zeros((1, 51, 51), np.uint8)
    warm = np.array([a.act(obs, explore=True) for _ in range(50)])
    after = np.array([a.act(obs, explore=True) for _ in range(5)])
    policy = a.act(obs, explore=False)
    assert warm.std(0).min() > 0.4  # uniform on [-1, 1]: std 0.58
    assert np.allclose(after, policy)  # no noise: the actor's action, the same every time
    assert a.explore_steps == 55
    b = build("td3", random_steps=50)
    b.load_state_dict(a.state_dict())
    assert b.explore_steps == 55


def _fake(n, action_space, seed=0):
    rng = np.random.default_rng(seed)
    return [Transition(rng.integers(0, 256, (1, 51, 51), dtype=np.uint8),
                       action_space.sample(), float(rng.standard_normal()),
                       rng.integers(0, 256, (1, 51, 51), dtype=np.uint8), False, False, {})
            for _ in range(n)]


@pytest.mark.parametrize("ratio,expected", [(1.0, 8), (0.5, 4), (0.25, 2), (1.5, 12), (2.0, 16)])
def test_update_ratio_sets_gradient_steps_per_call(ratio, expected):
    a = build("ddpg", update_ratio=ratio, batch_size=4, learning_starts=4, net="small")
    a.observe(_fake(16, CONTINUOUS))
    metrics = [a.update() for _ in range(8)]
    assert bool(metrics[0])  # the first call updates
    assert a.updates == expected
    # what the training loop counts: one per call, or the call's "gradient_steps"
    assert sum(int(m.get("gradient_steps", 1)) for m in metrics if m) == expected
    for bad in (0.0, 17.0):
        with pytest.raises(ConfigError, match="update_ratio"):
            build("ddpg", update_ratio=bad)


def test_training_counts_every_gradient_step():
    from harness.training.loop import EpisodeLearner

    a = build("dqn", action_space=spaces.Discrete(8), spec=EnvSpec("discrete"), update_ratio=2.0,
              batch_size=4, learning_starts=4, net="small")
    learner = EpisodeLearner(a, get_registry().create("augmentation", "none"), 1.0)
    episode = _fake(6, spaces.Discrete(8))
    learner.episode_ended(episode, None)
    assert learner.updates == a.updates == 12


def test_preact_penalty_reported_and_applied():
    a = build("td3", preact_penalty=0.1, batch_size=4, learning_starts=4, net="small", policy_delay=1)
    a.observe(_fake(16, CONTINUOUS))
    m = a.update()
    assert "preact_abs" in m and np.isfinite(m["preact_abs"])


def test_checkpoint_records_preset_and_family():
    a = build("td3")
    st = a.state_dict()
    assert st["preset"] == "default" and st["family"] == "nav"
    assert st["config"]["random_steps"] == 32


def test_agent_presets_table_and_cli(capsys):
    from harness_plugins.agents.dqn import DQN

    table = agent_presets(DQN)
    assert table["default"]["grid"]["lr"] == 2e-3 and table["paper"]["grid"]["lr"] == 0.00025
    assert main(["list", "--hyperparameters", "dqn"]) == 0
    out = capsys.readouterr().out
    assert "default/grid" in out and "paper/nav" in out and "update_ratio" in out
    assert main(["list", "--hyperparameters", "td3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["presets"]["default"]["nav"]["random_steps"] == 32
