"""The agent conformance check (:func:`check_agent`; see :mod:`harness.testing`)."""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import HarnessError
from harness.kinds import ACTION_TYPES
from harness.testing.base import (
    Failer,
    actions_equal,
    check_metadata,
    make_check_env,
    plugin_name,
    resolve_plugin,
    rollout,
    valid_action,
)


def _state_digest(state: Any) -> Any:
    """A comparable copy of a state dict (tensors as numpy)."""
    if isinstance(state, Mapping):
        return {k: _state_digest(v) for k, v in state.items()}
    if isinstance(state, (list, tuple)):
        return [_state_digest(v) for v in state]
    if hasattr(state, "detach"):
        return state.detach().cpu().numpy().copy()
    return state


def _states_differ(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() != b.keys() or any(_states_differ(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) != len(b) or any(_states_differ(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return not (np.shape(a) == np.shape(b) and np.array_equal(a, b))
    return a != b


def check_agent(agent: Any, *, env_factory: Callable[[str], Any] | None = None,
                steps: int = 32, seed: int = 0, require_learning: bool = True,
                **hyperparams: Any) -> None:
    """Check an agent class (or registry name) against :class:`harness.agents.Agent`.

    ``env_factory(action_type)`` makes the environment (default :func:`make_check_env`);
    ``hyperparams`` go to the constructor (e.g. a small ``batch_size`` /
    ``learning_starts`` so that a learning agent updates within ``steps`` steps;
    ``require_learning=False`` skips that property).
    """
    import torch

    from harness.agents.spec import EnvSpec

    cls = resolve_plugin("agent", agent)
    fail = Failer("agent", plugin_name(cls))
    fail.check(isinstance(cls, type), "construction",
               "pass the agent class (it is built for each environment's spaces)")
    caps = check_metadata("agent", cls, fail)
    types = set(caps["action_types"])
    learns = bool(caps.get("learns", True))
    make_env = env_factory or make_check_env
    for action_type in sorted(ACTION_TYPES):
        env = make_env(action_type)
        spec = EnvSpec.from_env(env)
        args = (env.observation_space, env.action_space)
        if action_type not in types:
            try:
                cls(*args, seed=seed, env_spec=spec, **hyperparams)
            except HarnessError:
                continue
            except Exception as exc:
                raise fail("capabilities", f"building it for {action_type} actions (not in its "
                           f"action_types) raised {type(exc).__name__}: {exc} instead of a "
                           "HarnessError (ConfigError)") from exc
            raise fail("capabilities", f"it does not list {action_type!r} in action_types but "
                       f"accepted a {env.action_space} action space; raise ConfigError instead")
        a = cls(*args, seed=seed, env_spec=spec, **hyperparams)
        for meth in ("act", "begin_episode", "observe", "update", "set_progress", "state_dict",
                     "load_state_dict", "save", "load"):
            fail.check(callable(getattr(a, meth, None)), "protocol",
                       f"method {meth}() is missing (see harness.agents.Agent)")
        fail.check(hasattr(a, "sample_transform"), "protocol",
                   "attribute sample_transform is missing (set it to None in __init__)")
        a.set_progress(0.0)
        episodes = rollout(env, lambda o, a=a: a.act(o, explore=True), steps, seed, fail,
                            on_reset=a.begin_episode)
        observations = [t.obs for ep in episodes for t in ep]
        for obs in observations[:8]:
            action = a.act(obs, explore=False)
            fail.check(valid_action(env.action_space, action), "act",
                       f"act(obs, explore=False) returned {action!r}, not an action of "
                       f"{env.action_space}")
        snapshot = a.state_dict()
        before = _state_digest(snapshot)
        metrics_seen: list[Mapping[str, Any]] = []
        for ep in episodes:
            a.observe(ep)
        for _ in range(4):  # a few updates: enough to see learning, cheap for big networks
            if len(metrics_seen) >= 2:
                break
            m = a.update()
            fail.check(m is None or isinstance(m, Mapping), "update",
                       f"update() must return a dict of metrics, got {type(m).__name__}")
            if m:
                for k, v in m.items():
                    fail.check(isinstance(v, (int, float, np.floating, np.integer))
                               and math.isfinite(float(v)), "update",
                               f"update() metric {k!r} = {v!r} is not a finite number")
                metrics_seen.append(m)
        a.set_progress(0.5)
        if learns and require_learning:
            fail.check(metrics_seen, "capabilities",
                       f"learns=True but update() returned no metrics after {len(observations)} "
                       "observed transitions; give check_agent small hyperparameters "
                       "(e.g. batch_size=8, learning_starts=8) or require_learning=False")
            fail.check(_states_differ(before, _state_digest(a.state_dict())), "update",
                       "update() returned metrics but state_dict() did not change")
            fail.check(not _states_differ(before, _state_digest(snapshot)), "state_dict",
                       "a state_dict() taken before update() changed with it: return copies "
                       "(copy.deepcopy), not references to the live tensors")
        if not learns:
            fail.check(not metrics_seen, "capabilities",
                       "learns=False but update() returned metrics")
        # checkpoints
        probe = observations[:8]
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "agent.pt"
            a.save(path)
            fail.check(path.is_file(), "save", f"save({path}) wrote no file")
            try:
                data = torch.load(path, map_location="cpu", weights_only=True)
            except Exception as exc:
                raise fail("save", "the checkpoint cannot be read with torch.load(weights_only=True)"
                           f" ({type(exc).__name__}: {str(exc).splitlines()[0][:200]}); store "
                           "only tensors and plain values") from exc
            fail.check(isinstance(data, Mapping), "save",
                       f"the checkpoint holds a {type(data).__name__}, not a state dict")
            expected = [a.act(o, explore=False) for o in probe]
            b = cls(*args, seed=seed + 1, env_spec=spec, **hyperparams)
            b.load(path)
            got = [b.act(o, explore=False) for o in probe]
        _same_actions(fail, "save/load", "after save()/load()", expected, got, action_type)
        b.set_progress(1.0)
        b.begin_episode()
        state = a.state_dict()
        expected = [a.act(o, explore=False) for o in probe]
        b.load_state_dict(state)
        got = [b.act(o, explore=False) for o in probe]
        _same_actions(fail, "state_dict", "after load_state_dict(state_dict())", expected, got,
                      action_type)
        env.close()


def _same_actions(fail: Any, prop: str, after: str, expected: list[Any], got: list[Any],
                  action_type: str) -> None:
    """The restored agent acts as the original did on every probe observation."""
    for i, (x, y) in enumerate(zip(expected, got)):
        fail.check(actions_equal(x, y), prop,
                   f"{after} the agent acts differently on probe observation {i}: {x!r} "
                   f"before, {y!r} after ({action_type} actions)")
