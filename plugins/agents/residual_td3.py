"""``residual-td3`` — td3 that learns a correction to ``greedy`` (residual policy learning),
or to ``avoid`` (``prior: avoid``).

The action is ``clip(greedy(s) + tanh(actor(s)), -1, 1)``: ``greedy``'s step toward the
planner's intermediate goal in the local view, plus what the actor has learned to add (Silver
et al. 2018, "Residual Policy Learning"; Johannink et al. 2019, "Residual Reinforcement
Learning for Robot Control"). The actor's last layer starts at zero, so before learning the
agent sails as ``greedy``; what it learns is where to leave greedy's line (an obstacle or a
shore in the way). Everything else is td3 (:mod:`harness_plugins.agents.td3`) with td3's
reviewed hyper-parameter table; the prior is ``TD3Config.prior``, so ``{name: td3, params:
{prior: greedy}}`` is the same agent. ``preset: paper`` gives the paper's TD3 settings with
the prior. Continuous actions on agent-centred views (VesselNav) only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from harness.agents import HyperparameterTable, hp
from harness_plugins.agents.td3 import HYPERPARAMETERS, TD3, TD3Config

__all__ = ["HYPERPARAMETERS", "ResidualTD3", "ResidualTD3Config"]


@dataclass
class ResidualTD3Config(TD3Config):
    prior: str = hp("greedy", "residual policy: 'greedy' or 'avoid' (the actor's tanh output is added to that classical agent's action and clipped; the actor's last layer starts at zero) or 'none' (plain td3)")

    _agent: ClassVar[str] = "residual-td3"


class ResidualTD3(TD3):
    """td3 whose actor learns a correction to ``greedy``'s action."""

    name: ClassVar[str] = "residual-td3"
    Config: ClassVar[type] = ResidualTD3Config
    #: td3's reviewed table itself (measured with the prior: docs/agents.md, "residual-td3 at
    #: 4 x 100 plans"), so a td3 row change reaches both
    hyperparameter_table: ClassVar[HyperparameterTable] = HYPERPARAMETERS
