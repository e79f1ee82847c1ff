# The paper's motivating experiment (Section "Path Finding with State-Action Rotation"):
# DQN, DQN+HER and DQN+SAR trained on horizontal 10 x 10 grid maps only, tested on the
# horizontal, vertical and diagonal families.
#
# Full size as in the paper: 200 epochs x (1000 training + 100 test episodes). On this
# machine (2 cores) that is roughly 200 x 1100 episodes x ~15 steps x 3 agents x 3 seeds
# ≈ 30 M small-CNN updates: about 2-3 days. Try it out with
#     harness run suites/paper-toy-sar.yaml --scale 0.02
# or run the smaller copy suites/paper-toy-sar-small.yaml (~10 minutes, the committed results).
# DQN uses the grid-world settings of docs/agents.md (the vessel defaults learn the grid far
# too slowly); the paper does not give its toy-experiment hyper-parameters.
name: paper-toy-sar
seeds: [0, 1, 2]
agents:
  - name: dqn
    label: DQN
    params: {optimizer: adam, lr: 0.002, l2: 0.0, batch_size: 64, dueling: true, double_dqn: true,
             target_update_interval: 50, eps_fraction: 0.2, eps_end: 0.05}
augmentations: [none, her, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal]
train: {batches: 200, plans: 1000, test_plans: 100, updates_per_step: 0.5}
evaluate: {plans: 1000}
