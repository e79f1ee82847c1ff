# Issue #12's "above the planner-follower", with SAR: does State-Action Rotation help the
# residual agents of long-halifax (td3 learning a correction to greedy's action) make fewer
# new mistakes on the unseen Montreal? long-halifax's setting, budget and plans exactly
# (d_max 0.02, 30 obstacles, 4 batches of 100 training plans, the best batch kept by 50 test
# plans, 100 evaluation plans per map, seeds 0 - 4): evaluation plans depend only on the seed,
# map and env setting, so these cells sail long-halifax's plans and compare with its cells
# (and with its 1,000-plan files, harness more-plans) plan for plan. greedy is here so that
# `harness compare` has it in the same folder (its cells are long-halifax's to the digit).
# Estimate: `harness run suites/long-halifax-sar.yaml --dry-run`; measured: docs/agents.md.
# Result (results/reference/long-halifax-sar/, IQM Halifax / Montreal, 100 plans; 1,000 plans per
# seed in more-plans/): residual-td3 + SAR 90.7 / 98.7 (1,000: 88.1 / 98.7, greedy's level),
# residual-td3-s0.5 + SAR 91.7 / 99.3 (1,000: 91.4 / 99.2) against greedy's 88.0 / 99.0
# (1,000: 88.2 / 98.9): above greedy on both maps by IQM, +3.2 [-0.9, +5.4] / +0.3 [-0.1, +0.6]
# on 1,000 plans, not decided (docs/agents.md, "residual-td3 with SAR").
name: long-halifax-sar
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: residual-td3, augmentations: [sar]}
  - {name: residual-td3, label: residual-td3-s0.5, params: {residual_scale: 0.5}, augmentations: [sar]}
  - {name: greedy, augmentations: [none]}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 4, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
