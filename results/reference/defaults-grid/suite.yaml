# Issue #12's grid-world target: `dqn` with its *defaults* (no `params`: the `default`
# preset's `grid` row, `harness list --hyperparameters dqn`), trained on toy-horizontal
# (a new layout every episode), 2 x 400 plans, 5 seeds. Target: dqn >= 80 % on horizontal;
# dqn+sar on vertical >= plain dqn on vertical + 20 points.
# updates_per_step 1 here: the grid row's update_ratio 0.5 makes it half an update per step.
# Results: results/reference/defaults-grid/ (IQM table: `harness leaderboard DIR --summary`), docs/agents.md.
name: defaults-grid
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
agents:
  - {name: dqn}
  - {name: greedy, augmentations: [none]}
  - {name: random, augmentations: [none]}
augmentations: [none, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical]
train: {batches: 2, plans: 400, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 200}

# --seeds 100,101,102,103,104,105,106,107,108,109
