"""Offline datasets (issue "A benchmark others can submit to"): an agent's plans exported as a
Minari dataset load back with minari.load_dataset in the env's spaces, and the ``bc`` agent
learns from one."""

from __future__ import annotations

import numpy as np
import pytest

minari = pytest.importorskip("minari")

from harness.cli import main  # noqa: E402
from harness.errors import ConfigError  # noqa: E402
from harness.integrations.minari import export_dataset, load_transitions  # noqa: E402

ENV = {"d_max": 0.02, "obstacles": 30}


@pytest.fixture
def datasets(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    return tmp_path / "minari"


def _env(**kw):
    import gymnasium as gym

    import harness  # noqa: F401

    return gym.make("harness/VesselNav-v0", map="halifax", episode="plan", **{**ENV, **kw})


def test_an_exported_dataset_loads_back_in_the_envs_spaces(datasets):
    got = export_dataset("harness/halifax-avoid-test-v0", "avoid", env=ENV, episodes=6, seed=3)
    assert got["episodes"] == 6 and got["steps"] > 6 and got["success"] > 50
    ds = minari.load_dataset("harness/halifax-avoid-test-v0")
    env = _env()
    assert ds.total_episodes == 6 and ds.total_steps == got["steps"]
    assert ds.observation_space == env.observation_space and ds.action_space == env.action_space
    ep = next(ds.iterate_episodes())
    assert ep.observations.shape[0] == ep.actions.shape[0] + 1
    assert ep.terminations[-1] or ep.truncations[-1]
    assert ds.recover_environment().spec.id == "harness/VesselNav-v0"
    obs, acts, _, _ = load_transitions("harness/halifax-avoid-test-v0")
    assert len(obs) == len(acts) == got["steps"] and obs.dtype == np.uint8
    with pytest.raises(ConfigError, match="exists"):
        export_dataset("harness/halifax-avoid-test-v0", "avoid", env=ENV, episodes=1)


def test_the_command_line_exports_and_refuses_in_one_line(datasets, capsys):
    assert main(["dataset", "export", "harness/cli-v0", "--episodes", "2", "--env", "d_max=0.02"]) == 0
    assert "2 plans" in capsys.readouterr().out
    assert main(["dataset", "export", "harness/cli-v0", "--episodes", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists" in err[0]
    assert main(["dataset", "export", "harness/other-v0", "--episodes", "0"]) == 2


def test_bc_learns_the_datasets_actions_and_refuses_other_spaces(datasets):
    from harness.agents import make_agent

    export_dataset("harness/bc-test-v0", "avoid", env=ENV, episodes=8)
    env = _env().unwrapped
    agent = make_agent("bc", env, 0, dataset="harness/bc-test-v0", batch_size=32)
    first = np.mean([agent.update()["loss"] for _ in range(3)])
    for _ in range(150):
        last = agent.update()["loss"]
    assert last < 0.5 * first
    obs, acts, _, _ = load_transitions("harness/bc-test-v0")
    agree = np.mean([agent.act(o) == a for o, a in zip(obs[:60], acts[:60], strict=True)])
    assert agree > 0.7  # it imitates what it was shown
    agent.observe([])  # offline: nothing it sails is kept
    with pytest.raises(ConfigError, match="dataset"):
        make_agent("bc", _env(frames=2).unwrapped, 0, dataset="harness/bc-test-v0")
    with pytest.raises(ConfigError, match="no Minari dataset"):
        make_agent("bc", env, 0, dataset="harness/missing-v0")


def test_a_kept_learned_cell_and_an_ais_file_export_too(datasets, tmp_path, reference_data):
    suite = tmp_path / "s.yaml"
    suite.write_text("name: tiny-nav\nseeds: [0]\nagents: [{name: dqn, params: {net: small}}]\n"
                     "augmentations: [none]\ntrain_maps: [halifax]\ntest_maps: [halifax]\n"
                     "env: {d_max: 0.02}\ntrain: {batches: 1, plans: 2, test_plans: 2}\n"
                     "evaluate: {plans: 2}\n")
    assert main(["run", str(suite), "--out", str(tmp_path / "run"), "--no-plots", "--quiet"]) == 0
    (cell,) = (tmp_path / "run" / "cells").iterdir()
    from harness.runner.cell import kept_cell

    got = export_dataset("harness/kept-dqn-v0", policy=kept_cell(cell), episodes=3)
    ds = minari.load_dataset("harness/kept-dqn-v0")
    assert ds.total_episodes == 3 and ds.total_steps == got["steps"]
    assert ds.action_space == _env().action_space
    (cell / "best.pt").unlink()
    with pytest.raises(ConfigError, match="best.pt"):
        kept_cell(cell)
    from harness.integrations.minari import export_ais_dataset

    ais = reference_data / "ais" / "ais_ferry_simple.csv"
    got = export_ais_dataset("harness/ferry-v0", str(ais))
    ds = minari.load_dataset("harness/ferry-v0")
    ep = next(ds.iterate_episodes())
    assert got["vessels"] == 1 and ds.total_episodes == got["tracks"] >= 1
    np.testing.assert_allclose(np.diff(ep.observations, axis=0), ep.actions)  # a move per step
    assert -64 < ep.observations[0, 0] < -63 and 44 < ep.observations[0, 1] < 45  # Halifax
