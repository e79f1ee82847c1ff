# The planner claims measured on the planner alone: `greedy` steering at each planner pair's
# plan (paper-planners-greedy, 1,000 evaluation plans per seed, seeds that tuned nothing).
# Each claim says "B is better than A" on RATD; decided by the IQM difference's 95 % CI.
claims:
  - id: lardp-floyd-greedy
    text: LARDP helps the planner-follower with Floyd (floyd+lardp > floyd+rdp), both maps
    a: {label: planner-only, planner: floyd, simplifier: rdp}
    b: {label: planner-only, planner: floyd, simplifier: lardp}
    paper: LARDP +4.58 % on average
  - id: lardp-modified-floyd-greedy
    text: LARDP helps the planner-follower with Modified Floyd, both maps
    a: {label: planner-only, planner: modified-floyd, simplifier: rdp}
    b: {label: planner-only, planner: modified-floyd, simplifier: lardp}
    paper: LARDP +4.58 % on average
  - id: modified-floyd-rdp-greedy
    text: Modified Floyd helps the planner-follower with RDP, both maps
    a: {label: planner-only, planner: floyd, simplifier: rdp}
    b: {label: planner-only, planner: modified-floyd, simplifier: rdp}
    paper: Modified Floyd +4.42 % on average
  - id: modified-floyd-lardp-greedy
    text: Modified Floyd helps the planner-follower with LARDP, both maps
    a: {label: planner-only, planner: floyd, simplifier: lardp}
    b: {label: planner-only, planner: modified-floyd, simplifier: lardp}
    paper: Modified Floyd +4.42 % on average
