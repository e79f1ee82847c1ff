"""Where a cell's result came from: the code's commit, the plugins' and libraries' versions,
the CPU (written into every result.json; torch's CPU kernels make a seed's run CPU-specific)."""

from __future__ import annotations

import platform
import subprocess
from pathlib import Path
from typing import Any

from harness.suite.cells import Cell

__all__ = ["cpu_info", "git_commit", "package_versions", "plugin_versions"]


def _rev_parse() -> str | None:
    """HEAD of the checkout this package is in, with "-dirty" when its code (harness/,
    plugins/) differs from HEAD; None outside a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=here)
        commit = out.stdout.strip()
        if out.returncode != 0 or not commit:
            return None
        diff = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", ":(top)harness", ":(top)plugins"],
                              capture_output=True, timeout=10, cwd=here)
        return commit + ("-dirty" if diff.returncode == 1 else "")
    except (OSError, subprocess.SubprocessError):
        return None


#: read once, when the runner is imported: a checkout pulled while a run goes on must not
#: relabel the cells its already-loaded code computes
_LOADED_COMMIT = _rev_parse()


def git_commit() -> str | None:
    """The commit of the code this process loaded (see :func:`_rev_parse`)."""
    return _LOADED_COMMIT


def plugin_versions(cell: Cell) -> dict[str, str]:
    """``kind:name`` -> ``distribution version`` of every plugin the cell uses (traceability)."""
    from harness.registry import get_registry
    from harness.scenarios import is_scenario_set

    reg = get_registry()
    used = [("agent", cell.agent.name), ("planner", cell.planners.planner),
            ("simplifier", cell.planners.simplifier), ("map", cell.train_map.name),
            *(("scenario" if is_scenario_set(m.name) else "map", m.name) for m in cell.test_maps),
            *(("augmentation", part) for part in cell.augmentation.name.split("+"))]
    out = {}
    for kind, name in used:
        info = reg.info(kind, name)
        out[f"{kind}:{name}"] = f"{info.distribution} {info.version}".strip()
    return out


def package_versions() -> dict[str, str]:
    """Versions of the libraries a result depends on (provenance in result.json and reports)."""
    from importlib import metadata

    out = {}
    for dist in ("torch", "numpy", "gymnasium", "pettingzoo"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            continue
    return out


def cpu_info() -> dict[str, Any]:
    """The CPU a result was computed on. torch picks its CPU kernels by instruction set
    (``capability``: AVX2, AVX512, ...) and they round differently, so the same seed gives
    another RL run on another CPU (docs/agents.md, "Learning tests")."""
    import os

    import torch

    info: dict[str, Any] = {"model": platform.processor() or platform.machine(),
                            "capability": torch.backends.cpu.get_cpu_capability(),
                            "cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            fields = dict(line.split(":", 1) for line in fh.read(20_000).split("\n\n")[0].splitlines()
                          if ":" in line)
    except OSError:
        return info
    fields = {k.strip(): v.strip() for k, v in fields.items()}
    if fields.get("model name"):
        info["model"] = fields["model name"]
    if fields.get("cpu family") and fields.get("model"):
        info["family_model"] = f"{fields['cpu family']}/{fields['model']}"
    return info
