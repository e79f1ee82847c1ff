# Moving traffic (issue "traffic that moves"): what replayed vessels do to each agent's RATD,
# collision and near-miss rates. Halifax with the paper's 30 static obstacles plus 0 (the
# paper's static task), 50 ("moderate") or 200 ("busy harbour") synthetic vessels sailing
# planner paths between random water points at 5 - 15 kn, 20 s per step (docs/environments.md,
# "Moving traffic"); the classical look-ahead avoider, the planner-follower and the learned
# agents with and without SAR, trained and tested on the same traffic record (plans start at
# different times in it). frames: 2 (the view now and one step ago) lets an agent see motion;
# `avoid` extrapolates it (frames: 1 is today's observation). 5 seeds; the long-halifax budget.
# Small copy: suites/halifax-traffic-small.yaml. Estimate: `harness run SUITE --dry-run`.
name: halifax-traffic
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: greedy, augmentations: [none]}
  - {name: avoid, augmentations: [none]}
  - {name: dqn}
  - {name: ddpg}
  - {name: td3}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax, montreal]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: [0, 50, 200], frames: 2}
train: {batches: 10, plans: 200, test_plans: 100, updates_per_step: 1.0}
evaluate: {plans: 500}
