# Protocol v1, track traffic-halifax: Halifax with 30 static obstacles and 50 or 200 synthetic
# vessels that replay their record or keep the rules of the road, views of 2 frames; every
# cell scores its encounters per COLREG rule. Fixed: everything but the agents (their names,
# hyper-parameters and augmentations); the entries below are the references.
name: traffic-halifax
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: greedy, augmentations: [none]}
  - {name: avoid, augmentations: [none]}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: [50, 200], frames: 2,
      traffic_behaviour: [replay, colreg]}
train: {batches: 2, plans: 100, test_plans: 50}
evaluate: {plans: 100}
