"""Agent configuration: documented hyper-parameters, their parsing and checks, and presets.

An agent's ``Config`` is a dataclass of :func:`hp` fields (a default and a doc string);
:func:`build_config` parses overrides from YAML / CLI into it (unknown names and wrong
types are :class:`~harness.errors.ConfigError`), :func:`check_range` / :func:`check_choice`
check values — the one configuration style of every plugin kind, from :mod:`harness.config`. Presets are per-map-family tables over the ``Config`` defaults
(:data:`HyperparameterTable`, :func:`preset_values`). Import these from :mod:`harness.agents`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.agents.spec import EnvSpec
from harness.config import build_config as _build_config
from harness.config import check_choice
from harness.errors import ConfigError

__all__ = [
    "CENTRE_CHOICES", "DEFAULT_PRESET", "FAMILIES", "PRESET_ALIASES", "AgentConfig",
    "HyperparameterTable", "build_config", "env_family", "preset_names", "preset_values",
    "resolve_config", "view_centre",
]

# -- hyper-parameters (the one configuration style of harness.config) ----------------------

def build_config(config_cls: type, overrides: Mapping[str, Any], owner: str) -> Any:
    """``config_cls(**overrides)`` with a :class:`ConfigError` naming unknown or bad
    hyper-parameters (:func:`harness.config.build_config`; the config's own errors name the
    agent themselves)."""
    return _build_config(config_cls, overrides, owner, noun="hyper-parameter", name_errors=False)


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


def view_planes(spec: EnvSpec, on: bool, owner: str = "agent") -> tuple[int, ...]:
    """The pixel values that get a binary input plane (:class:`harness.agents.nets.ValuePlanes`):
    walls / land (``spec.pad_value``) and the goal (``spec.goal_value``), or none."""
    if not on:
        return ()
    if spec.goal_channel != 0:
        raise ConfigError(f"{owner}: value_planes=True reads the goal from channel 0, but this "
                          f"view has it in channel {spec.goal_channel}; set value_planes=False")
    return spec.pad_value, spec.goal_value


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


def resolve_config(agent_cls: type, family: str, params: Mapping[str, Any], owner: str) -> tuple[str, Any]:
    """``(preset name, Config)`` an agent of ``agent_cls`` built for ``family`` resolves
    ``params`` to: Config defaults < the preset's row for the family < ``params`` (its
    ``preset`` key picks the preset, default :data:`DEFAULT_PRESET`). Bad values are a
    :class:`ConfigError` naming ``owner``."""
    hyper = dict(params)
    preset, base = preset_values(agent_cls, hyper.pop("preset", DEFAULT_PRESET), family)
    return preset, build_config(agent_cls.Config, {**base, **hyper}, owner)
