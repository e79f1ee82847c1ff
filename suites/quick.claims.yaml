# What the quick suite can show. One seed (the main job) leaves every claim undecided; the
# committed results/reference/quick/ ran it with --seeds 0-4.
# Each claim says "B is better than A".
claims:
  - id: sar-grid-vertical
    text: SAR carries the grid DQN to vertical layouts (DQN+SAR > DQN)
    a: {label: DQN, augmentation: none}
    b: {label: DQN, augmentation: sar}
    map: toy-vertical
  - id: vnplv-learns
    text: VNPLV beats the random floor on Halifax and Montreal
    a: {label: random, train_map: halifax}
    b: {label: VNPLV, augmentation: none}
  - id: cvn-sar
    text: SAR improves CVN (CVN+SAR > CVN)
    a: {label: CVN, augmentation: none}
    b: {label: CVN, augmentation: sar}
  - id: vnplv-above-planner
    text: The learned VNPLV beats the planner-follower it is given (VNPLV > planner-only)
    a: {label: planner-only, train_map: halifax}
    b: {label: VNPLV, augmentation: none}
