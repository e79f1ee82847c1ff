# Issue #12's "above the planner-follower" run: is the best learned agent, with a longer
# budget, at least as good as `greedy` (which follows the plan and does not learn) on Halifax
# and on the unseen Montreal? The defaults-halifax setting (d_max 0.02, 30 obstacles, the
# agents' defaults) with twice its training plans: 4 batches of 100 plans, the best batch
# kept by 50 test plans, 100 evaluation plans per map, 5 seeds (~50 min of one core per
# learned agent). ddpg was the learned agent with the best IQM at the short budget when this
# suite was written, dqn the other default; td3 (best at the short budget since its actor lr
# 3e-4, 2026-12-22) was added later, and residual-td3 (td3 learning a correction to greedy's
# action, 2026-12-23; also with the residual bounded by residual_scale 0.5); greedy on the
# same plans.
# Estimate: `harness run suites/long-halifax.yaml --dry-run`; measured: docs/agents.md.
# Result (results/reference/long-halifax/, IQM Halifax / Montreal): ddpg 84.0 / 97.0, td3
# 84.3 / 96.3, dqn 76.0 / 94.3, residual-td3 89.7 / 98.3 (bounded: 90.7 / 98.3) against
# greedy's 88.0 / 99.0: at greedy's level only with greedy as the prior, +1.7 / -0.7 (bounded
# +2.7 / -0.7), not distinguishable; on 1,000 plans per seed (harness more-plans) +0.5 / -0.8
# (Montreal below greedy) and, bounded, +1.1 / -0.1: at greedy's level, not above (docs/agents.md).
# Trained with SAR (suites/long-halifax-sar.yaml, the same plans), the bounded residual is
# above greedy on both maps: 91.4 / 99.2 on 1,000 plans per seed, +3.2 / +0.3, not decided.
name: long-halifax
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: ddpg}
  - {name: dqn}      # added 2026-12-22: the dqn nav row with lr 1e-3 (docs/agents.md)
  - {name: td3}      # added 2026-12-22: the td3 nav row with actor lr 3e-4 (docs/agents.md)
  - {name: residual-td3}  # added 2026-12-23: td3 learning a correction to greedy (docs/agents.md)
  - {name: residual-td3, label: residual-td3-s0.5, params: {residual_scale: 0.5}}  # added 2026-12-23: the residual bounded to half the action range (docs/agents.md)
  - {name: greedy}
  - {name: avoid}    # the classical look-ahead avoider (issue #17): a stronger non-learning reference
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 4, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
