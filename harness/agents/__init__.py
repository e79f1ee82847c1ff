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

This module is the one to import from; the code lives in :mod:`harness.agents.spec` (the
protocol, :class:`EnvSpec`), :mod:`harness.agents.config` (hyper-parameters, checks,
presets), :mod:`harness.agents.torch_settings` (threads, precision, denormals, seeding) and
:mod:`harness.agents.base` (:class:`BaseAgent` over :class:`AgentDefaults`, checkpoints) and
:mod:`harness.agents.off_policy` (:class:`OffPolicyAgent` and :class:`OffPolicyConfig`, the
bases of dqn and td3, and :class:`ReplayBufferSamples`; loaded on first use: it imports torch); the factory
(:func:`make_agent`) is here.
"""

from __future__ import annotations

import importlib
from typing import Any

from harness.agents.base import (
    CHECKPOINT_FORMAT,
    CHECKPOINT_VERSION,
    AgentDefaults,
    BaseAgent,
    load_checkpoint,
    save_checkpoint,
)
from harness.agents.config import (
    CENTRE_CHOICES,
    DEFAULT_PRESET,
    FAMILIES,
    PRESET_ALIASES,
    AgentConfig,
    HyperparameterTable,
    build_config,
    env_family,
    preset_names,
    preset_values,
    resolve_config,
    view_centre,
    view_planes,
)
from harness.agents.spec import (
    DEFAULT_GOAL_VALUE,
    DEFAULT_PAD_VALUE,
    Agent,
    EnvSpec,
    action_type_of,
)
from harness.agents.torch_settings import (
    DEVICE_CHOICES,
    PRECISIONS,
    FlushDenormals,
    autocast,
    check_device,
    configure_torch,
    cpu_flags,
    cpu_has_fast_bf16,
    denormals_flushed,
    linear_schedule,
    resolve_device,
    resolve_precision,
    seeded_torch,
    store_target_in,
    to_device,
)
from harness.augment import SampleTransform, Transition
from harness.config import check_choice, check_range, config_fields, config_params, hp

__all__ = [
    # protocol and environment description (harness.agents.spec)
    "Agent", "EnvSpec", "action_type_of", "DEFAULT_GOAL_VALUE", "DEFAULT_PAD_VALUE",
    # configuration (harness.agents.config)
    "AgentConfig", "hp", "build_config", "config_fields", "check_range", "check_choice",
    "CENTRE_CHOICES", "view_centre", "view_planes", "FAMILIES", "DEFAULT_PRESET", "PRESET_ALIASES",
    "HyperparameterTable", "env_family", "preset_names", "preset_values", "resolve_config",
    # torch settings (harness.agents.torch_settings)
    "linear_schedule", "cpu_flags", "cpu_has_fast_bf16", "PRECISIONS", "resolve_precision",
    "autocast", "store_target_in", "configure_torch", "denormals_flushed", "FlushDenormals",
    "seeded_torch",
    "DEVICE_CHOICES", "check_device", "resolve_device", "to_device",
    # base class and checkpoints (harness.agents.base)
    "BaseAgent", "AgentDefaults", "save_checkpoint", "load_checkpoint", "CHECKPOINT_FORMAT",
    "CHECKPOINT_VERSION",
    # the off-policy base class (harness.agents.off_policy, loaded on first use)
    "OffPolicyAgent", "OffPolicyConfig", "ReplayBufferSamples",
    # the factory (here)
    "make_agent", "agent_hyperparameters", "agent_presets",
    # re-exported from harness.augment, as before
    "SampleTransform", "Transition",
]


#: names loaded on first use, so that importing this package does not import torch
_LAZY = {name: "harness.agents.off_policy"
         for name in ("OffPolicyAgent", "OffPolicyConfig", "ReplayBufferSamples")}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'harness.agents' has no attribute {name!r}")


# -- construction ---------------------------------------------------------------------------

def make_agent(name: str, env: Any, seed: int = 0, **hyperparams: Any) -> Agent:
    """The registry's agent ``name`` built for ``env``'s spaces and geometry."""
    from harness.registry import get_registry

    return get_registry().create("agent", name, observation_space=env.observation_space,
                                 action_space=env.action_space, seed=seed,
                                 env_spec=EnvSpec.from_env(env), **hyperparams)


def agent_hyperparameters(agent_cls: type) -> list[dict[str, Any]]:
    """Name, default and type of every hyper-parameter of an agent class (for docs/CLI)."""
    return config_params(getattr(agent_cls, "Config", AgentConfig))


def agent_presets(agent_cls: type) -> dict[str, dict[str, dict[str, Any]]]:
    """Every preset's resolved hyper-parameters per map family (``harness list
    --hyperparameters``): ``{preset: {family: {name: value}}}`` with the Config defaults
    filled in. Presets without a table entry for a family give the Config defaults."""
    base = {h["name"]: h["default"] for h in agent_hyperparameters(agent_cls)}
    return {p: {fam: {**base, **preset_values(agent_cls, p, fam)[1]} for fam in FAMILIES}
            for p in preset_names(agent_cls)}
