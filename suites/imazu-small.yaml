# The small copy of suites/imazu.yaml (read its header): agents trained on Halifax with 50
# moving synthetic vessels (halifax-traffic-small's middle density, views of 2 frames), tested
# on Halifax and on the 22 Imazu encounter situations on open water and in Halifax's Bedford
# Basin (the one spot of the Halifax map where all 22 fit on water), with the kinematic
# vessel (the paper's) and with Nomoto steering (the small vessel under a heading autopilot).
# 5 seeds, 40 cells, ~52 min on 2 cores. Results: results/reference/imazu-small/, docs/results.md
# ("Imazu encounters").
name: imazu-small
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: greedy}
  - {name: avoid}
  - {name: dqn}
  - {name: ddpg}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, imazu, {name: imazu, label: imazu-bedford, params: {map: halifax, center: [-63.64, 44.69]}}]
env:
  d_max: 0.02
  obstacles: 30
  traffic: synthetic
  traffic_vessels: 50
  frames: 2
  dynamics: [kinematic, nomoto]
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
