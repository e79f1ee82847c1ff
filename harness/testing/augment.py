"""The augmentation conformance check (:func:`check_augmentation`; see :mod:`harness.testing`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from harness.testing.base import (
    Failer,
    actions_equal,
    check_metadata,
    instantiate,
    make_check_env,
    plugin_name,
    resolve_plugin,
    valid_action,
)

# -- augmentations ------------------------------------------------------------------------

_D4 = [(f, k) for f in (False, True) for k in range(4)]


def _same_transition(a: Any, b: Any) -> bool:
    return (np.array_equal(a.obs, b.obs) and np.array_equal(a.next_obs, b.next_obs)
            and actions_equal(a.action, b.action) and float(a.reward) == float(b.reward)
            and bool(a.terminated) == bool(b.terminated))


def _symmetric_image(t: Any, base: Any, geom: Any) -> bool:
    from harness.augment import transform_obs

    if float(t.reward) != float(base.reward) or bool(t.terminated) != bool(base.terminated):
        return False
    for sym in _D4[1:]:
        if (np.array_equal(transform_obs(base.obs, sym), t.obs)
                and np.array_equal(transform_obs(base.next_obs, sym), t.next_obs)
                and actions_equal(geom.action(base.action, sym), t.action)):
            return True
    return False


def _obs_symmetric_image(t_obs: np.ndarray, base_obs: np.ndarray) -> list[tuple[bool, int]]:
    from harness.augment import transform_obs

    return [s for s in _D4[1:] if np.array_equal(transform_obs(base_obs, s), t_obs)]


def _relabelled(t: Any, env: Any) -> bool | None:
    """True/False: a consistent/inconsistent goal relabelling; None: not one."""
    u = getattr(env, "unwrapped", env)
    info = t.info or {}
    if not all(k in info for k in ("prev_position", "position", "goal")):
        return None
    if not all(hasattr(u, a) for a in ("local_view", "evaluate_transition")):
        return None
    prev, pos, goal = info["prev_position"], info["position"], info["goal"]
    obs = u.local_view(prev, goal)
    if not np.array_equal(obs, t.obs):
        return None
    reward, terminated, _ = u.evaluate_transition(prev, pos, goal)
    return (np.array_equal(u.local_view(pos, goal), t.next_obs)
            and math.isclose(float(reward), float(t.reward), rel_tol=1e-6, abs_tol=1e-9)
            and bool(terminated) == bool(t.terminated))


def _well_formed(fail: Failer, t: Any, i: int, env: Any) -> None:
    from harness.augment import Transition

    fail.check(isinstance(t, Transition), "output",
               f"output {i} is a {type(t).__name__}, not a harness.augment.Transition")
    shape = tuple(env.observation_space.shape)
    for field_name in ("obs", "next_obs"):
        a = getattr(t, field_name)
        fail.check(isinstance(a, np.ndarray) and a.dtype == np.uint8 and a.shape == shape,
                   "output", f"output {i}: {field_name} must be a uint8 array of shape {shape}, "
                   f"got {getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}")
    fail.check(valid_action(env.action_space, t.action), "output",
               f"output {i}: action {t.action!r} is not an action of {env.action_space}")
    fail.check(math.isfinite(float(t.reward)), "output", f"output {i}: reward {t.reward!r}")


def check_augmentation(augmentation: Any, *, env_factory: Callable[[str], Any] | None = None,
                       steps: int = 40, seed: int = 0, allow_other: bool = False,
                       **params: Any) -> None:
    """Check an augmentation class (or registry name, or instance) against
    :class:`harness.augment.Augmentation` on random-action episodes of every action type it
    claims. ``allow_other=True`` accepts output transitions that are neither originals,
    goal relabellings nor symmetry images (e.g. noise augmentations); the other properties
    are still checked."""
    from harness.augment import ActionGeometry, SampleBatch, Transition

    obj = resolve_plugin("augmentation", augmentation)
    fail = Failer("augmentation", plugin_name(obj))
    caps = check_metadata("augmentation", obj, fail)
    make_env = env_factory or make_check_env
    for action_type in sorted(set(caps["action_types"])):
        inst = instantiate("augmentation", obj, params, fail)
        for meth in ("bind", "augment", "sample_transform"):
            fail.check(callable(getattr(inst, meth, None)), "protocol",
                       f"method {meth}() is missing (see harness.augment.Augmentation)")
        env = make_env(action_type)
        inst.bind(env)
        geom = ActionGeometry(env)
        rng = np.random.default_rng(seed)
        act_rng = np.random.default_rng(seed + 1)
        # augment right after each episode (before the next reset), as the training loop does
        episodes = []
        obs, _ = env.reset(seed=seed)
        total = 0
        while total < steps:
            ep: list[Any] = []
            while True:
                a = _random_action(env.action_space, act_rng)
                nxt, r, term, trunc, info = env.step(a)
                ep.append(Transition(obs, a, float(r), nxt, bool(term), bool(trunc), info))
                obs = nxt
                total += 1
                if term or trunc:
                    break
            snapshot = [(t.obs.copy(), t.next_obs.copy(), np.copy(t.action), t.reward,
                         dict(t.info)) for t in ep]
            try:
                out = inst.augment(ep, env)
            except Exception as exc:
                raise fail("no crash", f"augment() on a {len(ep)}-step {action_type} episode "
                           f"raised {type(exc).__name__}: {exc}") from exc
            for t, (o, no, a, r, info) in zip(ep, snapshot):
                fail.check(np.array_equal(t.obs, o) and np.array_equal(t.next_obs, no)
                           and np.array_equal(np.asarray(t.action), a) and t.reward == r
                           and dict(t.info).keys() == info.keys(), "input unchanged",
                           "augment() modified the episode's transitions in place")
            out = list(out)
            fail.check(len(out) >= 1, "output", f"augment() returned nothing for a "
                       f"{len(ep)}-step episode")
            _check_outputs(fail, out, ep, env, geom, action_type, allow_other)
            episodes.append(out)
            obs, _ = env.reset()
        fn = inst.sample_transform()
        if fn is not None:
            fail.check(callable(fn), "sample_transform",
                       f"sample_transform() returned {fn!r}, not a function or None")
            flat = [t for ep in episodes for t in ep][:64]
            disc = action_type == "discrete"
            batch = SampleBatch(
                np.stack([t.obs for t in flat]),
                np.array([t.action for t in flat], dtype=np.int64 if disc else np.float32),
                np.array([t.reward for t in flat], dtype=np.float32),
                np.stack([t.next_obs for t in flat]),
                np.array([t.terminated for t in flat], dtype=np.float32))
            keep = SampleBatch(*(None if x is None else x.copy() for x in batch))
            out = fn(batch, rng)
            fail.check(isinstance(out, SampleBatch), "sample_transform",
                       f"the sample transform returned {type(out).__name__}, not a SampleBatch")
            for f_name, a, b in zip(SampleBatch._fields, out, keep):
                if a is None or b is None:  # optional fields (e.g. n-step discounts)
                    fail.check(a is None and b is None, "sample_transform",
                               f"batch field {f_name} appeared or vanished")
                    continue
                fail.check(a.shape == b.shape and a.dtype == b.dtype, "sample_transform",
                           f"batch field {f_name}: {a.dtype} {a.shape} -> {b.dtype} {b.shape}")
            for f_name, a, b in zip(SampleBatch._fields, batch, keep):
                fail.check(np.array_equal(a, b), "sample_transform",
                           f"the sample transform modified the input batch's {f_name} in place")
            if not allow_other:
                for i in range(len(flat)):
                    t = Transition(out.obs[i], _as_action(out.actions[i], disc), float(out.rewards[i]),
                                   out.next_obs[i], bool(out.terminated[i]))
                    b = Transition(keep.obs[i], _as_action(keep.actions[i], disc),
                                   float(keep.rewards[i]), keep.next_obs[i], bool(keep.terminated[i]))
                    fail.check(_same_transition(t, b) or _symmetric_image(t, b, geom),
                               "symmetry", f"sampled row {i} is neither unchanged nor a "
                               "consistent rotation/reflection of state, next state and action")
        env.close()


def _as_action(a: Any, discrete: bool) -> Any:
    return int(a) if discrete else np.asarray(a, dtype=np.float32)


def _random_action(space: Any, rng: np.random.Generator) -> Any:
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        return int(rng.integers(space.n))
    return rng.uniform(space.low, space.high).astype(np.float32)


def _check_outputs(fail: Failer, out: list[Any], episode: list[Any], env: Any, geom: Any,
                   action_type: str, allow_other: bool) -> None:
    """Every output is an original, a consistent relabelling or a consistent symmetry image."""
    for i, t in enumerate(out):
        _well_formed(fail, t, i, env)

    def candidates(t: Any, pool: list[Any]) -> list[Any]:
        key = _pos_key(t)
        return [b for b in pool if _pos_key(b) == key] or pool

    base: list[Any] = list(episode)
    pending: list[tuple[int, Any, bool | None]] = []
    for i, t in enumerate(out):
        if any(_same_transition(t, o) for o in candidates(t, episode)):
            continue
        if any(_symmetric_image(t, o, geom) for o in candidates(t, episode)):
            continue
        rel = _relabelled(t, env)
        if rel:
            base.append(t)
            continue
        pending.append((i, t, rel))
    for i, t, rel in pending:
        cands = candidates(t, base)
        if any(_symmetric_image(t, b, geom) for b in cands):
            continue
        if allow_other:
            continue
        if rel is False:
            raise fail("relabelling", f"output {i} is a goal relabelling (obs = local_view(prev, "
                       f"goal {t.info.get('goal')})) but its next state, reward {t.reward} or "
                       "termination disagrees with env.local_view / env.evaluate_transition")
        obs_matches = [s for b in cands for s in _obs_symmetric_image(t.obs, b.obs)]
        if obs_matches:
            raise fail("symmetry", f"output {i}: state and next state are a rotation/reflection "
                       f"{obs_matches[0]} (flip east-west, quarter turns) of a transition, but the "
                       f"action {t.action!r}, reward or termination does not match it "
                       f"({action_type} actions)")
        raise fail("output", f"output {i} is neither an input transition, a goal relabelling "
                   "consistent with the environment, nor a rotation/reflection of one "
                   "(pass allow_other=True for other kinds of augmentation)")


def _pos_key(t: Any) -> Any:
    info = t.info or {}
    return (tuple(info.get("prev_position", ())), tuple(info.get("position", ())))
