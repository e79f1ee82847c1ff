# A smaller copy of paper-dmax.yaml (five seeds, d_max up to 0.08): 2.6 h on 2 cores with
# --jobs 2 --threads 1 on an almost quiet 2026 EPYC (2026-12-22; `--dry-run` says 2.4 h): a C1
# cell took 7 - 10 min at d_max 0.01, 9 - 15 at 0.02, 14 - 19 at 0.04 and 16 - 24 at 0.08 on one
# core (up to 34 min beside other jobs, when the suite took ~4 h); A1 and
# planner-only cells take 1 - 3 min); results/reference/paper-dmax-small/ (5 seeds, 2026-12-22)
# and docs/results.md come from it. RATD against the
# maximum origin-destination distance d_max on Halifax for VNPLV (DQN, 0.25 updates per step),
# CVN (DDPG, 1 update per step) and the planner-only `greedy`. d_max 0.16 and
# 0.32 are left out to keep the copy short: their plans are 8-16x longer than at 0.02.
# Seeds 0 - 4 tuned the agents' defaults (docs/lab-notes/2026-12-23-defaults-over-seeds.md): report a
# claim on seeds that tuned nothing, e.g. `harness run THIS --seeds 100-119`.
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
