# Issue #12: what each actor-critic fix does, one factor at a time, over 5 seeds, on the
# budget of suites/defaults-halifax.yaml (Halifax, d_max 0.02, 30 obstacles, 2 x 100 plans).
# Both fixes together are the `default` preset: those cells are in defaults-halifax (same
# seeds, the same evaluation plans: plans depend only on the seed, map and env settings).
#   paper      preset: paper (L2 0.001 on actor and critic, no warm-up): the CVN settings
#   no-l2      the paper's, with l2 = actor_l2 = 0
#   warm-up    the paper's, with random_steps = 32 (uniform-random actions first)
# Results: results/reference/ablation-actor-critic/ (scripts/iqm_table.py), docs/agents.md.
name: ablation-actor-critic
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: td3, label: td3-paper, params: {preset: paper}}
  - {name: td3, label: td3-no-l2, params: {preset: paper, l2: 0.0, actor_l2: 0.0}}
  - {name: td3, label: td3-warm-up, params: {preset: paper, random_steps: 32}}
  - {name: ddpg, label: ddpg-paper, params: {preset: paper}}
  - {name: ddpg, label: ddpg-no-l2, params: {preset: paper, l2: 0.0, actor_l2: 0.0}}
  - {name: ddpg, label: ddpg-warm-up, params: {preset: paper, random_steps: 32}}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
