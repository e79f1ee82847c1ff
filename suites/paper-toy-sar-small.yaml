# A smaller copy of paper-toy-sar.yaml that runs in ~10 minutes on 2 cores (the results in
# results/reference/paper-toy-sar-small/ and docs/results.md come from it):
# DQN, DQN+HER and DQN+SAR trained on horizontal 10 x 10 grid maps only (a new layout every
# episode), tested on the horizontal, vertical and diagonal families.
#
# Budget: 4 batches x (300 training + 100 test plans) at 0.5 updates per step, the best batch
# kept by test RATD, then 500 evaluation plans per family; the paper: 200 x (1000 + 100).
# DQN uses the grid-world settings of docs/agents.md: the vessel defaults (RMSprop 0.00025,
# L2 0.001, target copy every 200 updates) learn the grid far too slowly for this budget.
name: paper-toy-sar-small
seeds: [0, 1, 2]
agents:
  - name: dqn
    label: DQN
    params: {optimizer: adam, lr: 0.002, l2: 0.0, batch_size: 64, dueling: true, double_dqn: true,
             target_update_interval: 50, eps_fraction: 0.2, eps_end: 0.05}
augmentations: [none, her, sar]
train_maps: [toy-horizontal]
test_maps: [toy-horizontal, toy-vertical, toy-diagonal]
train: {batches: 4, plans: 300, test_plans: 100, updates_per_step: 0.5}
evaluate: {plans: 500}
