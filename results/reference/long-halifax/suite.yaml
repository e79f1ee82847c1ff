# Issue #12's "above the planner-follower" run: is the best learned agent, with a longer
# budget, at least as good as `greedy` (which follows the plan and does not learn) on Halifax
# and on the unseen Montreal? The defaults-halifax setting (d_max 0.02, 30 obstacles, the
# agents' defaults) with twice its training plans: 4 batches of 100 plans, the best batch
# kept by 50 test plans, 100 evaluation plans per map, 5 seeds (~50 min of one core per
# learned agent). ddpg is the learned agent with the best IQM at the short budget
# (docs/agents.md), dqn the other default; greedy on the same plans.
# Estimate: `harness run suites/long-halifax.yaml --dry-run`; measured: docs/agents.md.
name: long-halifax
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: ddpg}
  - {name: dqn}      # added 2026-12-22: the dqn nav row with lr 1e-3 (docs/agents.md)
  - {name: greedy}
  - {name: avoid}    # the classical look-ahead avoider (issue #17): a stronger non-learning reference
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 4, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
