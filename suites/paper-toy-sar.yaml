# The paper's motivating experiment (Section "Path Finding with State-Action Rotation"):
# DQN, DQN+HER and DQN+SAR trained on horizontal 10 x 10 grid maps only, tested on the
# horizontal, vertical and diagonal families.
#
# Full size as in the paper: 200 epochs x (1000 training + 100 test episodes). On this
# machine (2 cores) that is roughly 200 x 1100 episodes x ~15 steps x 3 agents x 5 seeds
# ≈ 50 M steps at half an update each: about 4-5 days. Try it out with
#     harness run suites/paper-toy-sar.yaml --scale 0.02
# or run the smaller copy suites/paper-toy-sar-small.yaml (~10 minutes, the committed results).
# DQN with its defaults (the `default` preset's grid row, whose update_ratio 0.5 halves the
# suite's one update per step); the paper does not give its toy-experiment hyper-parameters.
# `--dry-run` estimate (2026-12-15, a quiet 2-core Intel Xeon, 1 thread per cell; an AVX2-only CPU is ~5x slower): 1 worker 3.6 days (range 2.2 days - 5.8 days); Ray, 32 workers 6.6 h (range 4.0 h - 10.6 h).
name: paper-toy-sar
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: dqn, label: DQN}
augmentations: [none, her, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal]
train: {batches: 200, plans: 1000, test_plans: 100, updates_per_step: 1.0}
evaluate: {plans: 1000}
