# A smaller copy of paper-toy-sar.yaml (results/reference/paper-toy-sar-small/ and
# docs/results.md come from it): DQN, DQN+HER and DQN+SAR trained on horizontal 10 x 10
# grid maps only (a new layout every episode), tested on the horizontal, vertical and
# diagonal families; greedy (the planner-follower) and random on the same plans.
#
# DQN with its defaults (no `params`: the `default` preset's `grid` row, `harness list
# --hyperparameters dqn`). Budget: the one issue #12's grid targets are stated at, 2 batches
# x (400 training + 50 test plans), one update per step (x the grid row's update_ratio), the
# best batch kept by test RATD, then 200 evaluation plans per family; 5 seeds.
# The paper: 200 x (1000 + 100) episodes.
name: paper-toy-sar-small
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
agents:
  - {name: dqn, label: DQN}
  - {name: greedy, label: planner-only, augmentations: [none]}
  - {name: random, label: random, augmentations: [none]}
augmentations: [none, her, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal]
train: {batches: 2, plans: 400, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 200}

# --seeds 100,101,102,103,104,105,106,107,108,109,110,111,112,113,114,115,116,117,118,119
