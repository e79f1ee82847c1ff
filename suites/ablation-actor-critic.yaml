# Issue #12: what each actor-critic fix does, over 3 seeds (5 did not fit the session), on the budget of
# suites/defaults-halifax.yaml (Halifax, d_max 0.02, 30 obstacles, 2 x 100 plans).
# The `default` preset is all three fixes (l2 = actor_l2 = 0, random_steps 32,
# preact_penalty 0.001): those cells are in results/reference/defaults-halifax; the first two
# without the penalty are results/reference/defaults-halifax-no-preact (the default preset at
# commit 24b3930). Here: the paper's settings, and the default with one fix taken away.
#   paper        preset: paper (L2 0.001 on actor and critic, no warm-up, no penalty)
#   no-warm-up   the default with random_steps 0
#   with-l2      the default with the paper's L2 (l2 = actor_l2 = 0.001)
# Results: results/reference/ablation-actor-critic/ (IQM table: `harness leaderboard DIR --summary`), docs/agents.md.
# Time: the no-warm-up and with-l2 cells took 5 - 12 min each on one thread (2026-12-22, td3's
# nav row with update_ratio 2 and actor lr 3e-4, beside another run), paper cells 1.5 - 3 min.
name: ablation-actor-critic
seeds: [0, 1, 2]
agents:
  - {name: td3, label: td3-paper, params: {preset: paper}}
  - {name: td3, label: td3-no-warm-up, params: {random_steps: 0}}
  - {name: td3, label: td3-with-l2, params: {l2: 0.001, actor_l2: 0.001}}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
