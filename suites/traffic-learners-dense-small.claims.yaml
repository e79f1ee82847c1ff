# The residual learner on avoid trained among 400 vessels against avoid at 200
# (suites/traffic-learners-dense-small.yaml). Each claim says "B is better than A" on RATD;
# decided by the IQM difference's 95 % CI (docs/explanation/statistics.md); confirm a
# difference on 1,000 plans (`harness more-plans`).
claims:
  - id: res-avoid-dense-beats-avoid-200r
    text: The residual learner on avoid, trained among 400 vessels, beats avoid at 200 replayed vessels
    a: {label: avoid, traffic: "synthetic:200/f2"}
    b: {label: res-avoid-dense, traffic: "synthetic:200/f2"}
  - id: res-avoid-dense-beats-avoid-200c
    text: The residual learner on avoid, trained among 400 vessels, beats avoid at 200 rule-following vessels
    a: {label: avoid, traffic: "synthetic:200/colreg/f2"}
    b: {label: res-avoid-dense, traffic: "synthetic:200/colreg/f2"}
