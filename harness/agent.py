"""The agent protocol every agent plugin implements, and helpers for writing one.

An agent is constructed as::

    AgentClass(observation_space, action_space, seed=0, env_spec=None, **hyperparams)

(:func:`make_agent` does this from an environment and a registry name). ``hyperparams``
are the fields of the agent's ``Config`` dataclass; an unknown name is a
:class:`~harness.errors.ConfigError` listing the valid ones. The training loop
(:mod:`harness.training`) drives an agent only through :class:`Agent`:

* ``act(obs, explore)`` — one action for one uint8 observation;
* ``begin_episode()`` — an episode starts (reset exploration noise);
* ``observe(transitions)`` — store the (augmented) transitions of a finished episode;
* ``update()`` — one gradient step (a no-op returning ``{}`` until there is enough data);
* ``set_progress(fraction)`` — the fraction of all training plans done (drives epsilon);
* ``state_dict()`` / ``load_state_dict()``, ``save(path)`` / ``load(path)`` — checkpoints
  are plain dicts of tensors and primitives (``torch.save``), read with
  ``torch.load(weights_only=True)``;
* ``sample_transform`` — an attribute the training loop sets from the augmentation (a
  function applied to each sampled minibatch; ``None`` for most).

Class attributes: ``name``, ``capabilities = {"action_types": {...}, "learns": bool}``
and ``Config`` (a dataclass of hyper-parameters with documented defaults).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import difflib
import functools
import io
import pickle
import typing
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from harness.augment import SampleTransform, Transition
from harness.errors import CheckpointError, ConfigError

CHECKPOINT_FORMAT = "vessel-harness-agent"
CHECKPOINT_VERSION = 1

#: pixel value of the intermediate goal in the observation when the env does not say
DEFAULT_GOAL_VALUE = 255
#: pixel value of land / walls (what lies outside the field) when the env does not say
DEFAULT_PAD_VALUE = 128


@runtime_checkable
class Agent(Protocol):
    """The protocol the training loop and the suite runner rely on (see the module docstring)."""

    name: ClassVar[str]
    capabilities: ClassVar[dict[str, Any]]
    sample_transform: SampleTransform | None

    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        """The action for ``obs`` (an int, or a float32 array in [-1, 1] for continuous)."""

    def begin_episode(self) -> None:
        """Called by the training loop at every ``env.reset()``."""

    def observe(self, transitions: Sequence[Transition]) -> None:
        """Store transitions (the augmentation's output for one finished episode)."""

    def update(self) -> dict[str, float]:
        """One learning step; returns metrics (``{}`` when it did nothing)."""

    def set_progress(self, fraction: float) -> None:
        """Fraction in [0, 1] of the whole training run done (plans), for schedules."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to restore the agent: tensors and plain values only.

        A snapshot: later training must not change it (the runner keeps the best batch's
        ``state_dict()`` in memory and restores it after the last batch)."""

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore from :meth:`state_dict`; a mismatch raises :class:`CheckpointError`."""

    def save(self, path: str | Path) -> None: ...

    def load(self, path: str | Path) -> None: ...


# -- environment description --------------------------------------------------------------

@dataclass(frozen=True)
class EnvSpec:
    """What an agent may know about the environment beyond its spaces.

    ``action_directions``: (n_actions, 2) (east, north) per discrete action, ``None`` for
    continuous. ``goal_value``/``goal_channel``: the goal's pixel value and channel in the
    observation. ``agent_value``: the agent's pixel value when the view is not centred on
    the agent (GridWorld), else ``None`` (the agent is the centre pixel). ``pad_value``: the
    value of land / walls, used to pad re-centred views.

    :meth:`from_env` reads attributes ``goal_value``, ``goal_channel``, ``agent_value`` and
    ``wall_value`` of ``env.unwrapped`` when present, else the module constants
    ``GOAL``/``TARGET``, ``AGENT`` and ``WALL``/``LAND`` of the environment's module, else
    the defaults (255, channel 0 or 2 for a ``view_channels="layers"`` view, agent at the
    centre, 128).
    """

    action_type: str
    action_directions: np.ndarray | None = None
    goal_value: int = DEFAULT_GOAL_VALUE
    agent_value: int | None = None
    goal_channel: int = 0
    pad_value: int = DEFAULT_PAD_VALUE

    @classmethod
    def from_env(cls, env: Any) -> EnvSpec:
        import sys

        u = getattr(env, "unwrapped", env)
        mod = sys.modules.get(type(u).__module__)
        action_type = getattr(u, "action_type", None) or action_type_of(env.action_space)
        dirs = getattr(u, "action_directions", None)
        goal = _first(getattr(u, "goal_value", None), getattr(mod, "GOAL", None),
                      getattr(mod, "TARGET", None), DEFAULT_GOAL_VALUE)
        agent = _first(getattr(u, "agent_value", None), getattr(mod, "AGENT", None))
        pad = _first(getattr(u, "wall_value", None), getattr(mod, "WALL", None),
                     getattr(mod, "LAND", None), DEFAULT_PAD_VALUE)
        channel = _first(getattr(u, "goal_channel", None),
                         2 if getattr(u, "view_channels", "single") == "layers" else 0)
        return cls(action_type=action_type,
                   action_directions=None if dirs is None else np.asarray(dirs, dtype=float),
                   goal_value=int(goal), agent_value=_opt_int(agent), goal_channel=int(channel),
                   pad_value=int(pad))


def _first(*values: Any) -> Any:
    return next((v for v in values if isinstance(v, (int, np.integer)) and not isinstance(v, bool)),
                None)


def _opt_int(v: Any) -> int | None:
    return None if v is None else int(v)


def action_type_of(action_space: Any) -> str:
    """``"discrete"`` for a Discrete space, ``"continuous"`` for a Box."""
    from gymnasium import spaces

    if isinstance(action_space, spaces.Discrete):
        return "discrete"
    if isinstance(action_space, spaces.Box):
        return "continuous"
    raise ConfigError(f"unsupported action space {action_space}; agents take Discrete or Box")


# -- hyper-parameters ---------------------------------------------------------------------

def config_fields(config_cls: type) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(config_cls) if f.init]


def _coerce(name: str, value: Any, annotation: Any, owner: str) -> Any:
    """Light type checking for values from YAML/CLI: ints for floats, lists for tuples."""
    ann = annotation if not isinstance(annotation, str) else annotation
    text = str(ann)
    origin = typing.get_origin(ann)
    if ann is bool or text == "bool":
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{owner}: {name} must be true or false, got {value!r}")
    if ann is float or text == "float":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ConfigError(f"{owner}: {name} must be a number, got {value!r}")
    if ann is int or text == "int":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise ConfigError(f"{owner}: {name} must be an integer, got {value!r}")
        return int(value)
    if ann is str or text == "str":
        if not isinstance(value, str):
            raise ConfigError(f"{owner}: {name} must be a string, got {value!r}")
        return value
    if origin is tuple or text.startswith("tuple"):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{owner}: {name} must be a list, got {value!r}")
        return tuple(value)
    return value


def build_config(config_cls: type, overrides: Mapping[str, Any], owner: str) -> Any:
    """``config_cls(**overrides)`` with a :class:`ConfigError` naming unknown or bad fields."""
    fields = {f.name: f for f in config_fields(config_cls)}
    unknown = [k for k in overrides if k not in fields]
    if unknown:
        hints = []
        for k in unknown:
            close = difflib.get_close_matches(k, list(fields), n=1)
            if close:
                hints.append(f"{close[0]!r}" + (f" for {k!r}" if len(unknown) > 1 else ""))
        hint = f"; did you mean {', '.join(hints)}?" if hints else ""
        raise ConfigError(f"{owner} has no hyper-parameter {', '.join(map(repr, unknown))}; "
                          f"valid: {', '.join(fields) or '(none)'}{hint}")
    hints_map = typing.get_type_hints(config_cls)
    values = {k: _coerce(k, v, hints_map.get(k, Any), owner) for k, v in overrides.items()}
    try:
        return config_cls(**values)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{owner}: {exc}") from None


def check_choice(owner: str, name: str, value: Any, choices: Sequence[Any]) -> None:
    if value not in choices:
        raise ConfigError(f"{owner}: {name} must be one of {', '.join(map(str, choices))}, "
                          f"got {value!r}")


def check_range(owner: str, name: str, value: float, lo: float | None = None,
                hi: float | None = None, *, lo_open: bool = False) -> None:
    bad = (lo is not None and (value <= lo if lo_open else value < lo)) or \
        (hi is not None and value > hi)
    if bad:
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        br = "(" if lo_open else "["
        raise ConfigError(f"{owner}: {name} must be in {br}{lo_s}, {hi_s}], got {value}")


def hp(default: Any, doc: str) -> Any:
    """A documented hyper-parameter: ``lr: float = hp(2.5e-4, "RMSprop learning rate")``."""
    if isinstance(default, (list, dict, set)):
        return dataclasses.field(default_factory=lambda: type(default)(default),
                                 metadata={"doc": doc})
    return dataclasses.field(default=default, metadata={"doc": doc})


@dataclass
class AgentConfig:
    """Base of agent configs (no fields)."""


CENTRE_CHOICES = ("auto", "on", "off")


def view_centre(spec: EnvSpec, mode: str, owner: str = "agent") -> tuple[int, int] | None:
    """``(agent_value, pad_value)`` when views should be re-centred on the agent, else None.

    ``"auto"``: when the observation is not agent-centred (``spec.agent_value`` is set).
    """
    check_choice(owner, "centre_view", mode, CENTRE_CHOICES)
    if mode == "off" or (mode == "auto" and spec.agent_value is None):
        return None
    if spec.agent_value is None:
        raise ConfigError(f"{owner}: centre_view='on' needs an environment whose observation "
                          "shows the agent as a pixel value (EnvSpec.agent_value)")
    return spec.agent_value, spec.pad_value


# -- presets: per-family hyper-parameter tables ------------------------------------------

#: map families an agent may be built for: ``grid`` (GridWorld-v0, the 10 x 10 toy maps: the
#: observation is the whole grid, not centred on the agent) and ``nav`` (VesselNav-v0 and the
#: multi-vessel env on real maps: an agent-centred local view)
FAMILIES = ("grid", "nav")
#: the preset a suite gets without ``preset``; ``"auto"`` is another name for it
DEFAULT_PRESET = "default"
PRESET_ALIASES = {"auto": DEFAULT_PRESET}

#: a hyper-parameter table: preset name -> family -> values over the ``Config`` defaults
HyperparameterTable = dict[str, dict[str, dict[str, Any]]]


def env_family(obs_shape: Sequence[int], spec: EnvSpec | None) -> str:
    """``"grid"`` or ``"nav"``: the map family an agent is built for.

    ``grid`` when the observation is not centred on the agent (``spec.agent_value`` is set:
    the GridWorld shows the whole grid with the agent as a pixel value) or is smaller than
    26 pixels (too small for the paper CNN); ``nav`` otherwise (VesselNav's local view)."""
    shape = tuple(int(s) for s in obs_shape)
    small = len(shape) >= 2 and min(shape[-2:]) < 26
    return "grid" if (spec is not None and spec.agent_value is not None) or small else "nav"


def preset_names(agent_cls: type) -> list[str]:
    """The presets an agent class offers (``default`` always; ``auto`` is an alias of it)."""
    table: HyperparameterTable = getattr(agent_cls, "hyperparameter_table", {}) or {}
    return [DEFAULT_PRESET, *(n for n in table if n != DEFAULT_PRESET)]


def preset_values(agent_cls: type, preset: str, family: str) -> tuple[str, dict[str, Any]]:
    """``(preset name, values over the Config defaults)`` of ``preset`` for ``family``.

    A preset without an entry for the family (or an agent without a table) adds nothing:
    the ``Config`` defaults apply. An unknown preset is a :class:`ConfigError`."""
    owner = f"agent {getattr(agent_cls, 'name', agent_cls.__name__)!r}"
    if not isinstance(preset, str):
        raise ConfigError(f"{owner}: preset must be a string, got {preset!r}")
    name = PRESET_ALIASES.get(preset, preset)
    names = preset_names(agent_cls)
    if name not in names:
        raise ConfigError(f"{owner} has no preset {preset!r}; valid: {', '.join(names)} "
                          f"(and 'auto' = '{DEFAULT_PRESET}')")
    table: HyperparameterTable = getattr(agent_cls, "hyperparameter_table", {}) or {}
    return name, dict(table.get(name, {}).get(family, {}))


# -- schedules, precision, seeding ------------------------------------------------------

def linear_schedule(start: float, end: float, fraction: float, progress: float) -> float:
    """``start`` -> ``end`` linearly over the first ``fraction`` of training, then ``end``."""
    if fraction <= 0:
        return end
    t = min(max(progress / fraction, 0.0), 1.0)
    return start + t * (end - start)


@functools.cache
def cpu_flags() -> frozenset[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        if line.startswith("flags"):
            return frozenset(line.split(":", 1)[1].split())
    return frozenset()


def cpu_has_fast_bf16() -> bool:
    """True when the CPU has AMX-BF16 or AVX512-BF16 (bf16 autocast then pays off)."""
    flags = cpu_flags()
    return "amx_bf16" in flags or "avx512_bf16" in flags


PRECISIONS = ("fp32", "bf16", "auto")


def resolve_precision(precision: str) -> str:
    """``"fp32"`` or ``"bf16"``; ``"auto"`` is bf16 where the CPU has fast bf16."""
    if precision not in PRECISIONS:
        raise ConfigError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    if precision == "auto":
        return "bf16" if cpu_has_fast_bf16() else "fp32"
    return precision


def autocast(precision: str) -> contextlib.AbstractContextManager:
    """bf16 autocast on the CPU for ``"bf16"``, nothing for ``"fp32"``."""
    import torch

    if precision == "bf16":
        return torch.autocast("cpu", dtype=torch.bfloat16)
    return contextlib.nullcontext()


#: set by :func:`configure_torch` when denormals are flushed for the whole process
_process_flush = False


def configure_torch(num_threads: int | None = None, flush_denormal: bool = False) -> None:
    """Process-wide torch settings for CPU training (``num_threads``: intra-op threads,
    ``None`` leaves it; ``flush_denormal``: flush denormal floats to zero for the whole
    process, which also changes numpy's arithmetic — the built-in agents otherwise flush only
    inside their own calls, see :func:`denormals_flushed`). Call it before torch's first
    parallel operation so that its worker threads inherit the setting."""
    global _process_flush
    import torch

    if flush_denormal:
        torch.set_flush_denormal(True)
        _process_flush = True
    if num_threads is not None:
        torch.set_num_threads(int(num_threads))


@contextlib.contextmanager
def denormals_flushed(enabled: bool = True) -> Iterator[None]:
    """Flush denormal floats to zero inside the block (``torch.set_flush_denormal``), then
    turn it off again (the process default; torch has no getter to restore anything else).

    Why: after a few hundred updates the L2 term fills the dense weights with subnormal
    floats, and CPU arithmetic on them is slow (an update became ~5x slower, a GridWorld
    forward pass 0.7 -> 14 ms). Nothing that matters numerically is lost (|x| < 1.2e-38).
    Scoped rather than process-wide so that numpy and other code outside the agent keep
    IEEE semantics (hypothesis, for one, refuses to run under flush-to-zero). A no-op when
    :func:`configure_torch` flushes for the whole process (it must not switch that off).
    """
    if not enabled or _process_flush:
        yield
        return
    import torch

    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


class FlushDenormals:
    """Mixin for torch agents: runs ``_act``/``_update`` under :func:`denormals_flushed`
    when the config's ``flush_denormal`` is true (subclasses implement ``_act``/``_update``)."""

    def act(self, obs: Any, explore: bool = False) -> Any:
        with denormals_flushed(self.config.flush_denormal):
            return self._act(obs, explore)

    def update(self) -> dict[str, float]:
        # ``update_ratio`` (a hyper-parameter of the built-in agents): gradient steps per
        # update() call of the training loop, fractions carried over. Below 1 some calls
        # return {} (the loop does not count them); above 1 a call makes several steps and
        # says how many in "gradient_steps" (harness.training counts those)
        ratio = float(getattr(self.config, "update_ratio", 1.0))
        self._update_carry += ratio
        n = int(self._update_carry + 1e-9)
        if n < 1:
            return {}
        self._update_carry -= n
        metrics: dict[str, float] = {}
        with denormals_flushed(self.config.flush_denormal):
            for _ in range(n):
                metrics = self._update() or metrics
        if metrics and n > 1:
            metrics = {**metrics, "gradient_steps": float(n)}
        return metrics


@contextlib.contextmanager
def seeded_torch(seed: int) -> Iterator[None]:
    """Run a block (network construction) with torch's global RNG seeded, then restore it."""
    import torch

    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        yield


# -- the base class ------------------------------------------------------------------------

class BaseAgent:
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
        hyperparams = dict(hyperparams)
        #: the map family the agent is built for ("grid" or "nav", :func:`env_family`)
        self.family = env_family(self.obs_shape, env_spec)
        #: the preset actually used ("default", "paper", ...); ``config`` holds the resolved
        #: values: Config defaults < the preset's values for the family < ``hyperparams``
        self.preset, base = preset_values(type(self), hyperparams.pop("preset", DEFAULT_PRESET),
                                          self.family)
        self.config = build_config(self.Config, {**base, **hyperparams}, self.owner)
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

    # -- protocol defaults -----------------------------------------------------------------
    def act(self, obs: np.ndarray, explore: bool = False) -> Any:
        raise NotImplementedError

    def begin_episode(self) -> None:
        return None

    def observe(self, transitions: Sequence[Transition]) -> None:
        return None

    def update(self) -> dict[str, float]:
        return {}

    def set_progress(self, fraction: float) -> None:
        self.progress = float(min(max(fraction, 0.0), 1.0))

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


# -- construction ---------------------------------------------------------------------------

def make_agent(name: str, env: Any, seed: int = 0, **hyperparams: Any) -> Agent:
    """The registry's agent ``name`` built for ``env``'s spaces and geometry."""
    from harness.registry import get_registry

    return get_registry().create("agent", name, observation_space=env.observation_space,
                                 action_space=env.action_space, seed=seed,
                                 env_spec=EnvSpec.from_env(env), **hyperparams)


def agent_hyperparameters(agent_cls: type) -> list[dict[str, Any]]:
    """Name, default and type of every hyper-parameter of an agent class (for docs/CLI)."""
    cfg = getattr(agent_cls, "Config", AgentConfig)
    out = []
    for f in config_fields(cfg):
        default = f.default if f.default is not dataclasses.MISSING else (
            f.default_factory() if f.default_factory is not dataclasses.MISSING else None)  # type: ignore[misc]
        out.append({"name": f.name, "default": default, "type": str(f.type),
                    "doc": f.metadata.get("doc", "")})
    return out


def agent_presets(agent_cls: type) -> dict[str, dict[str, dict[str, Any]]]:
    """Every preset's resolved hyper-parameters per map family (``harness list
    --hyperparameters``): ``{preset: {family: {name: value}}}`` with the Config defaults
    filled in. Presets without a table entry for a family give the Config defaults."""
    base = {h["name"]: h["default"] for h in agent_hyperparameters(agent_cls)}
    return {p: {fam: {**base, **preset_values(agent_cls, p, fam)[1]} for fam in FAMILIES}
            for p in preset_names(agent_cls)}
