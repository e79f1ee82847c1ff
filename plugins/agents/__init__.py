"""Built-in agents plugins (import name `harness_plugins.agents`)."""

from harness.hookspecs import hookimpl


@hookimpl
def register_agents():
    from harness_plugins.agents.avoid import Avoid
    from harness_plugins.agents.ddpg import DDPG
    from harness_plugins.agents.dqn import DQN
    from harness_plugins.agents.greedy import Greedy
    from harness_plugins.agents.random_agent import RandomAgent
    from harness_plugins.agents.residual_td3 import ResidualTD3
    from harness_plugins.agents.td3 import TD3

    return [DQN, DDPG, TD3, ResidualTD3, RandomAgent, Greedy, Avoid]
