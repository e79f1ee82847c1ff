"""The agents' base class and checkpoint files.

:class:`BaseAgent` does the common plumbing (config parsing, action-type check, RNG,
checkpoints) over :class:`AgentDefaults` (the protocol's do-nothing methods);
:func:`save_checkpoint` / :func:`load_checkpoint` write and read plain state dicts
(``torch.load(weights_only=True)``). Import these from :mod:`harness.agents`.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import io
import pickle
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from harness.agents.config import (
    AgentConfig,
    HyperparameterTable,
    env_family,
    resolve_config,
)
from harness.agents.spec import EnvSpec, action_type_of
from harness.augment import SampleTransform, Transition
from harness.errors import CheckpointError, ConfigError

CHECKPOINT_FORMAT = "vessel-harness-agent"
CHECKPOINT_VERSION = 1


# -- the base classes ----------------------------------------------------------------------

class AgentDefaults:
    """The :class:`~harness.agents.Agent` protocol's defaults for what an agent need not do:
    ``begin_episode``, ``observe`` and ``update`` do nothing (``update`` returns ``{}``),
    ``set_progress`` keeps the fraction (clipped to [0, 1]) in ``progress``. The base of
    :class:`BaseAgent`, and of wrappers that only act (``harness.integrations.sb3.SB3Agent``).
    """

    progress: float = 0.0
    sample_transform: SampleTransform | None = None

    def begin_episode(self) -> None:
        return None

    def observe(self, transitions: Sequence[Transition]) -> None:
        return None

    def update(self) -> dict[str, float]:
        return {}

    def set_progress(self, fraction: float) -> None:
        self.progress = float(min(max(fraction, 0.0), 1.0))


class BaseAgent(AgentDefaults):
    """Common plumbing: config parsing, action-type check, RNG, checkpoint files.

    Subclasses set ``name``, ``capabilities``, ``Config`` and implement :meth:`act`, and
    for learning agents :meth:`observe`, :meth:`update`, :meth:`_state` and
    :meth:`_load_state`.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete"}, "learns": False}
    Config: ClassVar[type] = AgentConfig

    #: rl-baselines3-zoo style table of hyper-parameters per preset and map family, over the
    #: ``Config`` defaults (see :func:`preset_values`); ``{}``: the Config defaults everywhere
    hyperparameter_table: ClassVar[HyperparameterTable] = {}

    def __init__(self, observation_space: Any, action_space: Any, seed: int = 0,
                 env_spec: EnvSpec | None = None, **hyperparams: Any):
        self.owner = f"agent {self.name!r}"
        self.observation_space = observation_space
        self.action_space = action_space
        self.obs_shape = tuple(int(s) for s in observation_space.shape)
        #: the map family the agent is built for ("grid" or "nav", :func:`env_family`)
        self.family = env_family(self.obs_shape, env_spec)
        #: the preset actually used ("default", "paper", ...); ``config`` holds the resolved
        #: values: Config defaults < the preset's values for the family < ``hyperparams``
        self.preset, self.config = resolve_config(type(self), self.family, hyperparams, self.owner)
        self._update_carry = max(0.0, 1.0 - float(getattr(self.config, "update_ratio", 1.0)))
        self.action_type = action_type_of(action_space)
        if self.action_type not in self.capabilities["action_types"]:
            raise ConfigError(f"{self.owner} supports {'/'.join(sorted(self.capabilities['action_types']))} "
                              f"actions, not {self.action_type}; pick another agent or action type")
        if env_spec is not None and env_spec.action_type != self.action_type:
            raise ConfigError(f"{self.owner}: env_spec says {env_spec.action_type} actions but the "
                              f"action space is {self.action_type}")
        self.env_spec = env_spec or EnvSpec(self.action_type)
        if self.action_type == "discrete":
            self.n_actions = int(action_space.n)
            self.action_dim = 0
        else:
            self.n_actions = 0
            self.action_dim = int(np.prod(action_space.shape))
            self.action_low = np.asarray(action_space.low, dtype=np.float32)
            self.action_high = np.asarray(action_space.high, dtype=np.float32)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.progress = 0.0
        self.sample_transform: SampleTransform | None = None

    # -- protocol (the rest: AgentDefaults) -------------------------------------------------
    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        raise NotImplementedError

    def random_action(self) -> Any:
        if self.action_type == "discrete":
            return int(self.rng.integers(self.n_actions))
        return self.rng.uniform(self.action_low, self.action_high).astype(np.float32)

    # -- checkpoints --------------------------------------------------------------------------
    def _state(self) -> dict[str, Any]:
        """Subclass state: module and optimizer state dicts, counters."""
        return {}

    def _load_state(self, state: Mapping[str, Any]) -> None:
        return None

    def state_dict(self) -> dict[str, Any]:
        return {
            "format": CHECKPOINT_FORMAT,
            "version": CHECKPOINT_VERSION,
            "agent": self.name,
            "obs_shape": list(self.obs_shape),
            "action_type": self.action_type,
            "n_actions": self.n_actions,
            "action_dim": self.action_dim,
            "config": dataclasses.asdict(self.config),
            "preset": self.preset,
            "family": self.family,
            "progress": self.progress,
            "update_carry": self._update_carry,
            "rng": _rng_state(self.rng),
            # nn.Module / optimizer state dicts hold references to the live tensors: copy them
            "state": copy.deepcopy(self._state()),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        if not isinstance(state, Mapping) or state.get("format") != CHECKPOINT_FORMAT:
            raise CheckpointError("not a vessel-harness agent checkpoint (no 'format' marker); "
                                  "save it with agent.save()")
        if state.get("agent") != self.name:
            raise CheckpointError(f"checkpoint is for agent {state.get('agent')!r}, not {self.name!r}")
        for key, mine in (("obs_shape", list(self.obs_shape)), ("action_type", self.action_type),
                          ("n_actions", self.n_actions), ("action_dim", self.action_dim)):
            theirs = state.get(key)
            if theirs != mine:
                raise CheckpointError(f"checkpoint does not fit this agent: {key} is {theirs!r} "
                                      f"in the checkpoint but {mine!r} here; build the agent for "
                                      "the same environment")
        try:
            self._load_state(state["state"])
        except CheckpointError:
            raise
        except (RuntimeError, KeyError, ValueError, TypeError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise CheckpointError(f"checkpoint does not fit {self.owner}: {first}") from None
        self.progress = float(state.get("progress", 0.0))
        self._update_carry = float(state.get("update_carry", self._update_carry))
        if "rng" in state:
            _set_rng_state(self.rng, state["rng"])

    def save(self, path: str | Path) -> None:
        """Write :meth:`state_dict` with ``torch.save`` (atomically)."""
        save_checkpoint(self.state_dict(), path)

    def load(self, path: str | Path) -> None:
        """Read a checkpoint written by :meth:`save` (``weights_only=True``)."""
        self.load_state_dict(load_checkpoint(path))

    def __repr__(self) -> str:
        return f"<agent {self.name} {self.action_type} obs={self.obs_shape}>"


def _rng_state(rng: np.random.Generator) -> dict[str, Any]:
    st = rng.bit_generator.state
    return {"bit_generator": st["bit_generator"], "state": {k: int(v) for k, v in st["state"].items()},
            "has_uint32": int(st["has_uint32"]), "uinteger": int(st["uinteger"])}


def _set_rng_state(rng: np.random.Generator, st: Mapping[str, Any]) -> None:
    with contextlib.suppress(Exception):
        rng.bit_generator.state = {"bit_generator": st["bit_generator"], "state": dict(st["state"]),
                                   "has_uint32": st["has_uint32"], "uinteger": st["uinteger"]}


def save_checkpoint(state: Mapping[str, Any], path: str | Path) -> None:
    import torch

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    torch.save(dict(state), buf)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(buf.getvalue())
    tmp.replace(path)


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """``torch.load(weights_only=True)`` with one-line :class:`CheckpointError` messages."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        detail = str(exc).strip().splitlines()
        reason = next((ln.strip() for ln in detail if "GLOBAL" in ln or "Unsupported" in ln),
                      detail[0] if detail else "")
        raise CheckpointError(f"refusing to load {path}: it holds pickled objects other than "
                              f"tensors and plain values ({reason[:200]}); only plain state "
                              "dicts written by agent.save() are accepted") from None
    except (EOFError, zipfile.BadZipFile, RuntimeError, OSError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(f"cannot read checkpoint {path}: truncated or not a torch file "
                              f"({first[:200]})") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"checkpoint {path} holds a {type(data).__name__}, not a state dict")
    return data
