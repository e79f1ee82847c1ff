"""The package's structure holds what docs/architecture.md says: layers that only import
downwards, modules under 500 lines, no module reading another's underscore names, and no
test loading a file by path."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: bottom to top; a module may import from its own layer and the layers below it
LAYERS = [
    ["harness.errors", "harness.names", "harness.files", "harness.cache", "harness.config",
     "harness.kinds", "harness.hookspecs", "harness.training.limits"],
    ["harness.registry"],
    ["harness.maps", "harness.planning", "harness.dynamics", "harness.augment",
     "harness.scenarios", "harness.colregs", "harness.reactive", "harness.ais", "harness.agents.spec",
     "harness.agents.config"],
    ["harness.agents", "harness.envs"],
    ["harness.training", "harness.testing"],
    ["harness.suite", "harness.integrations"],
    ["harness.runner"],
    ["harness.cli"],
    # harness.agent: the deprecated 0.1 name of harness.agents; harness.runner.docs_tables: the
    # maintainers' generator of the docs' tables, which documents the CLI too
    ["harness", "harness.agent", "harness.runner.docs_tables"],
]
MAX_LINES = 500


def layer_of(module: str) -> int | None:
    best: tuple[int, int] | None = None
    for i, group in enumerate(LAYERS):
        for prefix in group:
            if (module == prefix or module.startswith(prefix + ".")) and (
                    best is None or len(prefix) > best[1]):
                best = (i, len(prefix))
    return None if best is None else best[0]


def _modules() -> list[tuple[str, Path]]:
    out = []
    for f in sorted((REPO / "harness").rglob("*.py")):
        out.append((".".join(f.relative_to(REPO).with_suffix("").parts).removesuffix(".__init__"), f))
    return out


def _imports(path: Path) -> list[tuple[str, list[str], int]]:
    """``(module, names, line)`` of every absolute import, function-level ones included."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names], node.lineno))
        elif isinstance(node, ast.Import):
            out.extend((a.name, [], node.lineno) for a in node.names)
    return out


def test_every_module_has_a_layer():
    assert [m for m, _ in _modules() if layer_of(m) is None] == []


def test_no_module_imports_from_a_layer_above_it():
    upward = []
    for mod, path in _modules():
        mine = layer_of(mod)
        for target, names, line in _imports(path):
            if not target.startswith("harness") or target.startswith("harness_plugins"):
                continue
            if target == "harness":  # `from harness import X`: X's own layer
                targets = [f"harness.{n}" for n in names if n not in ("__version__", "hookimpl")]
            else:
                targets = [target]
            for t in targets:
                theirs = layer_of(t)
                if theirs is not None and mine is not None and theirs > mine:
                    upward.append(f"{mod}:{line} imports {t}")
    assert upward == [], "imports against the layering (docs/architecture.md):\n" + "\n".join(upward)


def test_no_module_imports_another_modules_underscore_names():
    found = []
    for mod, path in _modules():
        for target, names, line in _imports(path):
            if target.startswith("harness") and target != mod:
                found += [f"{mod}:{line} {target}.{n}" for n in names
                          if n.startswith("_") and not n.startswith("__")]
    assert found == []


@pytest.mark.parametrize("folder", ["harness", "plugins"])
def test_modules_are_under_500_lines(folder):
    long = {str(f.relative_to(REPO)): n for f in (REPO / folder).rglob("*.py")
            if (n := len(f.read_text().splitlines())) > MAX_LINES}
    assert long == {}, f"split these by what they hold: {long}"


def test_no_test_loads_a_file_by_path():
    offenders = [str(f.relative_to(REPO)) for f in (REPO / "tests").rglob("*.py")
                 if f.name != Path(__file__).name and "spec_from_file_location" in f.read_text()]
    assert offenders == []


def test_the_0_1_agent_module_still_imports_with_a_deprecation_warning():
    import harness.agents

    with pytest.warns(DeprecationWarning, match="harness.agents"):
        from harness.agent import BaseAgent
    assert BaseAgent is harness.agents.BaseAgent
