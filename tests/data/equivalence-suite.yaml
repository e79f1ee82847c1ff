# Behaviour-preserving refactors are checked with this suite: run it before and after on the
# same machine and compare the tables (every column but wall_s must be equal):
#   harness run tests/data/equivalence-suite.yaml --out /tmp/eq-before --jobs 2 --no-plots
#   ... change the code ...
#   harness run tests/data/equivalence-suite.yaml --out /tmp/eq-after --jobs 2 --no-plots
# Learned and
# classical agents, with and without SAR, on the grid world and on Halifax with moving
# traffic, 2 seeds, at budgets that take about a minute.
name: equivalence
seeds: [0, 1]
agents:
  - {name: dqn}
  - {name: td3, train_maps: [halifax]}
  - {name: greedy, augmentations: [none]}
  - {name: avoid, augmentations: [none], train_maps: [halifax]}
  - {name: random, augmentations: [none]}
augmentations: [none, sar]
train_maps: [toy-horizontal, halifax]
test_maps: [toy-horizontal, toy-vertical, halifax]
env: {d_max: 0.01, obstacles: 10, traffic: synthetic, traffic_vessels: 10}
train: {batches: 2, plans: 6, test_plans: 5}
evaluate: {plans: 20}
