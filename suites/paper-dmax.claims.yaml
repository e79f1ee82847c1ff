# RATD against the origin-destination distance d_max (Halifax, Modified Floyd + LARDP).
# Each claim says "B is better than A".
claims:
  - id: cvn-above-vnplv-far
    text: At the largest d_max CVN is above VNPLV (C1 > A1 at the largest d_max run)
    a: {label: A1, d_max: 0.08}
    b: {label: C1, d_max: 0.08}
    paper: CVN is less affected than VNPLV as d_max grows
  - id: vnplv-short-beats-long
    text: VNPLV does better on short plans (A1 at d_max 0.01 > at 0.08)
    a: {label: A1, d_max: 0.08}
    b: {label: A1, d_max: 0.01}
    paper: RATD falls as d_max grows
  - id: planner-short-beats-long
    text: The planner-follower does better on short plans (d_max 0.01 > 0.08)
    a: {label: planner-only, d_max: 0.08}
    b: {label: planner-only, d_max: 0.01}
