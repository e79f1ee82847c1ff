# The planner ablation on Montreal with A1 (VNPLV). Each claim says "B is better than A".
claims:
  - id: lardp-floyd
    text: LARDP helps DQN with Floyd (floyd+lardp > floyd+rdp)
    a: {label: A1, planner: floyd, simplifier: rdp}
    b: {label: A1, planner: floyd, simplifier: lardp}
    paper: LARDP +4.58 % on average
  - id: lardp-modified-floyd
    text: LARDP helps DQN with Modified Floyd
    a: {label: A1, planner: modified-floyd, simplifier: rdp}
    b: {label: A1, planner: modified-floyd, simplifier: lardp}
    paper: LARDP +4.58 % on average
  - id: modified-floyd-rdp
    text: Modified Floyd helps DQN with RDP (modified-floyd+rdp > floyd+rdp)
    a: {label: A1, planner: floyd, simplifier: rdp}
    b: {label: A1, planner: modified-floyd, simplifier: rdp}
    paper: Modified Floyd +4.42 % on average
  - id: modified-floyd-lardp
    text: Modified Floyd helps DQN with LARDP
    a: {label: A1, planner: floyd, simplifier: lardp}
    b: {label: A1, planner: modified-floyd, simplifier: lardp}
    paper: Modified Floyd +4.42 % on average
