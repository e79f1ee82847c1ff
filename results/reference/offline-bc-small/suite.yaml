# Offline RL's first baseline (issue "A benchmark others can submit to"): behaviour cloning of
# 1,000 plans of `avoid` on Halifax, against `random` and the teacher itself. The dataset must
# exist first (Minari's folder, MINARI_DATASETS_PATH):
#   harness dataset export harness/halifax-avoid-v0 --agent avoid --episodes 1000 \
#       --env d_max=0.02 --env obstacles=30
# `bc` learns only from the dataset (the training plans pace its updates and pick its kept
# batch on test plans, like any learner's). Halifax, d_max 0.02, 30 static obstacles, the
# defaults-halifax budget (2 batches x 100 plans, 50 test plans), 100 evaluation plans,
# reporting seeds 100 - 104.
name: offline-bc-small
seeds: [100, 101, 102, 103, 104]
agents:
  - {name: random}
  - {name: avoid}
  - {name: bc, params: {dataset: harness/halifax-avoid-v0}}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax]
env: {d_max: 0.02, obstacles: 30}
train: {batches: 2, plans: 100, test_plans: 50}
evaluate: {plans: 100}
