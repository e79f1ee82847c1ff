"""Run the tests from a checkout too: without the installed package, import it from src/."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

if importlib.util.find_spec("harness_plugin_example") is None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
