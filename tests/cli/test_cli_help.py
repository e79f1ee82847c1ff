"""Every command explains itself: ``harness X --help`` has a description and examples, and
output into a closed pipe ends quietly."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from harness.cli import build_parser


def _commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()):
    for action in parser._actions:  # argparse keeps sub-parsers here only
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                if any(name == a for a in action._name_parser_map if a != name and
                       action._name_parser_map[a] is sub and len(a) > len(name)):
                    continue  # an alias
                yield (*prefix, name), sub
                yield from _commands(sub, (*prefix, name))


COMMANDS = list(_commands(build_parser()))


@pytest.mark.parametrize("path,parser", COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_every_command_has_a_description_and_examples(path, parser):
    has_actions = any(isinstance(a, argparse._SubParsersAction) for a in parser._actions)
    assert parser.description and len(parser.description) > 20, f"harness {' '.join(path)}: no description"
    if not has_actions or len(path) == 1:
        assert parser.epilog and "example" in parser.epilog and "harness " in parser.epilog, (
            f"harness {' '.join(path)} --help shows no example")


@pytest.mark.parametrize("path,parser", [((), build_parser())] + COMMANDS,
                         ids=["harness"] + [" ".join(p) for p, _ in COMMANDS])
def test_every_help_renders_its_own_text(path, parser):
    # argparse %-formats help strings: a bare "95 %" once printed an action's repr
    text = parser.format_help()
    assert "option_strings" not in text and "%(" not in text, text
    # ... and leaves a description as written: an escaped "95 %%" once showed doubled there
    assert "%%" not in text, text


def test_a_closed_pipe_ends_quietly():
    proc = subprocess.Popen([sys.executable, "-m", "harness.cli", "leaderboard",
                             "results/reference/generalization-world-small"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.read(10)
    proc.stdout.close()  # what `| head -1` does
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and err == "", err
