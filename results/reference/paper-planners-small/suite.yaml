# A smaller copy of paper-planners.yaml (five seeds) that runs in ~13 minutes on 2 cores;
# results/reference/paper-planners-small/ and docs/results.md come from it. Floyd / Modified-Floyd x
# RDP / Land-Attended RDP on Montreal, with VNPLV (DQN, 0.25 updates per step, default
# hyper-parameters) and the planner-only `greedy` agent, whose RATD isolates the planner.
name: paper-planners-small
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
agents:
  - {name: dqn, label: A1}
  - {name: greedy, label: planner-only}
augmentations: [none]
planners:
  - {planner: floyd, simplifier: rdp}
  - {planner: floyd, simplifier: lardp}
  - {planner: modified-floyd, simplifier: rdp}
  - {planner: modified-floyd, simplifier: lardp}
train_maps: [montreal]
test_maps: [montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 3, plans: 100, test_plans: 30, updates_per_step: 0.25}
evaluate: {plans: 500}

# --seeds 100,101,102,103,104,105,106,107,108,109,110,111,112,113,114,115,116,117,118,119
