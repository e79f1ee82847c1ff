# Protocol v1, track static-halifax-montreal: learn to navigate Halifax among 30 static obstacles
# and sail the unseen Montreal (the paper's generalisation task). Fixed: the maps, the planner
# pair, the env, the budget (2 batches x 100 training plans, best batch by 50 test plans), 100
# evaluation plans per test map and the seeds 100 - 104. A submission changes the agents only
# (their names, hyper-parameters and augmentations); the entries below are the references.
name: static-halifax-montreal
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: random}
  - {name: greedy}
  - {name: avoid}
augmentations: [none]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
