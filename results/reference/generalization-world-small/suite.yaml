# The small copy of suites/generalization-world.yaml (read its header): the defaults-halifax
# budget (2 batches x 100 training plans, best batch by 50 test plans), 50 evaluation plans on
# each of the 15 maps, 5 seeds. Results: results/reference/generalization-world-small/.
# Estimate: `harness run suites/generalization-world-small.yaml --dry-run`.
name: generalization-world-small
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
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 50}
