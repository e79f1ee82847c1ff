"""A result's provenance names the code that computed it."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from harness.runner import provenance

ROOT = Path(provenance.__file__).resolve().parents[2]


def _git(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)


@pytest.mark.skipif(_git("rev-parse", "HEAD").returncode != 0, reason="not a git checkout")
def test_the_commit_is_heads_and_says_when_the_code_differs_from_it():
    head = _git("rev-parse", "HEAD").stdout.strip()
    dirty = _git("diff", "--quiet", "HEAD", "--", ":(top)harness", ":(top)plugins").returncode == 1
    assert provenance._rev_parse() == head + ("-dirty" if dirty else "")


def test_the_commit_is_read_once_when_the_code_is_loaded(monkeypatch):
    # a checkout pulled while a run goes on must not relabel what the loaded code computes
    monkeypatch.setattr(provenance, "_rev_parse", lambda: "another-commit")
    assert provenance.git_commit() == provenance._LOADED_COMMIT != "another-commit"
