# The paper's main experiment (Table "agents", Figure "halifax_montreal"): six agents trained
# on Halifax and tested on Halifax and on the unseen Montreal map.
#   A1 VNPLV (DQN) v=0.001   B1 VNPLV v=0.0005   C1 CVN (DDPG) v=0.001
#   A2, B2, C2: the same with State-Action Rotation (SAR).
# Full size as in the paper: 40 batches x (1000 training + 100 test plans), final test on
# 10,000 plans. The paper CNN costs ~1.9 GFLOP per update at batch 32; at ~40 DQN / ~20 DDPG
# updates per second on 2 cores, one cell at this size (~2 M steps) takes ~15-30 hours.
# Try it out with
#     harness run suites/paper-generalization.yaml --scale 0.01
# or run the smaller copy suites/paper-generalization-small.yaml (minutes; the committed results).
# `--dry-run` estimate (2026-12-15, a quiet 2-core Intel Xeon, 1 thread per cell; an AVX2-only CPU is ~5x slower): 1 worker 12.5 days (range 4.2 days - 31.3 days); Ray, 32 workers 16.5 h (range 5.5 h - 41.2 h).
name: paper-generalization
seeds: [0, 1, 2, 3, 4]  # at least 5: one seed is never a result (IQM + bootstrap CI over them)
agents:
  - {name: dqn, label: A1, augmentations: [none], env: {velocity: 0.001}}
  - {name: dqn, label: B1, augmentations: [none], env: {velocity: 0.0005}}
  - {name: ddpg, label: C1, augmentations: [none], env: {velocity: 0.001}}
  - {name: dqn, label: A2, augmentations: [sar], env: {velocity: 0.001}}
  - {name: dqn, label: B2, augmentations: [sar], env: {velocity: 0.0005}}
  - {name: ddpg, label: C2, augmentations: [sar], env: {velocity: 0.001}}
  - {name: greedy, label: planner-only, augmentations: [none]}
  - {name: random, label: random, augmentations: [none]}
augmentations: [none, sar]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 40, plans: 1000, test_plans: 100}
evaluate: {plans: 10000}
