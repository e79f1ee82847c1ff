"""Offline datasets: trajectories of any agent on any VesselNav map as Minari datasets.

:func:`export_dataset` sails ``episodes`` plans of an agent (``greedy``, ``avoid``, any
registered agent with its hyper-parameters) in ``harness/VesselNav-v0`` built from env
settings (a suite's ``env`` block: map, obstacles, traffic, frames ...; ``episode: plan``
unless they say otherwise) and writes them as a Minari dataset: one episode per plan, observations and actions in the env's own spaces, the
env's id and settings recorded, so ``minari.load_dataset(id).recover_environment()`` builds
the env again. Datasets live where Minari keeps them (``MINARI_DATASETS_PATH``, default
``~/.minari/datasets``). :func:`load_transitions` flattens a dataset into arrays for offline
learners (the ``bc`` agent). ``harness dataset export`` is the command line.

Minari is an optional extra (``pip install 'vessel-harness[offline]'``); nothing imports it
until a dataset is written or read.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.errors import ConfigError

__all__ = ["ENV_ID", "dataset_path", "export_dataset", "load_transitions"]

ENV_ID = "harness/VesselNav-v0"


def _minari():
    import os

    root = os.environ.get("MINARI_DATASETS_PATH")
    if root and not os.path.isabs(root):  # Minari joins a relative root onto itself
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(root)
    try:
        import minari
    except ImportError as exc:
        raise ConfigError("offline datasets need Minari: pip install 'vessel-harness[offline]' "
                          "(or pip install minari)") from exc
    return minari


def dataset_path(dataset_id: str):
    """Where Minari keeps (or would keep) ``dataset_id``."""
    _minari()
    from minari.storage.datasets_root_dir import get_dataset_path

    return get_dataset_path(dataset_id)


def export_dataset(dataset_id: str, agent: str = "avoid", *, map: str = "halifax",
                   env: dict[str, Any] | None = None, episodes: int = 1000, seed: int = 0,
                   agent_params: dict[str, Any] | None = None,
                   description: str | None = None) -> dict[str, Any]:
    """Write ``episodes`` plans of ``agent`` on ``map`` as the Minari dataset ``dataset_id``
    (``namespace/name-vN``, e.g. ``harness/halifax-avoid-v0``). Refuses an id that exists.
    Returns the dataset's episodes, steps and success rate (% of plans that reached their
    destination)."""
    import gymnasium as gym

    import harness  # noqa: F401  (registers the envs)
    from harness.agents import make_agent

    minari = _minari()
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise ConfigError(f"episodes must be a positive integer, got {episodes!r}")
    if dataset_id in minari.list_local_datasets():
        raise ConfigError(f"dataset {dataset_id!r} exists ({dataset_path(dataset_id)}); delete it "
                          f"(minari delete {dataset_id}) or give another id")
    settings = {"map": map, "episode": "plan", **(env or {})}
    e = gym.make(ENV_ID, **settings)
    u = e.unwrapped
    pol = make_agent(agent, u, seed, **(agent_params or {}))
    from minari.data_collector.episode_buffer import EpisodeBuffer

    buffers, successes, steps = [], 0, 0
    obs, _ = e.reset(seed=seed)
    for i in range(episodes):
        pol.begin_episode()
        o, a, r, te, tr = [obs], [], [], [], []
        while True:
            act = pol.act(obs)
            obs, rew, term, trunc, info = e.step(act)
            o.append(obs)
            a.append(act)
            r.append(float(rew))
            te.append(bool(term))
            tr.append(bool(trunc))
            if term or trunc:
                break
        successes += info.get("outcome") == "arrive_destination"
        steps += len(a)
        buffers.append(EpisodeBuffer(id=i, observations=np.stack(o), actions=np.stack(
            [np.asarray(x, e.action_space.dtype) for x in a]), rewards=r, terminations=te,
            truncations=tr, infos={}))
        obs, _ = e.reset()
    import warnings

    with warnings.catch_warnings():  # Minari asks for an e-mail and a code link; the dataset
        # records the harness version and the env's settings instead
        warnings.filterwarnings("ignore", message="`(author_email|code_permalink)` is set to None")
        minari.create_dataset_from_buffers(
            dataset_id, buffers, env=e, eval_env=e.spec, algorithm_name=agent, author="vessel-harness",
            description=description or f"{episodes} plans of the '{agent}' agent on {map} "
                                        f"({ENV_ID}, settings {settings}; vessel-harness "
                                        f"{harness.__version__})",
            data_format="arrow")
    return {"episodes": episodes, "steps": steps, "success": 100.0 * successes / episodes}


def load_transitions(dataset_id: str) -> tuple[np.ndarray, np.ndarray, Any, Any]:
    """``(observations, actions, observation_space, action_space)`` of every step of a
    Minari dataset (each step's observation before its action), for offline learners."""
    minari = _minari()
    if dataset_id not in minari.list_local_datasets():
        raise ConfigError(f"no Minari dataset {dataset_id!r} here (MINARI_DATASETS_PATH); write "
                          f"one with: harness dataset export {dataset_id} --agent avoid")
    ds = minari.load_dataset(dataset_id)
    obs, acts = [], []
    for ep in ds.iterate_episodes():
        obs.append(np.asarray(ep.observations)[:-1])
        acts.append(np.asarray(ep.actions))
    return np.concatenate(obs), np.concatenate(acts), ds.observation_space, ds.action_space
