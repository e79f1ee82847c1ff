"""MultiVesselNav-v0 with TorchRL, Stable-Baselines3 and SuperSuit (the optional ``[marl]``
extra; CI installs it, elsewhere these tests skip with a reason)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from harness.envs import multi_vessel_v0
from harness.envs.multi.agents import numeric_info
from harness.envs.multi.moves import OUTCOMES

SMALL = {"map": "halifax", "ego": 3, "max_cycles": 25, "traffic": "synthetic", "traffic_vessels": 5}


def test_numeric_infos_have_one_key_set_of_numbers():
    env = multi_vessel_v0.parallel_env(**SMALL, infos="numeric")
    _, infos = env.reset(seed=0)
    keys = None
    rng = np.random.default_rng(0)
    for _ in range(60):
        for info in infos.values():
            assert keys is None or set(info) == keys
            keys = set(info)
            for k, v in info.items():
                assert np.asarray(v).dtype.kind in "biuf", (k, v)
        if not env.agents:
            _, infos = env.reset()
            continue
        _, _, _, _, infos = env.step({a: int(rng.integers(8)) for a in env.agents})
    full = multi_vessel_v0.parallel_env(**SMALL)
    full.reset(seed=0)
    _, _, _, _, finfos = full.step({a: 0 for a in full.agents})
    num = numeric_info(next(iter(finfos.values())))
    assert OUTCOMES[int(num["outcome"])] == next(iter(finfos.values()))["outcome"]


def test_numeric_infos_pass_the_pettingzoo_api_test():
    from pettingzoo.test import parallel_api_test

    parallel_api_test(multi_vessel_v0.parallel_env(**SMALL, infos="numeric"), num_cycles=40)


def test_torchrl_wrapper_specs_and_a_rollout_across_episode_ends():
    pytest.importorskip("torchrl", reason="TorchRL is optional: pip install 'vessel-harness[marl]'")
    from torchrl.envs.utils import check_env_specs

    from harness.integrations.marl import torchrl_env

    env = torchrl_env(**SMALL)
    check_env_specs(env)
    td = env.rollout(120, break_when_any_done=False)
    assert td.batch_size[0] == 120
    assert bool(td.get(("next", "done")).any()), "no episode ended within the rollout"
    assert td.get(("next", "ego", "reward")).shape[1:] == (3, 1)


def test_a_torchrl_ppo_smoke_run():
    pytest.importorskip("torchrl", reason="TorchRL is optional: pip install 'vessel-harness[marl]'")
    import torch
    from tensordict.nn import TensorDictModule
    from torch import nn
    from torch.distributions import Categorical
    from torchrl.collectors import Collector
    from torchrl.modules import ProbabilisticActor, ValueOperator
    from torchrl.objectives import ClipPPOLoss, ValueEstimators

    from harness.integrations.marl import torchrl_env

    torch.manual_seed(0)
    env = torchrl_env(map="halifax", ego=2, max_cycles=30, traffic="none")

    def net(out: int) -> nn.Module:
        class Net(nn.Module):
            def __init__(self) -> None:
                super().__init__()
                self.body = nn.Sequential(nn.Conv2d(1, 8, 5, stride=4), nn.ReLU(),
                                          nn.Flatten(start_dim=-3), nn.Linear(8 * 12 * 12, out))

            def forward(self, obs: torch.Tensor) -> torch.Tensor:
                x = obs.float() / 255.0
                return self.body(x.reshape(-1, *x.shape[-3:])).reshape(*x.shape[:-3], -1)

        return Net()

    actor = ProbabilisticActor(
        TensorDictModule(net(8), in_keys=[("ego", "observation")], out_keys=[("ego", "logits")]),
        in_keys={"logits": ("ego", "logits")}, out_keys=[("ego", "action")],
        distribution_class=Categorical, return_log_prob=True, log_prob_key=("ego", "sample_log_prob"))
    critic = ValueOperator(net(1), in_keys=[("ego", "observation")], out_keys=[("ego", "state_value")])
    loss = ClipPPOLoss(actor, critic)
    loss.set_keys(reward=("ego", "reward"), action=("ego", "action"),
                  sample_log_prob=("ego", "sample_log_prob"), value=("ego", "state_value"),
                  done=("ego", "done"), terminated=("ego", "terminated"))
    loss.make_value_estimator(ValueEstimators.GAE, gamma=0.95, lmbda=0.9)
    opt = torch.optim.Adam(loss.parameters(), 1e-3)
    before = [p.detach().clone() for p in actor.parameters()]
    frames = 0
    for data in Collector(env, actor, frames_per_batch=64, total_frames=256):
        with torch.no_grad():
            loss.value_estimator(data, params=loss.critic_network_params,
                                 target_params=loss.target_critic_network_params)
        out = loss(data)
        total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
        assert torch.isfinite(total)
        opt.zero_grad()
        total.backward()
        opt.step()
        frames += data.numel()
    assert frames == 256
    assert any(not torch.equal(a, b) for a, b in zip(before, actor.parameters()))


def test_sb3_ppo_with_one_shared_policy_for_every_ego():
    pytest.importorskip("stable_baselines3", reason="SB3 is optional: pip install 'vessel-harness[marl]'")
    from stable_baselines3 import PPO

    from harness.integrations.marl import sb3_vec_env

    venv = sb3_vec_env(2, seed=0, **SMALL)
    assert venv.num_envs == 2 * 3
    ends = []

    from stable_baselines3.common.callbacks import BaseCallback

    class Count(BaseCallback):
        def _on_step(self) -> bool:
            ends.append(int(np.sum(self.locals["dones"])))
            return True

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = PPO("CnnPolicy", venv, n_steps=32, batch_size=96, n_epochs=1, seed=0, verbose=0)
        model.learn(384, callback=Count())
    assert model.num_timesteps >= 384
    assert sum(ends) >= 6, "no episode ended: the VecEnv never reset"


def test_sb3_vec_env_pads_gone_vessels_and_resets_together():
    pytest.importorskip("stable_baselines3", reason="SB3 is optional: pip install 'vessel-harness[marl]'")
    from harness.integrations.marl import sb3_vec_env

    venv = sb3_vec_env(1, seed=3, **SMALL)
    obs = venv.reset()
    assert obs.shape == (3, 1, 51, 51) and obs.dtype == np.uint8
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, rew, done, infos = venv.step(rng.integers(8, size=3))
        if done.any():
            assert done.all(), "the slots of one episode end together"
            assert all("terminal_observation" in i for i in infos)
            assert obs.shape == (3, 1, 51, 51)
            return
    pytest.fail("no episode ended in 200 steps with max_cycles=25")


def test_supersuit_black_death_bug_and_our_fix():
    ss = pytest.importorskip("supersuit", reason="SuperSuit is optional: pip install 'vessel-harness[marl]'")
    from harness.integrations.marl import BlackDeath

    def run(env, steps=80):
        env.reset(seed=0)
        for _ in range(steps):
            if not env.agents:
                return "ended"
            env.step({a: 0 for a in env.agents})
        return "running"

    upstream = ss.black_death_v3(multi_vessel_v0.parallel_env(**SMALL))
    try:
        outcome = run(upstream)
    except RuntimeError as exc:  # SuperSuit 3.11: stepped after the last vessel is gone
        assert "no agents left" in str(exc)
    else:
        assert outcome in ("ended", "running")  # fixed upstream: nothing to document any more
    assert run(BlackDeath(multi_vessel_v0.parallel_env(**SMALL))) == "ended"
    vec = ss.pettingzoo_env_to_vec_env_v1(BlackDeath(multi_vessel_v0.parallel_env(**SMALL)))
    vec.reset(seed=0)
    for _ in range(80):  # SuperSuit's own vectoriser runs across episode ends with the fix
        vec.step(np.zeros(vec.num_envs, dtype=np.int64))
