# Halifax traffic with the rules of the road: the classical agents `greedy` and `avoid` among
# 50 or 200 synthetic vessels that replay their record (`traffic_behaviour: replay`, as in
# halifax-traffic-small) or keep the rules (`colreg`: they give way, stand on and rejoin their
# record; docs/environments.md "Reactive traffic"), 30 static obstacles, views of 2 frames,
# 100 evaluation plans, reporting seeds 100 - 104 (seeds that tuned nothing). Every cell scores
# the own ship's encounters per COLREG rule (rule_8 ... rule_17 in leaderboard.csv and
# summary.csv; the rule table: docs/reference/colregs.md). Results:
# results/reference/halifax-traffic-rules-small/, docs/results.md ("Traffic that keeps the rules").
name: halifax-traffic-rules-small
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: greedy, augmentations: [none]}
  - {name: avoid, augmentations: [none]}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: [50, 200], frames: 2,
      traffic_behaviour: [replay, colreg]}
train: {batches: 2, plans: 100, test_plans: 50}
evaluate: {plans: 100}
