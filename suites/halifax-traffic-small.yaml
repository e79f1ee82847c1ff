# The small copy of suites/halifax-traffic.yaml (read its header): Halifax with the paper's 30
# static obstacles and 0, 50 or 200 moving synthetic vessels (traffic_vessels: 0 is today's
# static task), views of 2 frames (the traffic now and one step ago: agents can see motion;
# `avoid` uses it), the defaults-halifax budget (2 batches x 100 training plans, best batch by 50
# test plans), 100 evaluation plans, 5 seeds. Results: results/reference/halifax-traffic-small/,
# docs/results.md ("Moving traffic"). Estimate (`harness run suites/halifax-traffic-small.yaml
# --dry-run --jobs 2`): 2.6 h on 2 jobs, measured on a busy machine (the 30 classical cells: 1 min;
# the 60 learned cells took ~2.2 h on 2 cores).
name: halifax-traffic-small
seeds: [0, 1, 2, 3, 4]
agents:
  - {name: greedy, augmentations: [none]}
  - {name: avoid, augmentations: [none]}
  - {name: dqn}
  - {name: ddpg}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: [0, 50, 200], frames: 2}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0}
evaluate: {plans: 100}
