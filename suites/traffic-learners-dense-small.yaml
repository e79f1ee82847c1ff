# Issue "Traffic that keeps the rules", the learner study's second try: avoid's failures at
# 200 vessels are ~10 in 100 plans (docs/lab-notes/2026-12-25-reactive-traffic.md), so a
# learner trained on 200 plans meets ~20 of them. Here the residual learner on `avoid` (SAR,
# as `res-avoid` in traffic-learners-small.yaml) trains among 400 vessels (`train_env`) and is
# tested and evaluated among 200, on the same plans as `avoid` and as traffic-learners-small's
# 200-vessel cells (same seeds, env and evaluation budget). Reporting seeds 100 - 104.
# `harness claims DIR` (suites/traffic-learners-dense-small.claims.yaml).
name: traffic-learners-dense-small
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: avoid, augmentations: [none]}
  - {name: residual-td3, label: res-avoid-dense, params: {prior: avoid, critic_burn_in: 1000},
     train_env: {traffic_vessels: 400}, augmentations: [sar]}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: 200, frames: 2,
      traffic_behaviour: [replay, colreg]}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0, keep_untrained: true}
evaluate: {plans: 100}
