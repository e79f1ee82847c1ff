"""One way to configure a plugin: a documented dataclass, built and checked from overrides.

Every configurable plugin (agent, planner, simplifier, map, augmentation) and the grid-world
env's settings declare their parameters the same way::

    @dataclass
    class RdpConfig(PluginConfig):
        tolerance: float = hp(0.001, "degrees: points closer to the chord are dropped (>= 0)")

        def __post_init__(self) -> None:
            self.tolerance = check_number("tolerance", self.tolerance, low=0.0, strict=False)

    class RdpSimplifier(Simplifier):
        Config: ClassVar[type] = RdpConfig

        def __init__(self, *args: Any, **params: Any) -> None:
            self.config = configure(self, "simplifier", args, params)

* :func:`hp` gives a field its default and its documentation (``harness list --params``);
* ``__post_init__`` checks (and may normalise) the values: :func:`check_number`,
  :func:`check_range`, :func:`check_choice` raise :class:`~harness.errors.ConfigError`
  naming the parameter; :func:`build_config` adds the plugin (``planner 'floyd': ...``);
* :func:`build_config` parses overrides from YAML / the CLI into the dataclass: unknown
  names (with a "did you mean"), wrong types (``int`` fields take integral floats, ``float``
  fields ints, ``tuple`` fields lists) and the ``__post_init__`` checks are one
  :class:`ConfigError`;
* :func:`configure` does that for a plugin instance (positional arguments in field order
  still work); :func:`plugin_config` finds a plugin class's ``Config`` and
  :func:`validate_params` builds it without building the plugin (the suite loader checks
  every cell this way before anything runs).

A plugin class without a ``Config`` (or a subclass that overrides ``__init__`` without
declaring its own) keeps working: its ``__init__`` signature is its parameter list.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
import operator
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.errors import ConfigError, HarnessError

__all__ = [
    "PluginConfig", "build_config", "check_choice", "check_number", "check_range",
    "config_fields", "config_params", "configure", "hp", "plugin_config", "plugin_param_names",
    "plugin_params", "validate_plugin_params",
]


# -- declaring ------------------------------------------------------------------------------

def hp(default: Any, doc: str, *, nonfinite: bool = False) -> Any:
    """A documented parameter: ``lr: float = hp(2.5e-4, "RMSprop learning rate")``.

    :func:`build_config` refuses NaN and infinities in every number of every field;
    ``nonfinite=True`` lets this field take them (none of the built-in plugins' does)."""
    meta = {"doc": doc, **({"nonfinite": True} if nonfinite else {})}
    if isinstance(default, (list, dict, set)):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


@dataclass
class PluginConfig:
    """Base of plugin configs (no fields: a plugin without parameters)."""


def config_fields(config_cls: type) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(config_cls) if f.init]


def config_params(config_cls: type) -> list[dict[str, Any]]:
    """Name, default, type and doc of every field of a config dataclass (docs, CLI)."""
    out = []
    for f in config_fields(config_cls):
        default = f.default if f.default is not dataclasses.MISSING else (
            f.default_factory() if f.default_factory is not dataclasses.MISSING else None)  # type: ignore[misc]
        out.append({"name": f.name, "default": default, "type": str(f.type),
                    "doc": f.metadata.get("doc", "")})
    return out


# -- checks ---------------------------------------------------------------------------------

def _prefix(owner: str | None) -> str:
    return f"{owner}: " if owner else ""


def check_choice(owner: str | None, name: str, value: Any, choices: Sequence[Any]) -> None:
    """:class:`ConfigError` unless ``value`` is one of ``choices`` (``owner``: who asks, or
    ``None`` inside a ``Config``, where :func:`build_config` names the plugin)."""
    if value not in choices:
        raise ConfigError(f"{_prefix(owner)}{name} must be one of {', '.join(map(str, choices))}, "
                          f"got {value!r}")


def check_range(owner: str | None, name: str, value: float, lo: float | None = None,
                hi: float | None = None, *, lo_open: bool = False) -> None:
    """:class:`ConfigError` unless ``lo <= value <= hi`` (``lo_open``: ``lo < value``); NaN
    and infinities are never in range (a bound of ``None`` is no bound, not infinity)."""
    try:
        finite = math.isfinite(value)
    except TypeError:
        raise ConfigError(f"{_prefix(owner)}{name} must be a number, got {value!r}") from None
    if not finite:
        raise ConfigError(f"{_prefix(owner)}{name} must be a finite number, got {value}")
    bad = (lo is not None and (value <= lo if lo_open else value < lo)) or \
        (hi is not None and value > hi)
    if bad:
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        br = "(" if lo_open else "["
        raise ConfigError(f"{_prefix(owner)}{name} must be in {br}{lo_s}, {hi_s}], got {value}")


def check_number(name: str, value: Any, *, low: float | None = None, strict: bool = True,
                 integer: bool = False) -> Any:
    """``value`` as a finite float (``integer=True``: an int, bools refused), above ``low``
    (``strict=False``: at least ``low``); :class:`ConfigError` naming ``name`` otherwise."""
    try:
        ok_type = not isinstance(value, bool)
        v = operator.index(value) if integer else float(value)
    except (TypeError, ValueError):
        ok_type = False
    if not ok_type or (not integer and not math.isfinite(v)):
        kind = "an integer" if integer else "a finite number"
        raise ConfigError(f"{name} must be {kind}, got {value!r}")
    if low is not None and (v <= low if strict else v < low):
        raise ConfigError(f"{name} must be {'>' if strict else '>='} {low}, got {value!r}")
    return v


# -- building -------------------------------------------------------------------------------

def _nonfinite_path(value: Any) -> str | None:
    """Where in ``value`` (a number, or lists / mappings of them) a NaN or infinity sits:
    ``""`` for ``value`` itself, ``"[1]"`` / ``"['a']"`` inside it; ``None`` when nowhere."""
    stack: list[tuple[Any, str]] = [(value, "")]
    while stack:  # iterative: YAML caps nesting, but a Python caller may not
        item, where = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            return where
        if isinstance(item, Mapping):
            stack.extend((v, f"{where}[{k!r}]") for k, v in item.items())
        elif isinstance(item, (list, tuple)):
            stack.extend((v, f"{where}[{i}]") for i, v in enumerate(item))
    return None


def _allows_nonfinite(field: dataclasses.Field | None) -> bool:
    """A field declared with ``hp(..., nonfinite=True)`` takes NaN and infinities."""
    return bool(field is not None and field.metadata.get("nonfinite"))


def _coerce(name: str, value: Any, annotation: Any, owner: str,
            field: dataclasses.Field | None = None) -> Any:
    """Light type checking for values from YAML/CLI: ints for floats, lists for tuples. NaN
    and infinities are refused in every number of every field (``X | None``, sequences and
    ``Any`` fields too, inside lists and mappings), unless the field allows them
    (``hp(..., nonfinite=True)``)."""
    ann = annotation
    text = str(ann)
    origin = typing.get_origin(ann)
    if not _allows_nonfinite(field):
        where = _nonfinite_path(value)
        if where is not None:
            raise ConfigError(f"{owner}: {name}{where} must be a finite number, got "
                              f"{value if not where else 'NaN or infinity'!r}")
    if ann is bool or text == "bool":
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{owner}: {name} must be true or false, got {value!r}")
    if ann is float or text == "float":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ConfigError(f"{owner}: {name} must be a number, got {value!r}")
    if ann is int or text == "int":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                isinstance(value, float) and not value.is_integer()):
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


def build_config(config_cls: type, overrides: Mapping[str, Any], owner: str, *,
                 noun: str = "parameter", name_errors: bool = True) -> Any:
    """``config_cls(**overrides)`` with one :class:`ConfigError` (or the ``HarnessError``
    subclass the config raised, e.g. ``MapError``) naming ``owner`` and the bad field;
    unknown names get the valid ones and a "did you mean". ``name_errors=False`` passes the
    config's own errors on unchanged (agents' configs name themselves)."""
    fields = {f.name: f for f in config_fields(config_cls)}
    unknown = [k for k in overrides if k not in fields]
    if unknown:
        hints = []
        for k in unknown:
            close = difflib.get_close_matches(k, list(fields), n=1)
            if close:
                hints.append(f"{close[0]!r}" + (f" for {k!r}" if len(unknown) > 1 else ""))
        hint = f"; did you mean {', '.join(hints)}?" if hints else ""
        raise ConfigError(f"{owner} has no {noun} {', '.join(map(repr, unknown))}; "
                          f"valid: {', '.join(fields) or '(none)'}{hint}")
    hints_map = typing.get_type_hints(config_cls)
    values = {k: _coerce(k, v, hints_map.get(k, Any), owner, fields[k])
              for k, v in overrides.items()}
    try:
        return config_cls(**values)
    except HarnessError as exc:
        text = str(exc)
        if not name_errors or text.startswith(owner):
            raise
        raise type(exc)(f"{owner}: {text}") from None
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{owner}: {exc}") from None


def configure(plugin: Any, kind: str, args: Sequence[Any] = (),
              params: Mapping[str, Any] | None = None) -> Any:
    """Build ``type(plugin).Config`` from a plugin's ``__init__`` arguments: ``args`` in
    field order (as the keyword signature before configs took them), ``params`` by name;
    errors name ``kind`` and the plugin's ``name`` (``planner 'floyd': ...``)."""
    config_cls = type(plugin).Config
    params = dict(params or {})
    names = [f.name for f in config_fields(config_cls)]
    owner = f"{kind} {getattr(plugin, 'name', '') or type(plugin).__name__!r}"
    if len(args) > len(names):
        raise ConfigError(f"{owner} takes at most {len(names)} positional parameters "
                          f"({', '.join(names) or 'none'}), got {len(args)}")
    for name, value in zip(names, args):
        if name in params:
            raise ConfigError(f"{owner}: parameter {name!r} given twice (by position and name)")
        params[name] = value
    return build_config(config_cls, params, owner)


# -- finding --------------------------------------------------------------------------------

def plugin_config(cls: Any) -> type | None:
    """The ``Config`` dataclass that describes ``cls``'s parameters, or ``None``.

    ``None`` when the class has no ``Config`` or when a class in its MRO overrides
    ``__init__`` below the one that declared the ``Config`` (its own signature then says
    what it takes)."""
    if not isinstance(cls, type):
        cls = type(cls)
    for klass in cls.__mro__:
        if "Config" in vars(klass):
            config = vars(klass)["Config"]
            return config if dataclasses.is_dataclass(config) else None
        if "__init__" in vars(klass):
            return None
    return None


def _signature_params(cls: type) -> list[dict[str, Any]] | None:
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return None
    out = []
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or p.name == "self":
            continue
        out.append({"name": p.name,
                    "default": None if p.default is p.empty else p.default,
                    "type": "" if p.annotation is p.empty else str(p.annotation),
                    "doc": ""})
    return out


def plugin_params(cls: Any) -> list[dict[str, Any]]:
    """Name, default, type and doc of every parameter of a plugin class: its ``Config``'s
    fields, else (a plugin without one) its ``__init__`` signature, undocumented."""
    config = plugin_config(cls)
    if config is not None:
        return config_params(config)
    return _signature_params(cls if isinstance(cls, type) else type(cls)) or []


def plugin_param_names(cls: Any) -> list[str] | None:
    """The parameter names a plugin class accepts; ``None`` when it takes any (``**kwargs``
    without a ``Config``)."""
    config = plugin_config(cls)
    if config is not None:
        return [f.name for f in config_fields(config)]
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return None
    if any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
        return None
    return [p for p in sig.parameters if p != "self"]


def validate_plugin_params(cls: Any, owner: str, params: Mapping[str, Any]) -> Any:
    """Check ``params`` of plugin class ``cls`` the way building it would, without building
    it: its ``Config`` (returned), else the names its signature accepts (``owner`` names the
    plugin in errors, e.g. ``"planner 'floyd'"``)."""
    config = plugin_config(cls)
    if config is not None:
        return build_config(config, params, owner)
    accepted = plugin_param_names(cls)
    if accepted is not None:
        unknown = sorted(set(params) - set(accepted))
        if unknown:
            raise ConfigError(f"{owner} has no parameter {', '.join(map(repr, unknown))}; "
                              f"accepted: {', '.join(accepted) or '(none)'}")
    return None
