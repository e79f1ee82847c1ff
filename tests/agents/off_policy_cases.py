"""Fingerprints of the off-policy agents (dqn, td3, ddpg, residual-td3) and of the three
training loops, for ``tests/agents/test_off_policy.py``: the same seeds must give the same weights,
actions and RATD, bit for bit, whatever the code's structure.

``python tests/agents/off_policy_cases.py`` records them into ``tests/data/off_policy/`` (the
fingerprints in ``equivalence.json`` and two tiny trained checkpoints, ``dqn.pt`` and
``td3.pt``, with the greedy actions they give on fixed views). They were recorded with the
code before the agents shared :class:`harness.agents.OffPolicyAgent` (commit 8782380).
"""

from __future__ import annotations

import hashlib
import json
import platform
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

DATA = Path(__file__).resolve().parents[1] / "data" / "off_policy"
EQUIVALENCE = DATA / "equivalence.json"


def machine() -> dict[str, Any]:
    """What bit-exact float results depend on: torch's build and the CPU's vector units."""
    import torch

    from harness.agents.torch_settings import cpu_flags

    isa = sorted(f for f in cpu_flags() if f.startswith(("avx", "amx", "fma", "sse4")))
    return {"torch": torch.__version__, "numpy": np.__version__, "python": platform.python_version(),
            "machine": platform.machine(), "isa": isa}


def _tensor_digest(array: Any) -> str:
    import torch

    if isinstance(array, torch.Tensor):
        t = array.detach().cpu().contiguous()
        meta = f"{t.dtype}{tuple(t.shape)}"
        raw = t.reshape(-1).view(torch.uint8).numpy().tobytes() if t.numel() else b""
    else:
        a = np.ascontiguousarray(array)
        meta, raw = f"{a.dtype}{a.shape}", a.tobytes()
    return hashlib.sha256(meta.encode() + raw).hexdigest()[:20]


def digest(obj: Any, prefix: str = "") -> dict[str, str]:
    """``{key path: sha256 of a tensor (or repr of a plain value)}`` of a nested state dict."""
    import torch

    out: dict[str, str] = {}
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            out.update(digest(v, f"{prefix}/{k}"))
    elif isinstance(obj, (list, tuple)) and not all(isinstance(x, (int, float, str)) for x in obj):
        for i, v in enumerate(obj):
            out.update(digest(v, f"{prefix}/{i}"))
    elif isinstance(obj, (torch.Tensor, np.ndarray)):
        out[prefix] = _tensor_digest(obj)
    else:
        out[prefix] = repr(obj)
    return out


#: hyper-parameters added after the record, with the digest of their default (off): at it the
#: recorded runs are unchanged, so a digest holding it at that value matches the record
ADDED_SINCE_RECORD = {"/config/critic_burn_in": "0"}


def as_recorded(state: dict[str, str], recorded: dict[str, str]) -> dict[str, str]:
    """``state`` without the entries of :data:`ADDED_SINCE_RECORD` that the record lacks and
    that hold their default; any other value stays, and so fails the comparison."""
    return {k: v for k, v in state.items()
            if not (k not in recorded and ADDED_SINCE_RECORD.get(k) == v)}


def _train_summary(r: Any) -> dict[str, Any]:
    return {"plans": r.plans, "episodes": r.episodes, "steps": r.steps, "updates": r.updates,
            "stored": r.stored, "successes": r.successes, "outcomes": dict(sorted(r.outcomes.items())),
            "metrics": {k: repr(v) for k, v in sorted(r.metrics.items())}}


def _fingerprint(agent: Any, train_result: Any, eval_result: Any) -> dict[str, Any]:
    state = agent.state_dict()
    return {"train": _train_summary(train_result), "ratd": eval_result.ratd,
            "plan_results": list(eval_result.plan_results), "state": digest(state)}


def _halifax() -> Any:
    import gymnasium

    import harness  # noqa: F401  (registers the environments)

    return gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.01,
                          action_type="continuous")


def _grid() -> Any:
    from harness.envs.grid_world import GridWorldEnv

    return GridWorldEnv(map="toy-horizontal")


def _single(name: str, build_env: Callable[[], Any], augmentation: str) -> dict[str, Any]:
    from harness.agents import make_agent
    from harness.training.loop import evaluate, train

    env = build_env()
    agent = make_agent(name, env, seed=0)
    tr = train(agent, env, plans=6, augmentation=augmentation, seed=0)
    return _fingerprint(agent, tr, evaluate(agent, env, plans=10, seed=1))


def _vectorised(name: str, build_env: Callable[[], Any]) -> dict[str, Any]:
    from harness.agents import make_agent
    from harness.training.loop import evaluate
    from harness.training.vec import make_envs, train_vectorised

    envs = make_envs(build_env, 2)
    agent = make_agent(name, envs[0], seed=0)
    tr = train_vectorised(agent, envs, plans=6, augmentation="sar", seed=0)
    return _fingerprint(agent, tr, evaluate(agent, envs[0], plans=10, seed=1))


def _multi() -> dict[str, Any]:
    from harness.envs import make_multi
    from harness.training.multi import evaluate_multi, make_agent_multi, train_multi

    env = make_multi("harness/MultiVesselNav-v0", map="halifax", ego=2, traffic="none",
                     d_max=0.01)
    agent = make_agent_multi("dqn", env, seed=0, learning_starts=16, batch_size=8)
    tr = train_multi(agent, env, plans=4, augmentation="sar", seed=0, updates_per_step=0.5)
    return _fingerprint(agent, tr, evaluate_multi(agent, env, plans=4, seed=1))


#: name -> a function giving its fingerprint (one torch thread, as the tests run)
CASES: dict[str, Callable[[], dict[str, Any]]] = {
    "dqn-grid-none": lambda: _single("dqn", _grid, "none"),
    "dqn-grid-sar": lambda: _single("dqn", _grid, "sar"),
    "td3-halifax": lambda: _single("td3", _halifax, "none"),
    "ddpg-halifax": lambda: _single("ddpg", _halifax, "none"),
    "residual-td3-halifax": lambda: _single("residual-td3", _halifax, "none"),
    "vec2-dqn-grid": lambda: _vectorised("dqn", _grid),
    "vec2-td3-halifax": lambda: _vectorised("td3", _halifax),
    "multi-dqn-halifax": _multi,
}


# -- tiny checkpoints ----------------------------------------------------------------------

#: the two tiny checkpoints: agent name -> hyper-parameters (views of 1 x 4 x 4 pixels)
TINY: dict[str, dict[str, Any]] = {
    "dqn": {"net": "small", "learning_starts": 8, "batch_size": 8, "optimizer": "adam"},
    "td3": {"net": "small", "learning_starts": 8, "batch_size": 8, "n_critics": 1,
            "policy_delay": 1},
}


def tiny_agent(name: str) -> Any:
    """An untrained tiny agent of the checkpoints' shape."""
    from gymnasium import spaces

    from harness.agents.spec import EnvSpec
    from harness.registry import get_registry

    obs = spaces.Box(0, 255, (1, 4, 4), np.uint8)
    if name == "dqn":
        act, spec = spaces.Discrete(4), EnvSpec("discrete")
    else:
        act, spec = spaces.Box(-1.0, 1.0, (2,), np.float32), EnvSpec("continuous")
    return get_registry().create("agent", name, observation_space=obs, action_space=act,
                                 seed=0, env_spec=spec, **TINY[name])


def tiny_views(n: int = 16, seed: int = 5) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (n, 1, 4, 4)).astype(np.uint8)


def greedy_actions(agent: Any) -> list[Any]:
    out = [agent.act(v, explore=False) for v in tiny_views()]
    return [int(a) if np.ndim(a) == 0 else [float(x) for x in a] for a in out]


def train_tiny(agent: Any, updates: int = 6) -> Any:
    from harness.augment import Transition

    rng = np.random.default_rng(3)
    views = tiny_views(40, seed=4)
    transitions = []
    for i in range(len(views) - 1):
        action = (int(rng.integers(4)) if agent.action_type == "discrete"
                  else rng.uniform(-1, 1, 2).astype(np.float32))
        transitions.append(Transition(views[i], action, float(rng.normal()), views[i + 1],
                                      bool(i % 9 == 8), False, {}))
    agent.observe(transitions)
    for _ in range(updates):
        agent.update()
    agent.set_progress(0.25)
    return agent


def record() -> None:
    import torch

    torch.set_num_threads(1)
    DATA.mkdir(parents=True, exist_ok=True)
    tiny: dict[str, Any] = {}
    for name in TINY:
        agent = train_tiny(tiny_agent(name))
        agent.save(DATA / f"{name}.pt")
        tiny[name] = {"greedy_actions": greedy_actions(agent), "state": digest(agent.state_dict())}
    cases = {}
    for case, run in CASES.items():
        print(case, file=sys.stderr, flush=True)
        cases[case] = run()
    EQUIVALENCE.write_text(json.dumps({"machine": machine(), "tiny": tiny, "cases": cases},
                                      indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    record()
