"""docs/reference/api.md lists the public API (what plugin authors and users import), and each
name there is importable where the page says: the page's lists are each module's ``__all__``
(the hook specs: their ``register_*`` functions)."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "reference" / "api.md"
MODULES = ["harness", "harness.hookspecs", "harness.agents", "harness.testing", "harness.training",
           "harness.suite", "harness.ais", "harness.results"]
BLOCK = re.compile(r"<!-- api: ([\w.]+) -->\n(.*?)<!-- /api -->", re.S)


def public_names(module: str) -> list[str]:
    mod = importlib.import_module(module)
    if module == "harness.hookspecs":
        return sorted(n for n in vars(mod) if n.startswith("register_"))
    return sorted(mod.__all__)


def block(module: str) -> str:
    return "".join(f"- `{module}.{n}`\n" for n in public_names(module))


def test_the_page_lists_every_public_name_of_every_public_module():
    blocks = dict(BLOCK.findall(PAGE.read_text()))
    assert sorted(blocks) == sorted(MODULES)
    for module in MODULES:
        assert blocks[module] == block(module), f"{module}: regenerate docs/reference/api.md"


@pytest.mark.parametrize("module", MODULES)
def test_every_listed_name_imports(module):
    mod = importlib.import_module(module)
    for name in public_names(module):
        assert getattr(mod, name) is not None
