# Moving traffic: the PettingZoo MultiVesselNav-v0 environment (docs/multi-vessel.md).
#
# Each cell trains ONE network for all `ego` vessels (parameter sharing) among traffic that
# follows its tracks, and reports RATD per ego plan; the leaderboard's `env` column says
# "multi". The traffic here is SYNTHETIC (vessels sailing planner paths between random
# water points at 5-15 knots), because no AIS file ships with the project. For real
# traffic use an AIS file of the map's area (CSV or NMEA), e.g. the authors' Halifax ferry:
#
#   env: {kind: multi, ego: 4, traffic: ais, ais: ../shared/reference-data/ais/ais_ferry_simple.csv}
#
# or write synthetic traffic to a file first and replace it with real data later:
#   harness ais synth --map halifax --vessels 50 --duration 3600 --out traffic.csv
#   harness ais show traffic.csv --map halifax --out traffic.png
#
# Small budgets: a smoke run of a few minutes on a laptop (raise train/evaluate for real use).
name: multi-vessel
description: K learning vessels with parameter sharing among moving synthetic traffic on Halifax
seeds: [0]
agents:
  - {name: greedy, augmentations: [none]}     # heads for its goal: a reference, does not learn
  - name: dqn
    label: VNPLV-multi
    params: {learning_starts: 200, buffer_size: 20000}
    augmentations: [sar]
augmentations: [none, sar]
planners:
  - {planner: floyd, simplifier: rdp}
train_maps: [halifax]
test_maps: [halifax]
env:
  kind: multi            # single (VesselNav-v0, the default) or multi (MultiVesselNav-v0)
  ego: 4                 # learning vessels per episode, one shared network
  traffic: synthetic     # synthetic | ais (then `ais: path`) | none
  traffic_vessels: 20    # synthetic: vessels generated; ais: at most this many present at the start
  time_step: 20.0        # seconds per step (the ego's 0.001 deg per step is ~10.8 knots)
  obstacles: 0           # static obstacle vessels as well
  d_max: 0.02
train: {batches: 2, plans: 20, test_plans: 12, updates_per_step: 0.25}
evaluate: {plans: 40}
