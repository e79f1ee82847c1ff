# Can a learned agent beat the classical `avoid` in traffic? (issue "Traffic that keeps the
# rules"). The learner is a residual on `avoid` (`residual-td3` with `prior: avoid`: before
# learning it sails as avoid, docs/agents.md), with SAR, and without SAR but with the COLREG
# reward term (`reward_colreg: 1`, an agent-level env setting; the rules are not mirror
# symmetric, so no SAR there); the bar is `avoid` itself. Halifax with
# 30 static obstacles, 0, 50 or 200 synthetic vessels that replay their record or keep the rules
# (`traffic_behaviour`; with 0 vessels both are the static task, run once: `exclude`), views of 2 frames, the
# halifax-traffic-small budget (2 batches x 100 training plans, best batch by 50 test plans),
# 100 evaluation plans, reporting seeds 100 - 104 (nothing was tuned on them). `keep_untrained`:
# the agent before training (avoid itself) is a candidate for the kept batch, on the same test plans.
# `critic_burn_in: 1000`: the first 1,000 of the ~2,200 updates of batch 1 train the critics only
# (without it the residual left its prior in batch 1, 96 -> 64 % test RATD; with it the test RATD
# stayed at 96 % on tuning seeds 0 and 1: docs/lab-notes/2026-12-25-reactive-traffic.md).
# `harness claims DIR` (suites/traffic-learners-small.claims.yaml) answers it per setting, against avoid.
name: traffic-learners-small
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: avoid, augmentations: [none]}
  - {name: residual-td3, label: res-avoid, params: {prior: avoid, critic_burn_in: 1000},
     augmentations: [sar]}
  - {name: residual-td3, label: res-avoid-colreg, params: {prior: avoid, critic_burn_in: 1000},
     env: {reward_colreg: 1.0}, augmentations: [none]}
augmentations: [none, sar]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: [0, 50, 200], frames: 2,
      traffic_behaviour: [replay, colreg]}
exclude:  # with no vessels both behaviours are the same static task
  - {traffic_vessels: 0, traffic_behaviour: colreg}
train: {batches: 2, plans: 100, test_plans: 50, updates_per_step: 1.0, keep_untrained: true}
evaluate: {plans: 100}
