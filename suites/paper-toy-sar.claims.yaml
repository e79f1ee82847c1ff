# The toy 10 x 10 experiment: trained on horizontal layouts, tested on all three families.
# Each claim says "B is better than A" (see suites/paper-generalization.claims.yaml).
claims:
  - id: sar-generalises-to-vertical
    text: SAR carries a horizontal-trained DQN to vertical layouts (DQN+SAR > DQN)
    a: {label: DQN, augmentation: none}
    b: {label: DQN, augmentation: sar}
    map: toy-vertical
    paper: SAR generalises, plain DQN does not
  - id: sar-beats-her-vertical
    text: SAR beats HER on vertical layouts (DQN+SAR > DQN+HER)
    a: {label: DQN, augmentation: her}
    b: {label: DQN, augmentation: sar}
    map: toy-vertical
  - id: her-helps-horizontal
    text: HER helps on the training family (DQN+HER > DQN on horizontal)
    a: {label: DQN, augmentation: none}
    b: {label: DQN, augmentation: her}
    map: toy-horizontal
