"""``device: auto | cpu | cuda[:N]`` on every learning agent (issue #19). CI has no GPU: the
CUDA tests skip there, the rest checks that the CPU path is the one ``auto`` takes and that
it behaves exactly as before."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from harness.agents import make_agent
from harness.agents.torch_settings import resolve_device, to_device
from harness.config import config_params
from harness.errors import ConfigError
from harness.registry import get_registry
from harness.testing.base import make_check_env

CUDA = torch.cuda.is_available()


def _learning_agents() -> list[str]:
    reg = get_registry()
    out = []
    for n in reg.names("agent"):
        info = reg.info("agent", n)
        config = getattr(info.obj, "Config", None)
        if info.capabilities.get("learns") and config is not None and \
                "device" in {f["name"] for f in config_params(config)}:
            out.append(n)
    return out


def _env(name: str):
    types = get_registry().info("agent", name).capabilities["action_types"]
    return make_check_env("discrete" if "discrete" in types else "continuous")


@pytest.mark.parametrize("name", _learning_agents())
def test_device_auto_is_cpu_without_a_gpu_and_changes_nothing(name):
    env = _env(name)
    a = make_agent(name, env, seed=3)
    b = make_agent(name, env, seed=3, device="cpu")
    assert a.device.type == ("cuda" if CUDA else "cpu") and b.device.type == "cpu"
    obs, _ = env.reset(seed=0)
    if not CUDA:
        assert np.array_equal(np.asarray(a.act(obs)), np.asarray(b.act(obs)))


@pytest.mark.parametrize("name", _learning_agents())
@pytest.mark.parametrize("bad", ["gpu", "cuda:x", "", 3])
def test_a_malformed_device_is_one_line_naming_the_choices(name, bad):
    with pytest.raises(ConfigError) as err:
        make_agent(name, _env(name), device=bad)
    assert "device must be" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.skipif(CUDA, reason="this machine has CUDA")
def test_cuda_without_a_gpu_says_what_to_use_instead():
    with pytest.raises(ConfigError, match="sees no CUDA device.*use device: auto or cpu"):
        resolve_device("cuda:0")


def test_to_device_on_the_cpu_shares_memory():
    a = np.arange(6, dtype=np.uint8).reshape(2, 3)
    t = to_device(a, torch.device("cpu"))
    assert t.dtype == torch.uint8 and t.data_ptr() == torch.from_numpy(a).data_ptr()


def test_results_record_the_device(tmp_path):
    from harness.runner.engine import run_suite

    suite = tmp_path / "s.yaml"
    suite.write_text("name: dev\nagents: [{name: dqn, params: {net: small, device: cpu}}]\n"
                     "train_maps: [toy-horizontal]\ntest_maps: [toy-horizontal]\n"
                     "train: {batches: 1, plans: 3, test_plans: 2}\nevaluate: {plans: 2}\n")
    run_suite(suite, out_dir=tmp_path / "out", jobs=1, progress=False)
    res = json.loads(next((tmp_path / "out" / "cells").glob("*/result.json")).read_text())
    assert res["status"] == "ok" and res["hyperparameters"]["device"] == "cpu"


@pytest.mark.skipif(not CUDA, reason="needs a CUDA GPU (CI has none)")
@pytest.mark.parametrize("name", _learning_agents())
def test_trained_on_cuda_loads_on_the_cpu(name, tmp_path):
    from harness.training.loop import train

    env = _env(name)
    gpu = make_agent(name, env, seed=0, device="cuda", learning_starts=8, batch_size=8)
    train(gpu, env, plans=2, seed=0, max_steps=40)
    gpu.save(tmp_path / "a.pt")
    cpu = make_agent(name, env, seed=0, device="cpu", learning_starts=8, batch_size=8)
    cpu.load(tmp_path / "a.pt")
    obs, _ = env.reset(seed=1)
    assert np.allclose(np.asarray(gpu.act(obs), dtype=float), np.asarray(cpu.act(obs), dtype=float),
                       atol=1e-4)


def test_bench_device_benchmarks_run_timed(tmp_path):
    """``make bench-device`` (tests/benchmarks/test_bench_device.py, timed) works here and
    records its rates and device (tiny budget; the figures are not checked). ``make test``
    runs those bodies untimed too; this checks the timed path that a GPU day runs."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "b.json"
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_XDIST")}  # timed: no xdist
    env.update(HARNESS_BENCH_LOOP_STEPS="40", HARNESS_BENCH_THREADS="1")
    proc = subprocess.run([sys.executable, "-m", "pytest", "tests/benchmarks/test_bench_device.py",
                           "-q", "-p", "no:cacheprovider", "-k", "dqn", "--benchmark-only",
                           "--benchmark-enable", "--benchmark-min-rounds=1",
                           "--benchmark-max-time=0.01", "--benchmark-warmup=off",
                           f"--benchmark-json={out}"],
                          cwd=root, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    rows = {b["name"]: b["extra_info"] for b in json.loads(out.read_text())["benchmarks"]}
    assert set(rows) == {"test_bench_device_updates[dqn-32]", "test_bench_device_updates[dqn-256]",
                         "test_bench_device_training_loop[dqn]"}
    for info in rows.values():
        assert info["device"] == ("cuda:0" if CUDA else "cpu") and info["device_name"]
        assert info["threads"] == 1
    assert rows["test_bench_device_updates[dqn-256]"]["batch"] == 256
    assert rows["test_bench_device_updates[dqn-32]"]["updates_per_s"] > 0
    assert rows["test_bench_device_training_loop[dqn]"]["env_steps_per_s"] > 0


@pytest.mark.filterwarnings("ignore:precision 'bf16' on a CPU without")
@pytest.mark.parametrize("name", ["dqn", "ddpg", "td3"])
def test_bf16_keeps_hard_copied_targets_in_bf16(name, tmp_path):
    """precision bf16: hard-copied targets live in bf16 (no per-forward weight casts), soft
    (Polyak) targets stay fp32; updates run and checkpoints round-trip into fp32 agents."""
    env = _env(name)
    agent = make_agent(name, env, seed=0, precision="bf16", batch_size=8, learning_starts=8)
    targets = [agent.q_target] if name == "dqn" else [agent.actor_target, agent.critics_target]
    soft = name != "dqn" and agent.config.target_update == "soft"
    want = torch.float32 if soft else torch.bfloat16
    assert all(p.dtype == want for t in targets for p in t.parameters())
    online = agent.q if name == "dqn" else agent.actor
    assert all(p.dtype == torch.float32 for p in online.parameters())
    from harness.training.loop import train

    train(agent, env, plans=8, seed=0)  # enough transitions for learning_starts whatever the policy
    assert agent.updates > 0
    assert all(p.dtype == want for t in targets for p in t.parameters())
    agent.save(tmp_path / "a.pt")
    fp32 = make_agent(name, env, seed=1, precision="fp32")
    fp32.load(tmp_path / "a.pt")
    restored = [fp32.q_target] if name == "dqn" else [fp32.actor_target, fp32.critics_target]
    for t_bf, t_fp in zip(targets, restored):
        for a, b in zip(t_bf.parameters(), t_fp.parameters()):
            assert b.dtype == torch.float32 and torch.equal(a.float(), b)


@pytest.mark.parametrize("flags, auto", [({"avx2", "fma"}, "fp32"), ({"avx512f", "avx512_bf16"}, "bf16"),
                                         ({"amx_bf16"}, "bf16")])
def test_precision_auto_takes_bf16_only_where_the_cpu_has_it(monkeypatch, flags, auto):
    """An AVX2-only CPU ran bf16 autocast 8x slower than fp32 (docs/benchmarks.md): ``auto``
    keeps fp32 there, an explicit ``bf16`` is kept but warned about, GPUs get fp32 from auto."""
    import warnings

    from harness.agents import torch_settings as agent_torch

    monkeypatch.setattr(agent_torch, "cpu_flags", lambda: frozenset(flags))
    assert agent_torch.resolve_precision("auto") == auto
    assert agent_torch.resolve_precision("auto", "cuda") == "fp32"
    assert agent_torch.resolve_precision("fp32") == "fp32"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert agent_torch.resolve_precision("bf16") == "bf16"
    slow = [w for w in caught if "slower than fp32" in str(w.message)]
    assert len(slow) == (auto == "fp32")
    with pytest.raises(ConfigError, match="precision must be one of"):
        agent_torch.resolve_precision("fp16")
