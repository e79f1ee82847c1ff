# Issue #22, "difficulty per harbour": the planner-follower `greedy`, the look-ahead avoider
# `avoid` (issue #17) and `random` on every map
# of the harbour catalogue (`harness map list`) and the paper's two, 5 seeds x 100 plans per
# map, the defaults-halifax setting (d_max 0.02, 30 obstacles, Floyd + RDP). Neither agent
# learns, so the train map only names the cells. With `harness difficulty DIR`
# (planned-path length, tortuosity, plans that pass near land) it makes the difficulty table
# of docs/maps.md; results: results/reference/harbours/.
# Estimate: `harness run suites/harbours.yaml --dry-run`.
name: harbours
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: greedy}
  - {name: avoid}
  - {name: random}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, montreal, boston, new-york, st-johns, vancouver, rotterdam, elbe,
            trondheimsfjord, oslofjord, singapore, sydney, bosphorus, hong-kong, san-francisco]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 1, plans: 1, test_plans: 1}
evaluate: {plans: 100}
