# A smaller copy of paper-dmax.yaml (five seeds, d_max up to 0.08): about 2.5 - 3 h on 2 cores
# (`--dry-run` estimates it; a C1 cell at d_max 0.08 takes ~30 min on one core of a 2026 EPYC,
# one at 0.01 ~6 min); results/reference/paper-dmax-small/ and docs/results.md come from it
# (that folder still holds an earlier 3-seed run of other defaults). RATD against the
# maximum origin-destination distance d_max on Halifax for VNPLV (DQN, 0.25 updates per step),
# CVN (DDPG, 1 update per step) and the planner-only `greedy`. d_max 0.16 and
# 0.32 are left out to keep the copy short: their plans are 8-16x longer than at 0.02.
name: paper-dmax-small
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: dqn, label: A1}
  - {name: ddpg, label: C1, train: {updates_per_step: 1.0}}
  - {name: greedy, label: planner-only}
augmentations: [none]
planners:
  - {planner: modified-floyd, simplifier: lardp}
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: [0.01, 0.02, 0.04, 0.08], obstacles: 30}
train: {batches: 3, plans: 100, test_plans: 30, updates_per_step: 0.25}
evaluate: {plans: 200}
