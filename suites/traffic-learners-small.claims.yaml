# Can a learned agent beat the classical `avoid`? (issue "Traffic that keeps the rules";
# suites/traffic-learners-small.yaml, reporting seeds 100 - 104). Each claim says "B is better
# than A" on RATD; decided by the IQM difference's 95 % CI (docs/explanation/statistics.md).
# The issue's target is the 200-vessel rows, confirmed on 1,000 plans (`harness more-plans`).
claims:
  - id: res-avoid-beats-avoid-0
    text: The residual learner on avoid (SAR) beats avoid, static Halifax (no vessels)
    a: {label: avoid, traffic: "synthetic:0/f2"}
    b: {label: res-avoid, traffic: "synthetic:0/f2"}
  - id: res-avoid-colreg-beats-avoid-0
    text: The residual learner on avoid with the COLREG reward beats avoid, static Halifax (no vessels)
    a: {label: avoid, traffic: "synthetic:0/f2"}
    b: {label: res-avoid-colreg, traffic: "synthetic:0/f2"}
  - id: res-avoid-beats-avoid-50r
    text: The residual learner on avoid (SAR) beats avoid, 50 replayed vessels
    a: {label: avoid, traffic: "synthetic:50/f2"}
    b: {label: res-avoid, traffic: "synthetic:50/f2"}
  - id: res-avoid-colreg-beats-avoid-50r
    text: The residual learner on avoid with the COLREG reward beats avoid, 50 replayed vessels
    a: {label: avoid, traffic: "synthetic:50/f2"}
    b: {label: res-avoid-colreg, traffic: "synthetic:50/f2"}
  - id: res-avoid-beats-avoid-50c
    text: The residual learner on avoid (SAR) beats avoid, 50 rule-following vessels
    a: {label: avoid, traffic: "synthetic:50/colreg/f2"}
    b: {label: res-avoid, traffic: "synthetic:50/colreg/f2"}
  - id: res-avoid-colreg-beats-avoid-50c
    text: The residual learner on avoid with the COLREG reward beats avoid, 50 rule-following vessels
    a: {label: avoid, traffic: "synthetic:50/colreg/f2"}
    b: {label: res-avoid-colreg, traffic: "synthetic:50/colreg/f2"}
  - id: res-avoid-beats-avoid-200r
    text: The residual learner on avoid (SAR) beats avoid, 200 replayed vessels
    a: {label: avoid, traffic: "synthetic:200/f2"}
    b: {label: res-avoid, traffic: "synthetic:200/f2"}
  - id: res-avoid-colreg-beats-avoid-200r
    text: The residual learner on avoid with the COLREG reward beats avoid, 200 replayed vessels
    a: {label: avoid, traffic: "synthetic:200/f2"}
    b: {label: res-avoid-colreg, traffic: "synthetic:200/f2"}
  - id: res-avoid-beats-avoid-200c
    text: The residual learner on avoid (SAR) beats avoid, 200 rule-following vessels
    a: {label: avoid, traffic: "synthetic:200/colreg/f2"}
    b: {label: res-avoid, traffic: "synthetic:200/colreg/f2"}
  - id: res-avoid-colreg-beats-avoid-200c
    text: The residual learner on avoid with the COLREG reward beats avoid, 200 rule-following vessels
    a: {label: avoid, traffic: "synthetic:200/colreg/f2"}
    b: {label: res-avoid-colreg, traffic: "synthetic:200/colreg/f2"}
