# A smaller copy of paper-generalization.yaml (three seeds, ~0.8 % of the paper's training plans)
# that runs in ~15 minutes on 2 cores (5 min per seed); results/reference/paper-generalization-small/ and docs/results.md
# come from it. Six agents trained on Halifax, tested on Halifax and on the unseen Montreal:
#   A1 VNPLV (DQN) v=0.001   B1 VNPLV v=0.0005   C1 CVN (DDPG) v=0.001
#   A2, B2, C2: the same with State-Action Rotation (SAR).
# Budgets, chosen knowingly: DQN at 0.25 updates per step (at the paper's 1 the default DQN
# degraded after ~150 plans in our measurements, docs/agents.md); DDPG at 1 update per step
# (at 0.25 it had not left random after 400 plans), on fewer plans. Default hyper-parameters.
name: paper-generalization-small
seeds: [0, 1, 2]
agents:
  - {name: dqn, label: A1, augmentations: [none], env: {velocity: 0.001}}
  - {name: dqn, label: B1, augmentations: [none], env: {velocity: 0.0005}}
  - {name: ddpg, label: C1, augmentations: [none], env: {velocity: 0.001}, train: {plans: 100, updates_per_step: 1.0}}
  - {name: dqn, label: A2, augmentations: [sar], env: {velocity: 0.001}}
  - {name: dqn, label: B2, augmentations: [sar], env: {velocity: 0.0005}}
  - {name: ddpg, label: C2, augmentations: [sar], env: {velocity: 0.001}, train: {plans: 100, updates_per_step: 1.0}}
  - {name: greedy, label: planner-only, augmentations: [none]}
  - {name: random, label: random, augmentations: [none]}
augmentations: [none, sar]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 3, plans: 100, test_plans: 30, updates_per_step: 0.25}
evaluate: {plans: 200}
