"""Stable-Baselines3 on the harness environments, unmodified (the optional ``[sb3]`` extra).

SB3's own env checker passes on both environments in both action types; SB3 DQN and TD3
with the built-in networks train on VesselNav-v0 for a few steps and are evaluated through
the Agent protocol; harness.runner.sb3_compare (``make compare-sb3``) runs end to end on a
tiny budget.
"""

from __future__ import annotations

import csv
import warnings

import gymnasium
import numpy as np
import pytest
import torch

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.env_checker import check_env  # noqa: E402

import harness  # noqa: E402,F401
from harness.agents import make_agent  # noqa: E402
from harness.agents.nets import Actor, Critic, QNetwork  # noqa: E402
from harness.integrations import sb3 as hsb3  # noqa: E402
from harness.training.loop import evaluate, train  # noqa: E402


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """Every test here runs on one torch thread (conftest.one_torch_thread)."""


def _vessel(**kw):
    return gymnasium.make("harness/VesselNav-v0", map="halifax", obstacles=30, **kw)


@pytest.fixture(scope="module")
def discrete_env():
    return _vessel(action_type="discrete")


@pytest.fixture(scope="module")
def continuous_env():
    return _vessel(action_type="continuous")


@pytest.mark.parametrize("kw", [{"action_type": "discrete"}, {"action_type": "continuous"},
                                {"action_type": "discrete", "episode": "plan"},
                                {"action_type": "discrete", "view_channels": "layers"}],
                         ids=["discrete", "continuous", "plan-episodes", "layers"])
def test_sb3_check_env_vesselnav(kw):
    env = _vessel(**kw)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, warn=True)
    # SB3 must not find anything to warn about in the spaces (image space, dtype, bounds)
    msgs = [str(w.message) for w in caught if "stable_baselines3" in str(w.filename)]
    assert not msgs, msgs


def test_sb3_check_env_gridworld():
    env = gymnasium.make("harness/GridWorld-v0")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, warn=True)
    msgs = [str(w.message) for w in caught if "stable_baselines3" in str(w.filename)]
    # the only complaint allowed: 10 x 10 is below NatureCNN's 36 x 36 (we pass our own CNN)
    assert all("36x36" in m or "minimal resolution" in m for m in msgs), msgs


def _shapes(module: torch.nn.Module) -> list[tuple[int, ...]]:
    return [tuple(p.shape) for p in module.parameters()]


def _same_q(model, agent, env, n: int = 16) -> None:
    """Copy the built-in agent's weights into the SB3 Q-network: same Q-values."""
    ours = agent.q
    assert _shapes(model.q_net) == _shapes(ours)
    with torch.no_grad():
        for p_sb3, p_ours in zip(model.q_net.parameters(), ours.parameters()):
            p_sb3.copy_(p_ours)
    obs = np.stack([env.reset(seed=i)[0] for i in range(n)])
    with torch.no_grad():
        q_ours = ours(torch.from_numpy(obs)).numpy()
        q_sb3 = model.q_net(model.policy.obs_to_tensor(obs)[0]).numpy()
    np.testing.assert_allclose(q_sb3, q_ours, rtol=1e-4, atol=1e-5)


def test_sb3_dqn_has_the_builtin_network_and_hyperparameters(discrete_env):
    model = hsb3.sb3_dqn(discrete_env, seed=0, preset="paper")
    agent = make_agent("dqn", discrete_env, preset="paper")  # no dueling head there: same Q
    _same_q(model, agent, discrete_env)
    assert isinstance(model.q_net.features_extractor, hsb3.HarnessCNN)
    assert model.q_net.features_extractor.kind == "paper"
    assert _shapes(model.q_net) == _shapes(QNetwork(discrete_env.observation_space.shape, 8, "paper"))
    cfg = agent.config
    assert (model.gamma, model.batch_size, model.buffer_size, model.target_update_interval,
            model.learning_starts) == (cfg.gamma, cfg.batch_size, cfg.buffer_size,
                                       cfg.target_update_interval, cfg.learning_starts)
    opt = model.policy.optimizer
    assert isinstance(opt, torch.optim.RMSprop)
    assert opt.defaults["alpha"] == cfg.rms_alpha and opt.defaults["lr"] == pytest.approx(cfg.lr)
    assert (model.exploration_initial_eps, model.exploration_final_eps,
            model.exploration_fraction) == (cfg.eps_start, cfg.eps_end, cfg.eps_fraction)


def test_sb3_dqn_gridworld_gets_the_builtin_recentred_network():
    env = gymnasium.make("harness/GridWorld-v0")
    model = hsb3.sb3_dqn(env, seed=0, preset="paper", buffer_size=1000)
    agent = make_agent("dqn", env, preset="paper", buffer_size=1000)
    _same_q(model, agent, env)
    assert (model.q_net.features_extractor.trunk.centre is not None) == (agent.q.trunk.centre is not None)


def test_sb3_mirrors_the_default_preset_of_the_env_family(discrete_env, continuous_env):
    # grid row: Adam 2e-3, batch 64, half an update per step, target copy every 50 updates
    grid = gymnasium.make("harness/GridWorld-v0")
    model = hsb3.sb3_dqn(grid, seed=0, buffer_size=1000)
    cfg = make_agent("dqn", grid, buffer_size=1000).config
    assert isinstance(model.policy.optimizer, torch.optim.Adam)
    assert model.policy.optimizer.defaults["lr"] == pytest.approx(cfg.lr) == pytest.approx(2e-3)
    assert (model.batch_size, model.train_freq.frequency, model.gradient_steps) == (64, 2, 1)
    assert model.target_update_interval == 100  # SB3 counts env steps: 50 updates x 2 steps
    assert (model.exploration_fraction, model.exploration_final_eps) == (cfg.eps_fraction, cfg.eps_end)
    diffs = " ".join(hsb3.differences("dqn", cfg))
    assert "dueling" in diffs and "Double DQN" in diffs and "L2" not in diffs
    assert "value_planes" in diffs  # the grid row's input planes have no SB3 counterpart here
    assert "value_planes" not in " ".join(hsb3.differences("dqn", make_agent("dqn", discrete_env).config))
    # nav rows; --hp overrides reach both sides
    assert hsb3.sb3_dqn(discrete_env, seed=0, hyperparams={"update_ratio": 2.0}).gradient_steps == 2
    assert "update_ratio 1.5" in " ".join(hsb3.differences("dqn", make_agent(
        "dqn", discrete_env, update_ratio=1.5).config))
    td3 = hsb3.sb3_td3(continuous_env, seed=0)
    c = make_agent("td3", continuous_env).config
    assert td3.learning_starts == max(c.learning_starts, c.random_steps) == 32
    assert "pre-tanh" in " ".join(hsb3.differences("td3", c))
    assert "L2" in " ".join(hsb3.differences("td3", make_agent("td3", continuous_env,
                                                               preset="paper").config))


def test_sb3_nature_cnn_option(discrete_env):
    from stable_baselines3.common.torch_layers import NatureCNN

    model = hsb3.sb3_dqn(discrete_env, seed=0, net="nature")
    assert isinstance(model.q_net.features_extractor, NatureCNN)


def test_sb3_td3_has_the_builtin_networks(continuous_env):
    model = hsb3.sb3_td3(continuous_env, seed=0)
    shape = continuous_env.observation_space.shape
    agent = make_agent("td3", continuous_env)
    assert _shapes(model.actor) == _shapes(agent.actor) == _shapes(Actor(shape, 2, "paper"))
    # SB3's twin critics share one trunk: trunk + two of our dense heads
    ours = Critic(shape, 2, "paper")
    sb3_critic = _shapes(model.critic)
    trunk = _shapes(ours.trunk)
    head = _shapes(ours.head)
    assert sb3_critic == trunk + head + head


def test_sb3_dqn_and_td3_train_and_evaluate(discrete_env, continuous_env):
    for env, make in ((discrete_env, hsb3.sb3_dqn), (continuous_env, hsb3.sb3_td3)):
        model = make(env, seed=0, learning_starts=16, buffer_size=1000)
        model.learn(total_timesteps=32)
        assert model.num_timesteps == 32 and model._n_updates > 0
        agent = hsb3.SB3Agent(model)
        a = agent.act(env.observation_space.sample())
        assert env.action_space.contains(a)
        res = evaluate(agent, gymnasium.make(env.spec.id, **env.spec.kwargs), 1, seed=5)
        assert res.plans == 1 and res.steps > 0
        if make is hsb3.sb3_td3:
            cfg = make_agent("td3", env).config
            assert model.actor.optimizer.param_groups[0]["lr"] == pytest.approx(cfg.actor_lr)
            assert model.critic.optimizer.param_groups[0]["lr"] == pytest.approx(cfg.critic_lr)


def test_step_scheduled_follows_steps_not_plans():
    env = gymnasium.make("harness/GridWorld-v0")
    plain = make_agent("dqn", env, seed=0, buffer_size=1000)
    train(plain, env, plans=10**6, seed=0, max_steps=60, updates_per_step=0)
    assert plain.epsilon > 0.99  # plan fraction ~0: no decay
    inner = make_agent("dqn", env, seed=0, buffer_size=1000)
    res = train(hsb3.StepScheduled(inner, 60), env, plans=10**6, seed=0, max_steps=60,
                updates_per_step=0)
    assert res.steps >= 60 and res.stored == res.steps
    assert inner.epsilon == pytest.approx(inner.config.eps_end)


def test_compare_runs_end_to_end(tmp_path):
    from harness.runner import sb3_compare as mod

    out = tmp_path / "cmp"
    assert mod.main(["--tasks", "gridworld", "--grid-steps", "40", "--grid-eval-plans", "4",
                     "--seeds", "0", "1", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "runs.csv").open()))
    impls = [(r["impl"], r["algo"]) for r in rows]
    assert impls == [("harness", "dqn"), ("sb3", "dqn")] * 2 + [("reference", "greedy"),
                                                                 ("reference", "random")]
    # the same environment budget: SB3 gets the steps the built-in loop took, rounded up to
    # whole train_freq chunks (2 steps: the grid row's half update per step)
    for a, b in ((0, 1), (2, 3)):
        assert 0 <= int(rows[b]["steps"]) - int(rows[a]["steps"]) < 2 and int(rows[a]["steps"]) >= 40
    assert all(int(r["eval_plans"]) == 4 for r in rows)
    ratios = list(csv.DictReader((out / "ratios.csv").open()))
    assert len(ratios) == 1 and float(ratios[0]["speed_ratio"]) > 0
    md = (out / "comparison.md").read_text()
    assert "| gridworld | dqn | dqn | 2 |" in md and "interquartile mean" in md
    assert "dueling head" in md  # what SB3 cannot match of the default grid row
    assert np.isfinite(float(ratios[0]["harness_ratd"]))
    assert float(ratios[0]["harness_iqm_low"]) <= float(ratios[0]["harness_iqm"]) <= float(
        ratios[0]["harness_iqm_high"])


def test_compare_command_line_errors_are_one_line(tmp_path, capsys):
    from harness.runner import sb3_compare as mod

    with pytest.raises(SystemExit) as exc:
        mod.main(["--hp", "dqn.lr", "--out", str(tmp_path / "cmp")])
    assert exc.value.code == 2 and "--hp wants AGENT.NAME=VALUE, got 'dqn.lr'" in capsys.readouterr().err
    assert not (tmp_path / "cmp").exists()
    (tmp_path / "ref").mkdir()
    (tmp_path / "ref" / ".reference").write_text("")
    with pytest.raises(SystemExit) as exc:
        mod.main(["--out", str(tmp_path / "ref" / "cmp")])
    assert exc.value.code == 2 and "holds committed reference results" in capsys.readouterr().err
