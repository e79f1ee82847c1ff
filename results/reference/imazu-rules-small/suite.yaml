# The 22 Imazu encounter situations with the target ships replayed (they hold course into the
# own ship) or keeping the rules of the road (`traffic_behaviour: colreg`: a give-way target
# gives way, a stand-on target stands on), at the default scale (`imazu`: the CPA 12 steps
# ahead, the near-parallel cases already at close quarters) and at `tcpa_steps: 32` (every
# situation starts outside the 500 m risk domain), for the classical agents `greedy` and
# `avoid`, kinematic vessel, reporting seeds 100 - 104. Every cell scores the own ship's
# encounters per COLREG rule (docs/reference/colregs.md). Results:
# results/reference/imazu-rules-small/, docs/results.md ("Traffic that keeps the rules").
name: imazu-rules-small
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: greedy}
  - {name: avoid}
augmentations: [none]
train_maps: [halifax]
test_maps: [imazu, {name: imazu, label: imazu-wide, params: {tcpa_steps: 32, map_params: {bbox: [-63.6, -63.4, 44.2, 44.4]}}}]
env: {d_max: 0.02, obstacles: 30, traffic: synthetic, traffic_vessels: 50, frames: 2,
      traffic_behaviour: [replay, colreg]}
train: {batches: 2, plans: 100, test_plans: 50}
evaluate: {plans: 100}
