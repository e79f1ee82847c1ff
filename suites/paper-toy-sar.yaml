# The paper's motivating experiment (Section "Path Finding with State-Action Rotation"):
# DQN, DQN+HER and DQN+SAR trained on horizontal 10 x 10 grid maps only, tested on the
# horizontal, vertical and diagonal families.
#
# Full size as in the paper: 200 epochs x (1000 training + 100 test episodes). On this
# machine (2 cores) that is roughly 200 x 1100 episodes x ~15 steps x 3 agents x 3 seeds
# ≈ 30 M small-CNN updates: about 2-3 days. Try it out with
#     harness run suites/paper-toy-sar.yaml --scale 0.02     (≈ 10 minutes)
name: paper-toy-sar
seeds: [0, 1, 2]
agents:
  - {name: dqn, label: DQN}
augmentations: [none, her, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal]
train: {batches: 200, plans: 1000, test_plans: 100}
evaluate: {plans: 1000}
