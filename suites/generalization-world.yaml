# Issue #22: cross-harbour generalisation beyond Halifax -> Montreal. Train on Halifax (the
# paper's map) and, as a second condition, on a mix of three catalogue harbours of other
# coast types (`mix3`: Boston's islands, the Oslofjord, Hong Kong; plans handed out in turn,
# `{name: mix}` in docs/maps.md); test on Halifax, Montreal and every harbour of the
# catalogue (`harness map list`). VNPLV (dqn) and CVN (ddpg) with their defaults, with and
# without SAR, and the planner-follower `greedy`, 5 seeds. The generalisation gap per harbour
# (train-map RATD minus test-map RATD, with its interval) is in summary.csv
# (`generalisation_gap`) and docs/results.md.
# Budget: 20 batches x (500 training + 50 test plans), 1,000 evaluation plans per map.
# A small copy that runs on 2 cores: suites/generalization-world-small.yaml.
# Estimate: `harness run suites/generalization-world.yaml --dry-run`.
name: generalization-world
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: dqn}
  - {name: ddpg}
  - {name: greedy, augmentations: [none], train_maps: [halifax]}
augmentations: [none, sar]
train_maps:
  - halifax
  - {name: mix, label: mix3, params: {maps: [boston, oslofjord, hong-kong]}}
test_maps: [halifax, montreal, boston, new-york, st-johns, vancouver, rotterdam, elbe,
            trondheimsfjord, oslofjord, singapore, sydney, bosphorus, hong-kong, san-francisco]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 20, plans: 500, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 1000}
