# The paper's distance experiment (Figure "halifax_same"): RATD against the maximum
# origin-destination distance d_max, VNPLV (DQN) vs CVN (DDPG), trained and tested on
# Halifax with Modified Floyd + LARDP (as the paper's training phase).
# Full size: 6 d_max values x 2 agents x 40 x (1000 + 100) plans; longer plans make this the
# most expensive suite (days on 2 cores). Try it out with
#     harness run suites/paper-dmax.yaml --scale 0.01
# or run the smaller copy suites/paper-dmax-small.yaml (minutes; the committed results).
# `--dry-run` estimate (2026-12-15, a quiet 2-core Intel Xeon, 1 thread per cell; an AVX2-only CPU is ~5x slower): 1 worker 58.6 days (range 19.5 days - 143.1 days); Ray, 32 workers 2.4 days (range 19.2 h - 6.0 days).
name: paper-dmax
seeds: [0, 1, 2, 3, 4]  # at least 5: one seed is never a result (IQM + bootstrap CI over them)
agents:
  - {name: dqn, label: A1}
  - {name: ddpg, label: C1}
augmentations: [none]
planners:
  - {planner: modified-floyd, simplifier: lardp}
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: [0.01, 0.02, 0.04, 0.08, 0.16, 0.32], obstacles: 30}
train: {batches: 40, plans: 1000, test_plans: 100}
evaluate: {plans: 10000}
