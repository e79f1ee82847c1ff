# A smaller copy of paper-generalization.yaml (results/reference/paper-generalization-small/
# and docs/results.md come from it). Agents trained on Halifax, tested on Halifax and on the
# unseen Montreal:
#   A1 VNPLV (DQN) v=0.001   C1 CVN (DDPG) v=0.001   A2, C2: the same with State-Action
#   Rotation (SAR);  TD3 (not in the paper) v=0.001. The slower B1/B2 (v=0.0005: plans twice
#   as many steps, the most expensive cells) are in the full suite only since the 5-seed rerun.
# Every agent with its defaults (the `default` preset's `nav` row: `harness list
# --hyperparameters dqn|ddpg|td3`). Budget: the one issue #12's Halifax targets are stated
# at, 2 batches x (100 training + 50 test plans), one update per step (x each agent's
# update_ratio), best batch kept, 100 evaluation plans per map; 5 seeds. The paper: 40 x
# (1000 + 100) plans, 10,000 evaluation plans.
name: paper-generalization-small
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
agents:
  - {name: dqn, label: A1, augmentations: [none], env: {velocity: 0.001}}
  - {name: dqn, label: B1, augmentations: [none], env: {velocity: 0.0005}}
  - {name: ddpg, label: C1, augmentations: [none], env: {velocity: 0.001}}
  - {name: dqn, label: A2, augmentations: [sar], env: {velocity: 0.001}}
  - {name: dqn, label: B2, augmentations: [sar], env: {velocity: 0.0005}}
  - {name: ddpg, label: C2, augmentations: [sar], env: {velocity: 0.001}}
  - {name: td3, label: TD3, augmentations: [none], env: {velocity: 0.001}}
  - {name: greedy, label: planner-only, augmentations: [none]}
  - {name: random, label: random, augmentations: [none]}
augmentations: [none, sar]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}

# --seeds 100,101,102,103,104,105,106,107,108,109,110,111,112,113,114,115,116,117,118,119
