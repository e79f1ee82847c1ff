# The paper's planner ablation on Montreal: Floyd / Modified-Floyd x RDP / LARDP
# (paper: LARDP +4.58 % RATD on average, Modified Floyd +4.42 %).
# Full size: 4 planner pairs x 2 agents x 40 x (1000 + 100) plans on Montreal.
# Try it out with
#     harness run suites/paper-planners.yaml --scale 0.01
# or run the smaller copy suites/paper-planners-small.yaml (minutes; the committed results).
# `--dry-run` estimate (2026-12-15, a quiet 2-core Intel Xeon, 1 thread per cell; an AVX2-only CPU is ~5x slower): 1 worker 17.0 days (range 5.7 days - 42.5 days); Ray, 32 workers 16.5 h (range 5.5 h - 41.2 h).
name: paper-planners
seeds: [0, 1, 2, 3, 4]  # at least 5: one seed is never a result (IQM + bootstrap CI over them)
agents:
  - {name: dqn, label: A1}
  - {name: ddpg, label: C1}
  - {name: greedy, label: planner-only}
augmentations: [none]
planners:
  - {planner: floyd, simplifier: rdp}
  - {planner: floyd, simplifier: lardp}
  - {planner: modified-floyd, simplifier: rdp}
  - {planner: modified-floyd, simplifier: lardp}
train_maps: [montreal]
test_maps: [montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 40, plans: 1000, test_plans: 100}
evaluate: {plans: 10000}
