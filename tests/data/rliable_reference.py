"""Reference values from rliable itself for tests/runner/test_stats_rliable.py.

rliable 1.2 is archived and pulls in arch, statsmodels and seaborn, so the project does not
depend on it; this script (the provenance of the test data beside it, not part of the
library), run in a separate environment, writes what rliable computes on
fixed score matrices (tests/data/rliable_reference.json):

    python -m venv /tmp/rl && /tmp/rl/bin/pip install rliable "pandas<3"
    /tmp/rl/bin/python tests/data/rliable_reference.py > tests/data/rliable_reference.json

rliable draws its bootstrap indices from NumPy's global RandomState, hence ``np.random.seed``.
"""

import json

import numpy as np
from rliable import library as rly
from rliable import metrics


def main() -> None:
    rs = np.random.RandomState(42)
    a = np.round(rs.uniform(0, 100, size=(7, 3)), 1)
    b = np.round(np.clip(a + rs.normal(8, 10, size=(7, 3)), 0, 100), 1)
    c = np.round(rs.uniform(0, 100, size=(5, 3)), 1)
    out = {"A": a.tolist(), "B": b.tolist(), "C": c.tolist(),
           "iqm_A": float(metrics.aggregate_iqm(a)), "median_A": float(metrics.aggregate_median(a)),
           "poi_BA": float(metrics.probability_of_improvement(b, a)),
           "poi_CA": float(metrics.probability_of_improvement(c, a))}
    np.random.seed(7)
    _, ci = rly.get_interval_estimates({"A": a}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=500)
    out["iqm_ci_A_seed7"] = [float(ci["A"][0][0]), float(ci["A"][1][0])]
    np.random.seed(3)
    _, ci = rly.get_interval_estimates(
        {"A": a}, lambda x: np.array([metrics.aggregate_mean(x), metrics.aggregate_median(x)]), reps=300)
    out["mean_median_ci_A_seed3"] = ci["A"].tolist()
    np.random.seed(11)
    _, pci = rly.get_interval_estimates({"C,A": (c, a)}, metrics.probability_of_improvement, reps=400)
    out["poi_ci_CA_seed11"] = [float(v) for v in np.ravel(pci["C,A"])[:2]]
    dist, _ = rly.create_performance_profile({"A": a}, np.linspace(0, 100, 11), reps=10)
    out["profile_A"] = [float(v) for v in dist["A"]]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
