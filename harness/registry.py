"""Plugin discovery and lookup.

Plugins are found through the ``harness`` entry-point group (built-ins included, so the
core never imports them by name), registered with a pluggy plugin manager, and asked for
their classes through the registry hooks of :mod:`harness.hookspecs`.

A plugin whose import or hook raises is recorded as *broken* (with its distribution,
entry point and the original error) and every other plugin keeps working. Two plugins of
the same kind and name are both flagged, and looking that name up raises an error that
names both distributions.
"""

from __future__ import annotations

import difflib
import importlib.metadata
import inspect
import os
import traceback
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import pluggy

from harness import hookspecs
from harness.errors import ConfigError, PluginConflictError, PluginLoadError, PluginNotFoundError
from harness.kinds import KINDS, PLUGIN_KINDS
from harness.names import path_name_problem

ENTRY_POINT_GROUP = "harness"

# the kinds, their hooks and capability rules live in one table (harness.kinds)

#: environment variable with comma-separated plugin names / entry points to block
BLOCK_ENV = "HARNESS_NO_PLUGINS"


@dataclass(frozen=True, eq=False)  # hashed by identity: one import per declaration
class LazyPlugin:
    """A plugin declared without importing it, for plugins whose module is slow to import
    (the learning agents import torch): a hook returns ``LazyPlugin("pkg.module:Class",
    name=..., description=..., capabilities=...)`` instead of the class. ``harness list`` and
    every command that only needs the names and capabilities never import the module; the
    class is imported when a command first needs it (:meth:`Registry.get`), and it must then
    have the declared ``name`` and ``capabilities`` (:class:`~harness.errors.PluginLoadError`
    otherwise; ``harness list --check`` imports every declared plugin to find such errors)."""

    target: str  # "module:Class"
    name: str
    description: str = ""
    capabilities: Mapping[str, Any] = field(default_factory=dict)

    def load(self) -> Any:
        module, _, attr = self.target.partition(":")
        obj = importlib.import_module(module)
        for part in attr.split("."):
            obj = getattr(obj, part)
        return obj


@dataclass(frozen=True)
class PluginInfo:
    """One plugin as the registry knows it. ``obj`` is the plugin class; a plugin declared
    with :class:`LazyPlugin` is imported on first access."""

    kind: str
    name: str
    declared: Any  # the class, or a LazyPlugin
    distribution: str
    version: str
    entry_point: str
    description: str = ""
    capabilities: Mapping[str, Any] = field(default_factory=dict)

    @property
    def lazy(self) -> bool:
        """Declared with :class:`LazyPlugin` and not imported yet."""
        return isinstance(self.declared, LazyPlugin) and self.declared not in _LOADED

    @property
    def obj(self) -> Any:
        if not isinstance(self.declared, LazyPlugin):
            return self.declared
        if self.declared not in _LOADED:
            _LOADED[self.declared] = self._load()
        return _LOADED[self.declared]

    def _load(self) -> Any:
        where = f"{self.kind} {self.name!r} ({self.distribution}, {self.declared.target})"
        try:
            obj = self.declared.load()
        except (Exception, SystemExit) as exc:
            raise PluginLoadError(f"{where} failed to import: {type(exc).__name__}: {exc}; "
                                  "reinstall the package that provides it") from None
        caps, problem = _read_capabilities(obj)
        if getattr(obj, "name", None) != self.name:
            problem = f"the class is called {getattr(obj, 'name', None)!r}, not {self.name!r}"
        elif not problem and _plain_caps(caps) != _plain_caps(self.capabilities):
            problem = (f"its capabilities {_plain_caps(caps)} differ from the declared "
                       f"{_plain_caps(self.capabilities)}")
        elif _describe(obj) != self.description:
            problem = f"its description {_describe(obj)!r} differs from the declared one"
        if problem:
            raise PluginLoadError(f"{where}: {problem}; the plugin's declaration and class "
                                  "must agree")
        return obj

    def as_dict(self) -> dict[str, Any]:
        caps = {k: sorted(v) if isinstance(v, (set, frozenset, list, tuple)) else v
                for k, v in self.capabilities.items()}
        return {"kind": self.kind, "name": self.name, "distribution": self.distribution,
                "version": self.version, "entry_point": self.entry_point,
                "description": self.description, "capabilities": caps, "status": "ok"}


@dataclass(frozen=True)
class BrokenPlugin:
    """A plugin module, hook or class that could not be used, and why."""

    distribution: str
    version: str
    entry_point: str
    error: str
    kind: str = ""
    name: str = ""
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"kind": self.kind or "?", "name": self.name or self.entry_point,
                "distribution": self.distribution, "version": self.version,
                "entry_point": self.entry_point, "description": self.error,
                "capabilities": {}, "status": "broken"}


@dataclass(frozen=True)
class _Source:
    distribution: str
    version: str
    entry_point: str


def get_plugin_manager() -> pluggy.PluginManager:
    """A plugin manager that knows the harness hook specifications (no plugins yet)."""
    pm = pluggy.PluginManager("harness")
    pm.add_hookspecs(hookspecs)
    return pm


def _describe(obj: Any) -> str:
    try:
        desc = getattr(obj, "description", None)
        if not desc:
            doc = inspect.getdoc(obj) or ""
            desc = doc.strip().splitlines()[0] if doc.strip() else ""
        return str(desc)
    except Exception as exc:  # a plugin's description must never break discovery
        return f"(description raised {type(exc).__name__})"


def _safe_repr(obj: Any) -> str:
    try:
        return repr(obj)[:120]
    except Exception:
        return f"<{type(obj).__name__} object>"


def _read_capabilities(obj: Any) -> tuple[dict[str, Any], str | None]:
    """A plugin's ``capabilities`` as a plain JSON-able mapping, or why it is not one."""
    try:
        raw = getattr(obj, "capabilities", {}) or {}
        if not isinstance(raw, Mapping):
            return {}, f"capabilities must be a mapping, got {type(raw).__name__}"
        caps = dict(raw)
        for key, value in caps.items():
            if not isinstance(key, str):
                return {}, f"capabilities keys must be strings, got {key!r}"
            if isinstance(value, (set, frozenset, list, tuple)):
                if not all(isinstance(v, (str, int, float, bool)) for v in value):
                    return {}, f"capabilities[{key!r}] must hold plain strings or numbers"
                if len({type(v) for v in value}) > 1:
                    return {}, f"capabilities[{key!r}] mixes types ({_safe_repr(value)})"
            elif not isinstance(value, (str, int, float, bool, type(None))):
                return {}, (f"capabilities[{key!r}] must be a plain value, a list or a set, "
                            f"got {type(value).__name__}")
    except Exception as exc:
        return {}, f"reading capabilities raised {type(exc).__name__}: {exc}"
    return caps, None


def _plain_caps(caps: Mapping[str, Any]) -> dict[str, Any]:
    return {k: sorted(v) if isinstance(v, (set, frozenset, list, tuple)) else v
            for k, v in sorted(caps.items())}


#: the classes of the LazyPlugin declarations imported so far
_LOADED: dict[LazyPlugin, Any] = {}


def _check_capabilities(kind: str, caps: Mapping[str, Any]) -> str | None:
    return PLUGIN_KINDS[kind].check_capabilities(caps)


def _blocked_from_env() -> set[str]:
    raw = os.environ.get(BLOCK_ENV, "")
    return {part.strip() for part in raw.split(",") if part.strip()}


class Registry:
    """All plugins by kind and name, plus the broken ones."""

    def __init__(self, plugins: Iterable[PluginInfo] = (), broken: Iterable[BrokenPlugin] = ()):
        self._by_kind: dict[str, dict[str, PluginInfo]] = {k: {} for k in KINDS}
        self._conflicts: dict[tuple[str, str], list[PluginInfo]] = {}
        self.broken: list[BrokenPlugin] = list(broken)
        for info in plugins:
            self._add(info)

    def _add(self, info: PluginInfo) -> None:
        key = (info.kind, info.name)
        if key in self._conflicts:
            self._conflicts[key].append(info)
            return
        existing = self._by_kind[info.kind].get(info.name)
        if existing is None:
            self._by_kind[info.kind][info.name] = info
            return
        del self._by_kind[info.kind][info.name]
        self._conflicts[key] = [existing, info]

    # -- discovery -------------------------------------------------------------------
    @classmethod
    def discover(cls, blocked: Iterable[str] | None = None,
                 extra_plugins: Iterable[Any] = ()) -> Registry:
        """Load every entry point of the ``harness`` group and ask each for its plugins.

        ``blocked`` names entry points, distributions or ``kind:name`` / plain plugin
        names to leave out (default: the ``HARNESS_NO_PLUGINS`` environment variable).
        ``extra_plugins`` are plugin modules/objects registered directly (tests, scripts).
        """
        blocked = set(_blocked_from_env() if blocked is None else blocked)
        pm = get_plugin_manager()
        sources: dict[int, _Source] = {}
        broken: list[BrokenPlugin] = []
        for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
            dist = getattr(ep, "dist", None)
            dist_name = dist.metadata["Name"] if dist is not None else "<unknown>"
            dist_version = dist.version if dist is not None else "?"
            if ep.name in blocked or dist_name in blocked:
                continue
            ep_text = f"{ep.name} = {ep.value}"
            try:
                module = ep.load()
                pm.register(module, name=f"{dist_name}:{ep.name}")
            except (Exception, SystemExit) as exc:  # a broken plugin must not break the others
                # (SystemExit too: a module that calls sys.exit() at import would otherwise
                # end every command silently with its exit code)
                broken.append(BrokenPlugin(dist_name, dist_version, ep_text,
                                           f"import failed: {type(exc).__name__}: {exc}",
                                           detail=traceback.format_exc()))
                continue
            sources[id(module)] = _Source(dist_name, dist_version, ep_text)
        for i, obj in enumerate(extra_plugins):
            try:
                pm.register(obj, name=f"<local>:{getattr(obj, '__name__', i)}")
            except Exception as exc:
                broken.append(BrokenPlugin("<local>", "", repr(obj),
                                           f"register failed: {type(exc).__name__}: {exc}"))
                continue
            sources[id(obj)] = _Source("<local>", "", getattr(obj, "__name__", repr(obj)))

        plugins: list[PluginInfo] = []
        for kind, hook_name in KINDS.items():
            hook = getattr(pm.hook, hook_name)
            for impl in reversed(hook.get_hookimpls()):  # registration order
                src = sources.get(id(impl.plugin), _Source("<unknown>", "", impl.plugin_name))
                try:
                    returned = impl.function(**{a: None for a in impl.argnames})
                    items = list(returned or [])
                except (Exception, SystemExit) as exc:
                    broken.append(BrokenPlugin(src.distribution, src.version, src.entry_point,
                                               f"{hook_name}() raised {type(exc).__name__}: {exc}",
                                               kind=kind, detail=traceback.format_exc()))
                    continue
                for obj in items:
                    try:  # a class whose `name` or `capabilities` raises is broken, not fatal
                        name = getattr(obj, "name", None)
                    except Exception as exc:
                        name, problem = None, f"its `name` raised {type(exc).__name__}: {exc}"
                    else:
                        problem = f"{hook_name}() returned {_safe_repr(obj)} without a `name`"
                    if not isinstance(name, str) or not name:
                        broken.append(BrokenPlugin(src.distribution, src.version, src.entry_point,
                                                   problem, kind=kind))
                        continue
                    if name in blocked or f"{kind}:{name}" in blocked:
                        continue
                    bad_name = path_name_problem(name)
                    if bad_name:  # plugin names become part of result folders and files
                        broken.append(BrokenPlugin(src.distribution, src.version, src.entry_point,
                                                   f"its name {bad_name}", kind=kind))
                        continue
                    caps, problem = _read_capabilities(obj)
                    problem = problem or _check_capabilities(kind, caps)
                    if problem:
                        broken.append(BrokenPlugin(src.distribution, src.version, src.entry_point,
                                                   problem, kind=kind, name=name))
                        continue
                    plugins.append(PluginInfo(kind, name, obj, src.distribution, src.version,
                                              src.entry_point, _describe(obj), caps))
        return cls(plugins, broken)

    # -- lookup ----------------------------------------------------------------------
    def names(self, kind: str) -> list[str]:
        self._check_kind(kind)
        return sorted(self._by_kind[kind])

    def info(self, kind: str, name: str) -> PluginInfo:
        """The plugin of ``kind`` called ``name``; a clear error when unknown or ambiguous."""
        self._check_kind(kind)
        if (kind, name) in self._conflicts:
            infos = self._conflicts[(kind, name)]
            dists = " and ".join(f"{i.distribution} ({i.entry_point})" for i in infos)
            raise PluginConflictError(
                f"two {kind} plugins are both called {name!r}: {dists}; "
                f"uninstall one or block it with {BLOCK_ENV}=<entry point>")
        try:
            return self._by_kind[kind][name]
        except KeyError:
            known = self.names(kind)
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            broken = [b for b in self.broken if b.name == name]
            if broken:
                hint += f" (a plugin of that name is broken: {broken[0].error})"
            raise PluginNotFoundError(
                f"unknown {kind} {name!r}; known {kind if kind.endswith('s') else kind + 's'}: "
                f"{', '.join(known) or '(none)'}{hint}"
            ) from None

    def get(self, kind: str, name: str) -> Any:
        """The plugin class (or factory) of ``kind`` called ``name``."""
        return self.info(kind, name).obj

    def create(self, kind: str, name: str, **params: Any) -> Any:
        """Instantiate a plugin with parameters; unknown parameters give a clear error."""
        obj = self.get(kind, name)
        try:
            sig = inspect.signature(obj)
        except (TypeError, ValueError):
            sig = None
        if sig is not None and not any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
            accepted = [p for p in sig.parameters if p != "self"]
            unknown = sorted(set(params) - set(accepted))
            if unknown:
                raise ConfigError(f"{kind} {name!r} has no parameter {', '.join(map(repr, unknown))}; "
                                  f"accepted: {', '.join(accepted) or '(none)'}")
        return obj(**params)

    def all(self, kind: str | None = None) -> list[PluginInfo]:
        kinds = [kind] if kind else list(KINDS)
        out: list[PluginInfo] = []
        for k in kinds:
            self._check_kind(k)
            out.extend(self._by_kind[k][n] for n in sorted(self._by_kind[k]))
        return out

    def load_declared(self) -> None:
        """Import every plugin declared with :class:`LazyPlugin`; one that fails to import or
        does not match its declaration is moved to :attr:`broken` (``harness list --check``)."""
        for kind, by_name in self._by_kind.items():
            for name, info in list(by_name.items()):
                try:
                    info.obj  # noqa: B018 - imports the declared class
                except PluginLoadError as exc:
                    del by_name[name]
                    self.broken.append(BrokenPlugin(info.distribution, info.version,
                                                    info.entry_point, str(exc), kind=kind,
                                                    name=name))

    def conflicts(self, kind: str | None = None) -> list[PluginInfo]:
        return [i for (k, _), infos in sorted(self._conflicts.items())
                if kind in (None, k) for i in infos]

    def listing(self, kind: str | None = None) -> list[dict[str, Any]]:
        """Every plugin (ok, conflicting and broken) as plain dicts, for ``harness list``."""
        rows = [i.as_dict() for i in self.all(kind)]
        for info in self.conflicts(kind):
            row = info.as_dict()
            row["status"] = "conflict"
            rows.append(row)
        rows += [b.as_dict() for b in self.broken if kind is None or b.kind in (kind, "")]
        return rows

    @staticmethod
    def _check_kind(kind: str) -> None:
        if kind not in KINDS:
            raise ConfigError(f"unknown plugin kind {kind!r}; kinds: {', '.join(KINDS)}")


_REGISTRY: Registry | None = None


def get_registry(refresh: bool = False) -> Registry:
    """The process-wide registry, discovered on first use."""
    global _REGISTRY
    if _REGISTRY is None or refresh:
        _REGISTRY = Registry.discover()
    return _REGISTRY


def reset_registry() -> None:
    global _REGISTRY
    _REGISTRY = None


def validate_params(kind: str, name: str, params: Mapping[str, Any]) -> Any:
    """Check ``params`` of plugin ``name`` of ``kind`` the way building it would, without
    building it: its ``Config`` (returned), else the names its signature accepts."""
    from harness.config import validate_plugin_params

    return validate_plugin_params(get_registry().get(kind, name), f"{kind} {name!r}", params)
