"""Training and evaluation loops over plans (:mod:`~harness.training.loop`), many training
envs stepped together (:mod:`~harness.training.vec`) and the parameter-shared multi-vessel
loop (:mod:`~harness.training.multi`); their limits (:mod:`~harness.training.limits`).

The public entry points::

    from harness.training.loop import evaluate, train
    result = train(agent, env, plans=100)          # a TrainResult
    print(evaluate(agent, env, plans=100, seed=0).ratd)
"""

from __future__ import annotations

import importlib
from typing import Any

#: the public names, loaded on first use, so that ``harness.training.limits`` stays a light
#: import (the suite schema reads it without loading torch)
_PUBLIC = {name: "harness.training.loop" for name in (
    "EpisodeLearner", "EvalResult", "PlanRecord", "Progress", "TrainingRun", "TrainResult",
    "evaluate", "train")}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'harness.training' has no attribute {name!r}")
