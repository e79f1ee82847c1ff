# Claims of the paper's main experiment, as data: each says "B is better than A" (RATD unless
# `metric` says otherwise). `harness claims DIR` evaluates them on a results folder of this
# suite (or its -small copy): agree when the IQM difference B - A has its 95 % CI above 0,
# disagree below, undecided when the interval holds 0 or with fewer than 5 seeds.
claims:
  - id: sar-vnplv-halifax
    text: SAR improves VNPLV on Halifax (A2 > A1)
    a: {label: A1}
    b: {label: A2}
    map: halifax
    paper: "+0.56 – 2.97 % (mean 1.69 %)"
  - id: sar-vnplv-montreal
    text: SAR improves VNPLV on the unseen Montreal (A2 > A1)
    a: {label: A1}
    b: {label: A2}
    map: montreal
    paper: "+2.02 – 18.12 % (mean 7.75 %)"
  - id: sar-slow-vnplv
    text: SAR improves the slower VNPLV (B2 > B1), both maps
    a: {label: B1}
    b: {label: B2}
  - id: cvn-beats-vnplv
    text: CVN beats VNPLV (C1 > A1), both maps
    a: {label: A1}
    b: {label: C1}
    paper: CVN above VNPLV
  - id: cvn-sar-beats-vnplv
    text: CVN with SAR beats VNPLV (C2 > A1), both maps
    a: {label: A1}
    b: {label: C2}
    paper: up to +11.96 %
  - id: sar-cvn
    text: SAR improves CVN (C2 > C1), both maps
    a: {label: C1}
    b: {label: C2}
  - id: vnplv-learns
    text: VNPLV beats the random floor (A1 > random), both maps
    a: {label: random}
    b: {label: A1}
