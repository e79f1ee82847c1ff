"""Built-in agents plugins (import name `harness_plugins.agents`).

The learning agents are declared, not imported (:class:`harness.registry.LazyPlugin`): their
modules import torch, which takes seconds, and ``harness list``, ``harness --help`` or
``harness leaderboard`` need only their names and capabilities."""

from harness.hookspecs import hookimpl
from harness.registry import LazyPlugin

_LEARNS_CONTINUOUS = {"action_types": {"continuous"}, "learns": True}

LEARNERS = [
    LazyPlugin("harness_plugins.agents.dqn:DQN", "dqn",
               "VNPLV: DQN with the original CNN, RMSprop and a hard-copied target network.",
               {"action_types": {"discrete"}, "learns": True}),
    LazyPlugin("harness_plugins.agents.ddpg:DDPG", "ddpg",
               "CVN: DDPG with the original CNN for actor and critic, OU exploration noise.",
               _LEARNS_CONTINUOUS),
    LazyPlugin("harness_plugins.agents.td3:TD3", "td3",
               "TD3: twin critics, delayed policy updates, target-policy smoothing.",
               _LEARNS_CONTINUOUS),
    LazyPlugin("harness_plugins.agents.residual_td3:ResidualTD3", "residual-td3",
               "td3 whose actor learns a correction to ``greedy``'s action.",
               _LEARNS_CONTINUOUS),
    LazyPlugin("harness_plugins.agents.bc:BC", "bc",
               "behaviour cloning of an offline Minari dataset (harness dataset export).",
               {"action_types": {"discrete", "continuous"}, "learns": True}),
]


@hookimpl
def register_agents():
    from harness_plugins.agents.avoid import Avoid
    from harness_plugins.agents.greedy import Greedy
    from harness_plugins.agents.random_agent import RandomAgent

    return [*LEARNERS, RandomAgent, Greedy, Avoid]
