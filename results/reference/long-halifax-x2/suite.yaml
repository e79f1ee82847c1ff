# Issue #12's "above the planner-follower", second try: long-halifax (d_max 0.02, 30 obstacles,
# the agents' defaults, 100 evaluation plans per map, 5 seeds) with twice its training budget
# for ddpg, the learned agent that came closest there (4 x 100 plans: Halifax IQM 84.0 against
# greedy's 88.0, Montreal 97.0 against 99.0): 8 batches of 100 plans, the best batch kept by
# 50 test plans. greedy on the same plans (its cells do not depend on the training budget).
# Estimate: `harness run suites/long-halifax-x2.yaml --dry-run`; measured: docs/agents.md.
name: long-halifax-x2
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: ddpg}
  - {name: greedy}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 8, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
