"""Offline datasets: trajectories of any agent on any VesselNav map as Minari datasets.

:func:`export_dataset` sails ``episodes`` plans of an agent (``greedy``, ``avoid``, any
registered agent with its hyper-parameters) in ``harness/VesselNav-v0`` built from env
settings (a suite's ``env`` block: map, obstacles, traffic, frames ...; ``episode: plan``
unless they say otherwise) and writes them as a Minari dataset: one episode per plan, observations and actions in the env's own spaces, the
env's id and settings recorded, so ``minari.load_dataset(id).recover_environment()`` builds
the env again. Datasets live where Minari keeps them (``MINARI_DATASETS_PATH``, default
``~/.minari/datasets``). :func:`export_ais_dataset` writes AIS tracks (the authors' real
ferry track, any AIS file) as a dataset of real vessel motion. :func:`load_transitions`
flattens a dataset into arrays for offline learners (the ``bc`` agent). ``harness dataset
export`` / ``harness dataset ais`` are the command line.

Minari is an optional extra (``pip install 'vessel-harness[offline]'``); nothing imports it
until a dataset is written or read.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.errors import ConfigError

__all__ = ["ENV_ID", "dataset_path", "export_ais_dataset", "export_dataset", "load_transitions"]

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
                   agent_params: dict[str, Any] | None = None, policy: tuple | None = None,
                   description: str | None = None) -> dict[str, Any]:
    """Write ``episodes`` plans of ``agent`` on ``map`` as the Minari dataset ``dataset_id``
    (``namespace/name-vN``, e.g. ``harness/halifax-avoid-v0``); with ``policy`` ``(env, agent,
    label)`` that env and agent instead (``harness.runner.cell.kept_cell(DIR/cells/CELL)``: a
    finished cell's agent as kept on its training map). Refuses an id that exists. Returns the dataset's episodes, steps and success rate
    (% of plans that reached their destination)."""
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
    if policy is not None:
        e, pol, agent = policy
        settings = {"agent": agent}
    else:
        e = gym.make(ENV_ID, **settings)
        pol = make_agent(agent, e.unwrapped, seed, **(agent_params or {}))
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
        warnings.filterwarnings("ignore", message="(`(author_email|code_permalink|eval_env)`|env_spec is None)")
        minari.create_dataset_from_buffers(
            dataset_id, buffers, env=e if e.spec is not None else None,
            eval_env=e.spec, observation_space=e.observation_space, action_space=e.action_space,
            algorithm_name=agent, author="vessel-harness",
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


def export_ais_dataset(dataset_id: str, source: str, *, time_step: float = 20.0,
                       max_gap_s: float = 900.0, description: str | None = None) -> dict[str, Any]:
    """Write the tracks of an AIS file (``harness.ais.read_ais`` formats) as the Minari dataset
    ``dataset_id``: one episode per track, resampled every ``time_step`` seconds (a vessel
    whose reports have gaps longer than ``max_gap_s`` has several tracks). Observations are
    ``(lon, lat)`` in degrees, each action the vessel's move to its next position ``(dlon,
    dlat)`` in degrees per step; rewards are 0 and an episode ends (terminated) where its track
    does. Returns the tracks, steps and vessels written."""
    import gymnasium as gym

    from harness.ais.readers import read_ais
    from harness.ais.tracks import resample_tracks

    minari = _minari()
    if dataset_id in minari.list_local_datasets():
        raise ConfigError(f"dataset {dataset_id!r} exists ({dataset_path(dataset_id)}); delete it "
                          f"(minari delete {dataset_id}) or give another id")
    tracks = resample_tracks(read_ais(source), float(time_step), max_gap_s=float(max_gap_s))
    from minari.data_collector.episode_buffer import EpisodeBuffer

    buffers = []
    for i in range(len(tracks.length)):
        a, n = int(tracks.offset[i]), int(tracks.length[i])
        if n < 2:
            continue
        pts = tracks.lonlat[a:a + n].astype(np.float64)
        moves = np.diff(pts, axis=0)
        buffers.append(EpisodeBuffer(id=len(buffers), observations=pts, actions=moves,
                                     rewards=[0.0] * (n - 1), terminations=[False] * (n - 2) + [True],
                                     truncations=[False] * (n - 1), infos={}))
    if not buffers:
        raise ConfigError(f"{source}: no track of two or more positions at time_step {time_step} s")
    import warnings

    obs_space = gym.spaces.Box(np.array([-180.0, -90.0]), np.array([180.0, 90.0]), dtype=np.float64)
    act_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float64)
    with warnings.catch_warnings():  # no env made these: no e-mail, code link or eval env to name
        warnings.filterwarnings("ignore", message="(`(author_email|code_permalink|eval_env)`|env_spec is None)")
        minari.create_dataset_from_buffers(
            dataset_id, buffers, observation_space=obs_space, action_space=act_space,
            algorithm_name="ais", author="vessel-harness",
            description=description or f"AIS tracks of {source} resampled every {time_step:g} s: "
                                        "observations (lon, lat), actions the move to the next "
                                        "position (dlon, dlat)",
            data_format="arrow")
    return {"tracks": len(buffers), "steps": int(sum(len(b.actions) for b in buffers)),
            "vessels": int(len(np.unique(tracks.mmsi)))}
