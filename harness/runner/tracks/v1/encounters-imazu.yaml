# Protocol v1, track encounters-imazu: the 22 Imazu situations, targets replayed or keeping the
# rules, at the default start and starting outside the 500 m domain (imazu-wide), trained on
# Halifax with 50 vessels. Fixed: everything but the agents (their names, hyper-parameters and
# augmentations); the entries below are the references.
name: encounters-imazu
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: greedy}
  - {name: avoid}
augmentations: [none]
train_maps: [halifax]
test_maps: [imazu, {name: imazu, label: imazu-wide, params: {tcpa_steps: 32, map_params: {bbox: [-63.6, -63.4, 44.2, 44.4]}}}]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: 50, frames: 2,
      traffic_behaviour: [replay, colreg]}
train: {batches: 2, plans: 100, test_plans: 50}
evaluate: {plans: 100}
