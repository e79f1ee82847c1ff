"""Training and evaluation loops over plans (:mod:`~harness.training.loop`), many training
envs stepped together (:mod:`~harness.training.vec`) and the parameter-shared multi-vessel
loop (:mod:`~harness.training.multi`).

The public entry points::

    from harness.training.loop import evaluate, train
    result = train(agent, env, plans=100)          # a TrainResult
    print(evaluate(agent, env, plans=100, seed=0).ratd)
"""

from harness.training.loop import (
    EpisodeLearner,
    EvalResult,
    PlanRecord,
    Progress,
    TrainResult,
    evaluate,
    train,
)

__all__ = ["EpisodeLearner", "EvalResult", "PlanRecord", "Progress", "TrainResult", "evaluate",
           "train"]
