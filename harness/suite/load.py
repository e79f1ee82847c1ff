"""Loading a suite file: bounded reading, YAML checks (duplicate keys, depth, aliases), the
schema (:mod:`harness.suite.schema`) and the load-time checks (:mod:`harness.suite.checks`),
with the file and line in every error."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from harness.errors import ConfigError
from harness.files import read_bounded
from harness.suite.checks import plugin_problems, validate_settings
from harness.suite.schema import Suite

# ----------------------------------------------------------------------------- loading


def _node_line(node: yaml.Node | None, loc: tuple[Any, ...]) -> int | None:
    """1-based line of the YAML node at pydantic location ``loc`` (closest existing parent)."""
    line = node.start_mark.line + 1 if node is not None else None
    for part in loc:
        if isinstance(node, yaml.MappingNode):
            nxt = next((v for k, v in node.value if k.value == part), None)
            if nxt is None:
                key = next((k for k, _ in node.value if k.value == part), None)
                return key.start_mark.line + 1 if key is not None else line
            node = nxt
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
            node = node.value[part]
        else:
            break
        line = node.start_mark.line + 1
    return line


def _hint(err: dict[str, Any]) -> str:
    if err["type"] == "extra_forbidden":
        return f"unknown key {err['loc'][-1]!r}; check the spelling against the README's suite schema"
    if err["type"] == "missing":
        return f"required key {err['loc'][-1]!r} is missing"
    if err["type"] == "string_unicode":
        return ("holds a character that is not valid Unicode (a lone surrogate such as "
                "\\udcff); write the value as plain text")
    if err["type"] == "string_pattern_mismatch":
        pattern = (err.get("ctx") or {}).get("pattern", "")
        return (f"{err.get('input')!r} cannot name a results folder (it must match {pattern}: "
                "letters, digits and _ . + -, no '/', no leading dot); rename it")
    return str(err["msg"]).removeprefix("Value error, ")


#: limits on a suite document (README "Limits and errors")
MAX_SUITE_BYTES = 1_000_000
MAX_YAML_NODES = 100_000  # after alias expansion ("billion laughs")
MAX_YAML_DEPTH = 50


def load_suite(path: str | Path, check_plugins: bool = True) -> tuple[Suite, str]:
    """Parse and validate a suite file. Returns the suite and the file's text (fingerprinted)."""
    path = Path(path)
    # a FIFO, a device or /dev/zero is refused before it is opened; at most the limit is read
    raw = read_bounded(path, MAX_SUITE_BYTES, "suite file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"suite file {path} is not UTF-8 text (byte {exc.start}); "
                          "a suite is a YAML text file") from None
    if "\x00" in text:
        raise ConfigError(f"suite file {path} holds NUL bytes: it is not a YAML text file")
    return parse_suite(text, str(path), check_plugins=check_plugins), text


def _check_document(node: yaml.Node, filename: str) -> None:
    """Refuse duplicate keys, deep nesting and alias bombs before anything is built from the
    document (iterative: a 20,000-level document cannot overflow the stack here)."""
    sizes: dict[int, int] = {}
    stack: list[tuple[yaml.Node, int, bool]] = [(node, 1, False)]
    while stack:
        n, depth, done = stack.pop()
        if depth > MAX_YAML_DEPTH:
            raise ConfigError(f"{filename}:{n.start_mark.line + 1}: nested deeper than "
                              f"{MAX_YAML_DEPTH} levels; a suite is a shallow mapping")
        children = ([c for kv in n.value for c in kv] if isinstance(n, yaml.MappingNode)
                    else list(n.value) if isinstance(n, yaml.SequenceNode) else [])
        if done:
            sizes[id(n)] = 1 + sum(sizes[id(c)] for c in children)
            if sizes[id(n)] > MAX_YAML_NODES:
                raise ConfigError(f"{filename}:{n.start_mark.line + 1}: the document expands to "
                                  f"more than {MAX_YAML_NODES:,} values (YAML aliases repeat "
                                  "their anchor); write the values out or use fewer aliases")
            continue
        if id(n) in sizes:
            continue
        if isinstance(n, yaml.MappingNode):
            keys: dict[str, int] = {}
            for k, _ in n.value:
                if isinstance(k, yaml.ScalarNode):
                    if k.value in keys:
                        raise ConfigError(f"{filename}:{k.start_mark.line + 1}: key {k.value!r} "
                                          f"appears twice (first on line {keys[k.value]}); "
                                          "keep one")
                    keys[k.value] = k.start_mark.line + 1
        stack.append((n, depth, True))
        stack.extend((c, depth + 1, False) for c in children if id(c) not in sizes)


def parse_suite(text: str, filename: str = "<suite>", check_plugins: bool = True) -> Suite:
    if len(text) > MAX_SUITE_BYTES:
        raise ConfigError(f"{filename}: a suite is at most {MAX_SUITE_BYTES:,} characters of YAML")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _check_document(node, filename)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{filename}:{mark.line + 1}" if mark else filename
        raise ConfigError(f"{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    except RecursionError:
        raise ConfigError(f"{filename}: nested too deeply to read (more than {MAX_YAML_DEPTH} "
                          "levels); a suite is a shallow mapping") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{filename}: a suite must be a YAML mapping with keys name, agents, "
                          "train_maps, test_maps, ...")
    try:
        suite = Suite.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p in ("str", "PluginRef", "MapRef")))
        line = _node_line(node, loc)
        where = ".".join(str(p) for p in loc) or "(top level)"
        more = f" (+{len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        raise ConfigError(f"{filename}:{line}: {where}: {_hint(err)}{more}") from None
    if check_plugins:  # plugin names, combinations, then settings: each with its file:line
        located = plugin_problems(suite) or validate_settings(suite)
        if located:
            loc, message = located[0]
            more = f" (+{len(located) - 1} more)" if len(located) > 1 else ""
            raise ConfigError(f"{filename}:{_node_line(node, loc)}: {message}{more}")
    return suite


