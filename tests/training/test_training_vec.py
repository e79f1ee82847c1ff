"""Vectorised acting (``train: {n_envs: N}``, issue #19): the loop, the batched actions, the
suite option."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest
import torch

from harness.agents import make_agent
from harness.envs.grid_world import GridWorldEnv
from harness.errors import ConfigError
from harness.runner.engine import prepare_suite, run_suite
from harness.testing.base import make_check_env
from harness.training.loop import train
from harness.training.vec import act_batch, train_vectorised


def _weights(agent) -> list[torch.Tensor]:
    net = getattr(agent, "q", None) or agent.actor
    return [p.detach().clone() for p in net.parameters()]


def _small(name: str, env):
    return make_agent(name, env, seed=4, net="small", learning_starts=16, batch_size=16)


def test_one_env_is_exactly_the_one_env_loop():
    a, b = (_small("dqn", GridWorldEnv(map="toy-horizontal")) for _ in range(2))
    ra = train(a, GridWorldEnv(map="toy-horizontal"), plans=12, seed=3, updates_per_step=0.5)
    rb = train_vectorised(b, [GridWorldEnv(map="toy-horizontal")], plans=12, seed=3,
                          updates_per_step=0.5)
    assert (ra.plans, ra.steps, ra.updates, ra.successes) == (rb.plans, rb.steps, rb.updates, rb.successes)
    for x, y in zip(_weights(a), _weights(b), strict=True):
        assert torch.equal(x, y)


@pytest.mark.parametrize("name,action_type", [("dqn", "discrete"), ("ddpg", "continuous"),
                                              ("td3", "continuous")])
def test_many_envs_count_plans_and_updates_and_repeat_exactly(name, action_type):
    runs = []
    for _ in range(2):
        envs = [make_check_env(action_type) for _ in range(4)]
        agent = _small(name, envs[0])
        tr = train_vectorised(agent, envs, plans=9, seed=11, updates_per_step=0.5)
        runs.append((tr, _weights(agent)))
    (tr, w1), (tr2, w2) = runs
    assert tr.plans == 9 and tr.steps >= 9 and 0 < tr.updates <= 0.5 * tr.steps + 1
    assert (tr.steps, tr.updates, tr.successes) == (tr2.steps, tr2.updates, tr2.successes)
    for x, y in zip(w1, w2, strict=True):
        assert torch.equal(x, y)


@pytest.mark.parametrize("name,action_type", [("dqn", "discrete"), ("td3", "continuous")])
def test_batched_greedy_actions_equal_one_by_one(name, action_type):
    env = make_check_env(action_type)
    agent = _small(name, env)
    obs = []
    for s in range(5):
        o, _ = env.reset(seed=s)
        obs.append(o)
    batch = act_batch(agent, np.stack(obs), explore=False)
    one = [agent.act(o) for o in obs]
    assert np.allclose(np.asarray(batch, dtype=float), np.asarray(one, dtype=float), atol=1e-5)


def test_dqn_batch_exploration_draws_what_act_draws_and_skips_the_network():
    env = make_check_env("discrete")
    obs = np.stack([env.reset(seed=s)[0] for s in range(6)])
    batched, single = _small("dqn", env), _small("dqn", env)
    for progress in (0.0, 0.1, 1.0):  # epsilon 1, in between, eps_end
        batched.set_progress(progress)
        single.set_progress(progress)
        got = act_batch(batched, obs, explore=True)
        assert got == [single.act(o, explore=True) for o in obs]
    batched.set_progress(0.0)
    batched.config.eps_start = batched.config.eps_end = 1.0  # every row explores

    def no_forward(*_a, **_k):
        raise AssertionError("the network ran for a batch that only explores")

    batched.q.forward = no_forward
    assert len(act_batch(batched, obs, explore=True)) == 6


def test_agents_without_act_batch_fall_back_to_act():
    env = make_check_env("discrete")
    agent = make_agent("greedy", env)
    obs = np.stack([env.reset(seed=s)[0] for s in range(3)])
    assert len(act_batch(agent, obs, explore=True)) == 3
    tr = train_vectorised(agent, [make_check_env("discrete") for _ in range(3)], plans=4, seed=0)
    assert tr.plans == 4 and tr.updates == 0


def test_bad_n_envs_is_refused():
    with pytest.raises(ConfigError, match="n_envs must be between 1 and"):
        train_vectorised(make_agent("random", make_check_env()), [], plans=1)


SUITE = textwrap.dedent("""\
    name: vec
    agents: [{name: dqn, params: {net: small, learning_starts: 8, batch_size: 8}}]
    train_maps: [toy-horizontal]
    test_maps: [toy-horizontal]
    train: {batches: 1, plans: 6, test_plans: 2, n_envs: 3}
    evaluate: {plans: 3}
    """)


def test_a_suite_trains_with_n_envs_and_keeps_the_old_cell_keys(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SUITE)
    summary = run_suite(path, out_dir=tmp_path / "out", jobs=1, progress=False)
    res = json.loads(next((tmp_path / "out" / "cells").glob("*/result.json")).read_text())
    assert res["status"] == "ok" and summary.failed == []
    # n_envs is not part of a cell's key: without it, or with 1, the cell is the same cell
    plain = tmp_path / "p.yaml"
    plain.write_text(SUITE.replace(", n_envs: 3", ""))
    assert [c.dirname for c in prepare_suite(path)[1]] == [c.dirname for c in prepare_suite(plain)[1]]


def test_n_envs_with_the_multi_vessel_env_is_refused_at_load(tmp_path, capsys):
    from harness.cli import main

    path = tmp_path / "s.yaml"
    path.write_text(SUITE.replace("toy-horizontal", "halifax").replace(
        "train_maps", "env: {kind: multi}\ntrain_maps"))
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "n_envs" in capsys.readouterr().err
