"""Commands that do not train do not import torch (or scipy): the learning agents and the
planners are declared without importing them (harness.registry.LazyPlugin), so ``harness
--help``, ``harness list``, ``harness map list`` and ``harness leaderboard`` start fast
(tests/benchmarks/test_bench_cli.py times them)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from harness.registry import LazyPlugin, _describe, _read_capabilities, get_registry

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference" / "quick"
PROBE = ("import sys\nfrom harness.cli import main\ntry:\n    code = main({argv!r})\n"
         "except SystemExit as e:\n    code = e.code\n"
         "heavy = sorted(m for m in ('torch', 'scipy') if m in sys.modules)\n"
         "print('HEAVY', heavy)\nsys.exit(code or 0)\n")


@pytest.mark.parametrize("argv", [["--help"], ["list"], ["list", "--json"], ["map", "list"],
                                  ["leaderboard", str(REFERENCE)]], ids=" ".join)
def test_commands_that_do_not_train_import_neither_torch_nor_scipy(argv):
    out = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv)], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "HEAVY []" in out.stdout, out.stdout[-500:]


def _declared():
    reg = get_registry()
    return [i for kind in ("agent", "planner") for i in reg.all(kind)
            if isinstance(i.declared, LazyPlugin)]


@pytest.mark.parametrize("info", _declared(), ids=lambda i: f"{i.kind}:{i.name}")
def test_every_declared_plugin_is_what_its_declaration_says(info):
    cls = info.obj  # imports it; PluginLoadError when it differs from the declaration
    assert cls.name == info.name and _describe(cls) == info.description
    assert _read_capabilities(cls)[0] == {k: v for k, v in info.capabilities.items()}


def test_a_declaration_that_does_not_match_its_class_is_broken_after_check():
    from harness.errors import PluginLoadError
    from harness.hookspecs import hookimpl
    from harness.registry import Registry

    class Plugins:
        @hookimpl
        def register_agents(self):
            return [LazyPlugin("harness_plugins.agents.dqn:DQN", "not-dqn", "x",
                               {"action_types": {"discrete"}, "learns": True}),
                    LazyPlugin("no_such_module_xyz:Agent", "ghost", "y",
                               {"action_types": {"discrete"}, "learns": False})]

    reg = Registry.discover(blocked=["builtin-agents"], extra_plugins=[Plugins()])
    assert {"not-dqn", "ghost"} <= set(reg.names("agent"))  # listed without importing
    with pytest.raises(PluginLoadError, match="called 'dqn', not 'not-dqn'"):
        reg.get("agent", "not-dqn")
    reg.load_declared()
    broken = {b.name: b.error for b in reg.broken}
    assert "ghost" in broken and "failed to import" in broken["ghost"]
    assert "not-dqn" in broken and "ghost" not in reg.names("agent")
