"""``harness/MultiVesselNav-v0`` with the MARL libraries people use (docs/multi-vessel.md,
"Training with other libraries").

- TorchRL / BenchMARL: :func:`torchrl_env` wraps the env (``infos="numeric"``) in TorchRL's
  ``PettingZooWrapper``; ``check_env_specs`` passes and rollouts run across episode ends.
- Stable-Baselines3 (parameter sharing: one policy for every ego): :func:`sb3_vec_env`, an SB3
  ``VecEnv`` with a slot per ego; vessels that are gone are padded with :class:`BlackDeath`
  (a corrected SuperSuit ``black_death``: the episode ends when no vessel is left).

SuperSuit 3.11's ``black_death_v3`` decides that the episode is over only when every agent of
the step is terminated *and* truncated (``(terminations & truncations).all()``); an env whose
agents terminate (PettingZoo's usual way, and ours) is then stepped after its last agent is
gone. :class:`BlackDeath` ends the episode when the wrapped env has no agents left.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

from harness.errors import ConfigError


def _need(module: str, extra: str = "marl") -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ConfigError(f"{module.split('.')[0]} is not installed: pip install "
                          f"'vessel-harness[{extra}]'") from None


class BlackDeath(BaseParallelWrapper):
    """Every possible agent of the episode stays in the step results: a vessel that is gone
    gets zero observations and zero reward until the episode ends, which is when the wrapped
    env has no agents left (then every agent is terminated). Observation spaces must be Box."""

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.agents)
        self._all = list(self.agents)
        return obs, infos

    def _blank(self, agent: str) -> np.ndarray:
        space = self.observation_space(agent)
        return np.zeros(space.shape, dtype=space.dtype)

    def step(self, actions: dict[str, Any]):
        live = list(self.env.agents)
        obs, rew, terms, truncs, infos = self.env.step({a: actions[a] for a in live})
        done = not self.env.agents
        out_obs, out_rew, out_term, out_trunc, out_info = {}, {}, {}, {}, {}
        for a in self._all:
            if a in obs:
                out_obs[a], out_rew[a], out_info[a] = obs[a], float(rew[a]), infos[a]
            else:
                out_obs[a], out_rew[a], out_info[a] = self._blank(a), 0.0, {}
            out_term[a] = done
            out_trunc[a] = False
        if done:
            self.agents = []
        return out_obs, out_rew, out_term, out_trunc, out_info


def sb3_vec_env(n_envs: int = 1, seed: int | None = None, **env_kwargs: Any) -> Any:
    """A Stable-Baselines3 ``VecEnv`` over ``n_envs`` copies of MultiVesselNav-v0, one slot per
    ego vessel (parameter sharing: one SB3 policy acts for every vessel); see
    :class:`MultiVesselVecEnv`."""
    return __getattr__("MultiVesselVecEnv")(n_envs, seed=seed, **env_kwargs)


def _make_vec_env_class() -> type:
    vec_env = _need("stable_baselines3.common.vec_env", "sb3")

    class _MultiVesselVecEnv(vec_env.VecEnv):
        """``n_envs`` MultiVesselNav-v0 episodes side by side as one SB3 ``VecEnv`` with a slot
        per ego of each: vessels that are gone are padded (:class:`BlackDeath`), every slot of
        an episode is done when no vessel of it is left, and that episode is reset at once
        (``infos[i]["terminal_observation"]`` holds the slot's last observation, as SB3
        expects). SuperSuit's ``concat_vec_envs_v1`` does not work with SB3 2.x (its
        ``ConcatVecEnv`` has no ``seed``), hence this small class."""

        def __init__(self, n_envs: int = 1, seed: int | None = None, **env_kwargs: Any):
            from harness.envs import multi_vessel_v0

            if n_envs < 1:
                raise ConfigError(f"n_envs must be at least 1, got {n_envs}")
            self.envs = [BlackDeath(multi_vessel_v0.parallel_env(**env_kwargs)) for _ in range(n_envs)]
            self.slots = list(self.envs[0].possible_agents)
            if not self.slots:
                raise ConfigError("MultiVesselNav needs at least one ego vessel (ego >= 1)")
            first = self.slots[0]
            super().__init__(n_envs * len(self.slots), self.envs[0].observation_space(first),
                             self.envs[0].action_space(first))
            self._base_seed = seed
            self._episodes = 0
            self._actions: np.ndarray | None = None

        def _stack(self, obs: dict[str, np.ndarray], env: Any) -> list[np.ndarray]:
            return [obs[a] if a in obs else env._blank(a) for a in self.slots]

        def _reset_one(self, k: int, seed: int | None) -> list[np.ndarray]:
            obs, _ = self.envs[k].reset(seed=seed)
            return self._stack(obs, self.envs[k])

        def reset(self) -> np.ndarray:
            out = []
            for k in range(len(self.envs)):
                seed = self._seeds[k] if self._seeds and self._seeds[k] is not None else (
                    None if self._base_seed is None else self._base_seed + k)
                out += self._reset_one(k, seed)
            self._reset_seeds()
            return np.stack(out)

        def step_async(self, actions: np.ndarray) -> None:
            self._actions = np.asarray(actions)

        def step_wait(self):
            assert self._actions is not None, "step_async first"
            n = len(self.slots)
            obs_out, rew_out, done_out, info_out = [], [], [], []
            for k, env in enumerate(self.envs):
                acts = {a: self._actions[k * n + j] for j, a in enumerate(self.slots)}
                obs, rew, term, trunc, infos = env.step(acts)
                stacked = self._stack(obs, env)
                done = not env.agents
                for j, a in enumerate(self.slots):
                    info = dict(infos.get(a, {}))
                    if done:
                        info["terminal_observation"] = stacked[j]
                    rew_out.append(float(rew.get(a, 0.0)))
                    done_out.append(bool(term.get(a, False) or trunc.get(a, False)) or done)
                    info_out.append(info)
                if done:
                    stacked = self._reset_one(k, None)
                obs_out += stacked
            return (np.stack(obs_out), np.asarray(rew_out, np.float32), np.asarray(done_out),
                    info_out)

        def close(self) -> None:
            for env in self.envs:
                env.close()

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [getattr(self.envs[i // len(self.slots)].unwrapped, attr_name)
                    for i in self._get_indices(indices)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            for i in self._get_indices(indices):
                setattr(self.envs[i // len(self.slots)].unwrapped, attr_name, value)

        def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any):
            return [getattr(self.envs[i // len(self.slots)].unwrapped, method_name)(*args, **kwargs)
                    for i in self._get_indices(indices)]

        def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
            return [False for _ in self._get_indices(indices)]

        def _get_indices(self, indices: Any) -> list[int]:
            if indices is None:
                return list(range(self.num_envs))
            return [indices] if isinstance(indices, int) else list(indices)

    return _MultiVesselVecEnv


def __getattr__(name: str) -> Any:
    if name == "MultiVesselVecEnv":  # built on first use: SB3 is an optional extra
        cls = _make_vec_env_class()
        globals()[name] = cls
        return cls
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def torchrl_env(categorical_actions: bool = True, **env_kwargs: Any) -> Any:
    """TorchRL's ``PettingZooWrapper`` around MultiVesselNav-v0 with numeric infos (the form
    TorchRL builds tensor specs from); BenchMARL tasks build on such an env."""
    _need("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper

    from harness.envs import multi_vessel_v0

    if env_kwargs.get("infos", "numeric") != "numeric":
        raise ConfigError("torchrl_env needs infos='numeric' (TorchRL makes tensors of every info)")
    env = multi_vessel_v0.parallel_env(**{**env_kwargs, "infos": "numeric"})
    return PettingZooWrapper(env=env, use_mask=True, categorical_actions=categorical_actions,
                             return_state=False)
