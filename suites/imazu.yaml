# Imazu (issue #18): the classical avoider, the planner-follower and the learners trained on
# Halifax with moving traffic (50 and 200 synthetic vessels, views of 2 frames), tested on
# Halifax and on the 22 Imazu encounter situations (Imazu 1987; one to three target ships on
# collision courses) on open water and placed in Halifax's Bedford Basin, with the kinematic vessel (the paper's) and with Nomoto
# steering under a heading autopilot (the small vessel). The small copy (imazu-small.yaml)
# has one traffic density and no td3. Per-scenario outcomes: DIR/scenarios.csv.
name: imazu
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: greedy}
  - {name: avoid}
  - {name: dqn}
  - {name: ddpg}
  - {name: td3}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax, imazu, {name: imazu, label: imazu-bedford, params: {map: halifax, center: [-63.64, 44.69]}}]
env:
  d_max: 0.02
  obstacles: 30
  traffic: synthetic
  traffic_vessels: [50, 200]
  frames: 2
  dynamics: [kinematic, nomoto]
train: {batches: 4, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 200}
