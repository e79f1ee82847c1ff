"""Agent configuration: documented hyper-parameters, their parsing and checks, and presets.

An agent's ``Config`` is a dataclass of :func:`hp` fields (a default and a doc string);
:func:`build_config` parses overrides from YAML / CLI into it (unknown names and wrong
types are :class:`~harness.errors.ConfigError`), :func:`check_range` / :func:`check_choice`
check values. Presets are per-map-family tables over the ``Config`` defaults
(:data:`HyperparameterTable`, :func:`preset_values`). Import these from :mod:`harness.agent`.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.agent_spec import EnvSpec
from harness.errors import ConfigError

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
