# The planner claims without a learner: the planner-follower `greedy` on each planner pair
# of paper-planners-small, on 1,000 evaluation plans per seed, so the planner's effect is
# measured apart from the learner's (issue "The paper's claims, decided").
name: paper-planners-greedy
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
agents:
  - {name: greedy, label: planner-only}
augmentations: [none]
planners:
  - {planner: floyd, simplifier: rdp}
  - {planner: floyd, simplifier: lardp}
  - {planner: modified-floyd, simplifier: rdp}
  - {planner: modified-floyd, simplifier: lardp}
train_maps: [montreal]
test_maps: [montreal, halifax]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 1, plans: 1, test_plans: 1}
evaluate: {plans: 1000}

# --seeds 100,101,102,103,104,105,106,107,108,109,110,111,112,113,114,115,116,117,118,119
