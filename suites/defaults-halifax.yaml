# Issue #12's Halifax target: the built-in agents with their *defaults* (no `params`: the
# `default` preset's `nav` row, `harness list --hyperparameters dqn|ddpg|td3`), 5 seeds.
# Target: IQM RATD >= 60 % for dqn, ddpg and td3; no td3 seed below 40 %; at least 4 of 5
# ddpg seeds above 40 %. greedy (the planner-follower) and random on the same plans.
# Results: results/reference/defaults-halifax/ (IQM table: `harness leaderboard DIR --summary`), docs/agents.md.
# Seeds 0 - 4 tuned the agents' defaults (docs/lab-notes/2026-12-23-defaults-over-seeds.md): report a
# claim on seeds that tuned nothing, e.g. `harness run THIS --seeds 100-119`.
name: defaults-halifax
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: dqn}
  - {name: ddpg}
  - {name: td3}
  - {name: residual-td3}  # added 2026-12-23: td3 learning a correction to greedy (docs/agents.md)
  - {name: greedy}
  - {name: avoid}    # the classical look-ahead avoider (issue #17): a stronger non-learning reference
  - {name: random}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
