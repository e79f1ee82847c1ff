# The README's main job: a small but real cross-map suite, about 10 minutes on 2 cores.
#
#  1. The paper's motivating experiment in miniature: DQN with and without SAR, trained on
#     horizontal 10 x 10 grid maps only, tested on horizontal, vertical and diagonal maps.
#  2. Halifax -> Montreal: VNPLV (DQN) and CVN (DDPG), with and without SAR, trained on
#     Halifax and tested on Halifax and the unseen Montreal, next to `random` (the floor),
#     `greedy` (steers at the planner's goal: what the planner alone gives) and `avoid`
#     (greedy that refuses headings running into what it sees: the classical avoider).
#
# Budgets, chosen knowingly: the paper CNN costs ~1.7 GFLOP per update at batch 32, so the
# gradient updates, not the simulator, bound the run. `updates_per_step: 0.25` quarters them
# (the paper: 1); `precision: auto` uses bf16 autocast where the CPU has AMX/AVX512-BF16.
# Paper size is 40 x (1000 + 100) plans per cell: see suites/paper-*.yaml.
name: quick
seeds: [0]
agents:
  # the grid world: DQN with its defaults (the `default` preset's grid row, `harness list
  # --hyperparameters dqn`: its update_ratio 0.5 makes one update per step half an update),
  # more plans than on Halifax
  - name: dqn
    label: DQN
    train_maps: [toy-horizontal]
    train: {batches: 2, plans: 600, updates_per_step: 1.0}
  - {name: dqn, label: VNPLV, train_maps: [halifax], params: {precision: auto}}
  # CVN needs the paper's one update per step (at 0.25 it had not left random after 400
  # plans, docs/agents.md): fewer plans, more updates
  - {name: ddpg, label: CVN, train_maps: [halifax], params: {precision: auto},
     train: {plans: 100, updates_per_step: 1.0}}
  - {name: greedy, label: planner-only, augmentations: [none]}
  # the classical look-ahead avoider (issue #17): the non-learning bar on real maps
  - {name: avoid, label: avoid, augmentations: [none], train_maps: [halifax]}
  - {name: random, label: random, augmentations: [none]}
augmentations: [none, sar]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [toy-horizontal, halifax]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal, halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 150, test_plans: 30, updates_per_step: 0.25}
evaluate: {plans: 100}

# --seeds 0,1,2,3,4
