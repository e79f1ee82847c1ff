"""Replay augmentation: the protocol, the :class:`Transition` record and composition.

An *augmentation* turns the transitions of one finished episode into the transitions to
store in the replay buffer (the paper's Algorithm 1 stores after the episode). It may ask
the environment for what it needs through the public interface of the harness
environments (``env.unwrapped``): ``rotate_action``, ``action_directions``,
``local_view``, ``evaluate_transition``, ``goal_in_view``. It is called after the
episode ended and before the next ``reset()``.

An augmentation may instead (or also) transform minibatches when they are *sampled*
(:meth:`Augmentation.sample_transform`): ``d4`` with ``mode="sample"`` stores each
transition once and applies a random symmetry per sampled transition.

Composition ``"a+b"`` (:func:`make_augmentation`) applies every part. Parts run in
*stage* order, not in the order written: goal relabelling (stage 0, e.g. ``her``) before
symmetries (stage 10, e.g. ``sar``, ``d4``), because relabelling needs the real
positions, which rotated copies no longer have. So ``sar+her`` and ``her+sar`` are the same
pipeline: HER relabels, then every original and relabelled transition is rotated.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar, NamedTuple, Protocol, runtime_checkable

import numpy as np

from harness.config import PluginConfig, plugin_param_names
from harness.errors import ConfigError


class Transition(NamedTuple):
    """One environment step, as the training loop records it and augmentations see it.

    ``obs``/``next_obs`` are uint8 channel-first arrays; ``action`` an ``int`` (discrete)
    or a float32 array (continuous); ``info`` the step's info dict (``position``,
    ``prev_position``, ``goal``, ``outcome``...). Augmented copies carry
    ``info["augmented"]`` naming what produced them.
    """

    obs: np.ndarray
    action: Any
    reward: float
    next_obs: np.ndarray
    terminated: bool
    truncated: bool = False
    info: Mapping[str, Any] = {}


class SampleBatch(NamedTuple):
    """A minibatch as numpy arrays (the replay buffer's output, see :mod:`harness.agents.replay`)."""

    obs: np.ndarray  # (B, C, H, W) uint8
    actions: np.ndarray  # (B,) int64 or (B, A) float32
    rewards: np.ndarray  # (B,) float32
    next_obs: np.ndarray  # (B, C, H, W) uint8
    terminated: np.ndarray  # (B,) float32, 1.0 where the episode ended in a terminal state
    discounts: np.ndarray | None = None  # (B,) float32 bootstrap discounts (n-step), or None


SampleTransform = Callable[[SampleBatch, np.random.Generator], SampleBatch]


@runtime_checkable
class Augmentation(Protocol):
    """What every augmentation plugin implements.

    Class attributes: ``name``, ``capabilities = {"action_types": {...}}`` and ``stage``
    (0: relabels goals and needs real positions; 10: geometric symmetry). Constructed with
    keyword parameters only.
    """

    name: ClassVar[str]
    capabilities: ClassVar[dict[str, Any]]
    stage: ClassVar[int]

    def bind(self, env: Any) -> None:
        """Called once before training with the environment (precompute action tables)."""

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        """The transitions to store for ``episode`` (the originals included, if wanted)."""

    def sample_transform(self) -> SampleTransform | None:
        """A function applied to each sampled minibatch, or ``None``."""


class BaseAugmentation:
    """Convenience base: stores the episode unchanged, no sample transform. Parameters: a
    ``Config`` dataclass built in ``__init__`` by ``configure(self, "augmentation", args,
    params)`` (:mod:`harness.config`)."""

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"}}
    stage: ClassVar[int] = 10
    #: the parameters (none here); see :mod:`harness.config`
    Config: ClassVar[type] = PluginConfig

    def bind(self, env: Any) -> None:
        return None

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        return list(episode)

    def sample_transform(self) -> SampleTransform | None:
        return None

    def __repr__(self) -> str:
        return f"<augmentation {self.name}>"


class Composed(BaseAugmentation):
    """Several augmentations applied in stage order (see the module docstring)."""

    def __init__(self, parts: Sequence[Augmentation]):
        self.parts = sorted(parts, key=lambda p: getattr(p, "stage", 10))
        self.name = "+".join(p.name for p in parts)  # type: ignore[misc]
        types = set.intersection(*(set(p.capabilities["action_types"]) for p in parts))
        self.capabilities = {"action_types": types}  # type: ignore[misc]
        self.stage = min(getattr(p, "stage", 10) for p in parts)  # type: ignore[misc]

    def bind(self, env: Any) -> None:
        for p in self.parts:
            p.bind(env)

    def augment(self, episode: Sequence[Transition], env: Any) -> list[Transition]:
        out = list(episode)
        for p in self.parts:
            out = p.augment(out, env)
        return out

    def sample_transform(self) -> SampleTransform | None:
        fns = [f for f in (p.sample_transform() for p in self.parts) if f is not None]
        if not fns:
            return None
        if len(fns) == 1:
            return fns[0]

        def chained(batch: SampleBatch, rng: np.random.Generator) -> SampleBatch:
            for f in fns:
                batch = f(batch, rng)
            return batch

        return chained


def _accepted(cls: type) -> list[str]:
    return plugin_param_names(cls) or []


def augmentation_parts(spec: str, params: Mapping[str, Any] | None = None
                       ) -> dict[str, dict[str, Any]]:
    """The parts of an augmentation spec (``"a+b"``) with the parameters each one gets:
    ``k=4`` reaches the parts that accept ``k``; a prefix selects one part explicitly
    (``{"her.k": 4}``). A parameter no part accepts is a :class:`ConfigError`."""
    from harness.registry import get_registry

    names = [n.strip() for n in spec.split("+") if n.strip()]
    if not names:
        raise ConfigError(f"empty augmentation {spec!r}; use e.g. 'none', 'sar' or 'sar+her'")
    if len(set(names)) != len(names):
        raise ConfigError(f"augmentation {spec!r} names a part twice")
    reg = get_registry()
    classes = {n: reg.get("augmentation", n) for n in names}
    per_part: dict[str, dict[str, Any]] = {n: {} for n in names}
    for key, value in (params or {}).items():
        if "." in key:
            part, _, pname = key.partition(".")
            if part not in classes:
                raise ConfigError(f"parameter {key!r}: {part!r} is not a part of {spec!r}")
            targets = [part]
            if pname not in _accepted(classes[part]):
                raise ConfigError(f"augmentation {part!r} has no parameter {pname!r}; "
                                  f"accepted: {', '.join(_accepted(classes[part])) or '(none)'}")
        else:
            pname = key
            targets = [n for n in names if pname in _accepted(classes[n])]
        if not targets:
            valid = sorted({p for n in names for p in _accepted(classes[n])})
            close = difflib.get_close_matches(pname, valid, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(f"augmentation {spec!r} has no parameter {key!r}; "
                              f"accepted: {', '.join(valid) or '(none)'}{hint}")
        for t in targets:
            per_part[t][pname] = value
    return per_part


def make_augmentation(spec: str | Augmentation | None = "none", **params: Any) -> Augmentation:
    """Build an augmentation from a registry name or a composition ``"a+b"``.

    ``params`` go to the parts that accept them (:func:`augmentation_parts`): ``k=4``
    reaches ``her``; a prefix selects one part explicitly (``**{"her.k": 4}``). A parameter
    no part accepts is a :class:`ConfigError`. An :class:`Augmentation` instance is returned
    as is; ``None`` means ``"none"``.
    """
    from harness.registry import get_registry

    if spec is None:
        spec = "none"
    if not isinstance(spec, str):
        if params:
            raise ConfigError("augmentation parameters given with an augmentation instance")
        return spec
    per_part = augmentation_parts(spec, params)
    reg = get_registry()
    parts = [reg.create("augmentation", n, **p) for n, p in per_part.items()]
    return parts[0] if len(parts) == 1 else Composed(parts)


def check_action_type(aug: Augmentation, action_type: str) -> None:
    """Raise :class:`ConfigError` when ``aug`` cannot transform ``action_type`` actions."""
    types = set(aug.capabilities.get("action_types", ()))
    if action_type not in types:
        raise ConfigError(f"augmentation {aug.name!r} supports {sorted(types)} actions, "
                          f"not {action_type!r}")


# -- geometry shared by sar and d4 ---------------------------------------------------------

#: a symmetry of the square: (reflect east<->west first, then k quarter turns CCW)
Symmetry = tuple[bool, int]


def transform_obs(obs: np.ndarray, sym: Symmetry) -> np.ndarray:
    """``obs`` (..., H, W) under a symmetry: optional left-right flip, then ``np.rot90`` k."""
    flip, k = sym
    out = obs[..., ::-1] if flip else obs
    if k % 4:
        out = np.rot90(out, k, axes=(-2, -1))
    return np.ascontiguousarray(out)


def vector_matrix(sym: Symmetry) -> np.ndarray:
    """2x2 matrix acting on (east, north) vectors, matching :func:`transform_obs`.

    A CCW quarter turn of the image maps (e, n) to (-n, e); the east-west flip maps
    (e, n) to (-e, n).
    """
    flip, k = sym
    m = np.array([[-1.0, 0.0], [0.0, 1.0]]) if flip else np.eye(2)
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    return np.linalg.matrix_power(rot, k % 4) @ m


class ActionGeometry:
    """How actions transform under the symmetries of the square, for one environment.

    Discrete: permutation tables from ``env.unwrapped.rotate_action`` (rotations) and
    ``action_directions`` (reflections). Continuous: 2x2 matrices on (v_east, v_north).
    """

    def __init__(self, env: Any):
        u = getattr(env, "unwrapped", env)
        self.action_type: str = u.action_type
        self._rotate = getattr(u, "rotate_action", None)
        self.tables: dict[Symmetry, np.ndarray] = {}
        self.matrices: dict[Symmetry, np.ndarray] = {}
        syms = [(f, k) for f in (False, True) for k in range(4)]
        if self.action_type == "discrete":
            dirs = np.asarray(u.action_directions, dtype=float)
            n = len(dirs)
            for f, k in syms:
                table = np.empty(n, dtype=np.int64)
                for a in range(n):
                    b = a
                    if f:
                        b = self._match(dirs, dirs[b] * np.array([-1.0, 1.0]))
                    if k and self._rotate is not None:
                        b = int(self._rotate(b, k))
                    elif k:
                        b = self._match(dirs, vector_matrix((False, k)) @ dirs[b])
                    table[a] = b
                self.tables[(f, k)] = table
        else:
            for s in syms:
                self.matrices[s] = vector_matrix(s).astype(np.float32)

    @staticmethod
    def _match(dirs: np.ndarray, v: np.ndarray) -> int:
        err = np.abs(dirs - v).sum(axis=1)
        best = int(np.argmin(err))
        if err[best] > 1e-6 * max(1.0, float(np.abs(v).max())):
            raise ConfigError("the action set is not closed under reflection; "
                              "d4 cannot map its actions")
        return best

    def action(self, action: Any, sym: Symmetry) -> Any:
        if self.action_type == "discrete":
            return int(self.tables[sym][int(action)])
        flip, k = sym
        if not flip and self._rotate is not None:
            return np.asarray(self._rotate(np.asarray(action, dtype=np.float32), k),
                              dtype=np.float32)
        return (self.matrices[sym] @ np.asarray(action, dtype=np.float32)).astype(np.float32)

    def actions(self, actions: np.ndarray, sym: Symmetry) -> np.ndarray:
        """Vectorised over a batch (uses the tables/matrices only)."""
        if self.action_type == "discrete":
            return self.tables[sym][actions]
        return (actions @ self.matrices[sym].T).astype(np.float32)


def transform_transition(t: Transition, sym: Symmetry, geom: ActionGeometry,
                         tag: str) -> Transition:
    """``t`` with state, next state and action under ``sym``."""
    info = dict(t.info)
    prev = info.get("augmented")
    info["augmented"] = f"{prev}+{tag}" if prev else tag
    info["symmetry"] = sym
    return Transition(transform_obs(t.obs, sym), geom.action(t.action, sym), t.reward,
                      transform_obs(t.next_obs, sym), t.terminated, t.truncated, info)
