"""CPA and the rules of the road (harness.colregs) on hand-made encounters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.colregs import (
    classify_encounter,
    course_of,
    cpa,
    give_way_compliance,
    relative_bearing,
    to_local,
)


def vel(course_deg: float, speed: float) -> np.ndarray:
    c = math.radians(course_deg)
    return np.array([speed * math.sin(c), speed * math.cos(c)])


def test_cpa_of_a_head_on_pass_with_offset() -> None:
    # own at the origin going north at 5 m/s; target 1,000 m north, 50 m east, going south at 5
    d, t = cpa([0, 0], vel(0, 5), [50, 1000], vel(180, 5))
    assert float(d) == pytest.approx(50.0) and float(t) == pytest.approx(100.0)


def test_cpa_separating_and_parallel() -> None:
    d, t = cpa([0, 0], vel(0, 5), [0, -100], vel(180, 5))  # target astern, going away
    assert float(t) < 0
    d, t = cpa([0, 0], vel(90, 3), [0, 200], vel(90, 3))  # same velocity: distance stays
    assert float(t) == 0.0 and float(d) == pytest.approx(200.0)


def test_cpa_is_vectorised_and_symmetric() -> None:
    rng = np.random.default_rng(0)
    p1, p2, v1, v2 = (rng.normal(size=(50, 2)) * s for s in (500, 500, 5, 5))
    d12, t12 = cpa(p1, v1, p2, v2)
    d21, t21 = cpa(p2, v2, p1, v1)
    assert np.allclose(d12, d21) and np.allclose(t12, t21)
    # DCPA is the minimum distance along the straight courses
    ts = np.linspace(-500, 500, 20001)
    for k in range(5):
        dist = np.linalg.norm((p2[k] + v2[k] * ts[:, None]) - (p1[k] + v1[k] * ts[:, None]), axis=1)
        assert d12[k] == pytest.approx(dist.min(), abs=0.05)


def test_bearings_and_courses() -> None:
    assert float(course_of(vel(37.0, 2))) == pytest.approx(37.0)
    assert float(relative_bearing([0, 0], 0.0, [100, 0])) == pytest.approx(90.0)  # starboard beam
    assert float(relative_bearing([0, 0], 90.0, [100, 0])) == pytest.approx(0.0)  # dead ahead
    assert float(relative_bearing([0, 0], 0.0, [0, -100])) == pytest.approx(180.0)
    xy = to_local([[-63.60, 44.65], [-63.59, 44.66]], (-63.60, 44.65))
    assert xy[0] == pytest.approx([0, 0]) and xy[1][1] == pytest.approx(1111.95, rel=1e-3)
    assert xy[1][0] == pytest.approx(1111.95 * math.cos(math.radians(44.65)), rel=1e-3)


@pytest.mark.parametrize("offset", [0.0, 30.0, -30.0])
def test_head_on_both_give_way(offset: float) -> None:
    e = classify_encounter([0, 0], vel(0, 5), [offset, 1500], vel(180, 5))
    assert (e.kind, e.role) == ("head-on", "give-way")
    e2 = classify_encounter([offset, 1500], vel(180, 5), [0, 0], vel(0, 5))
    assert (e2.kind, e2.role) == ("head-on", "give-way")


def test_crossing_roles_follow_the_starboard_side() -> None:
    # target coming from the starboard side (east, heading west): own gives way
    own = classify_encounter([0, 0], vel(0, 5), [1000, 1000], vel(270, 5))
    tgt = classify_encounter([1000, 1000], vel(270, 5), [0, 0], vel(0, 5))
    assert (own.kind, own.role) == ("crossing", "give-way")
    assert (tgt.kind, tgt.role) == ("crossing", "stand-on")
    assert own.dcpa == pytest.approx(0.0, abs=1e-6) and own.tcpa == pytest.approx(200.0)


def test_overtaking_from_the_stern_sector() -> None:
    # own (fast) astern of a slower vessel on the same course
    own = classify_encounter([0, 0], vel(0, 8), [20, 800], vel(0, 3))
    tgt = classify_encounter([20, 800], vel(0, 3), [0, 0], vel(0, 8))
    assert (own.kind, own.role) == ("overtaking", "give-way")
    assert (tgt.kind, tgt.role) == ("overtaken", "stand-on")


@pytest.mark.parametrize("case", ["far", "past", "beyond-horizon"])
def test_no_risk_no_encounter(case: str) -> None:
    if case == "far":  # passes 2 km off
        e = classify_encounter([0, 0], vel(0, 5), [2000, 1500], vel(180, 5))
    elif case == "past":  # already separating
        e = classify_encounter([0, 0], vel(0, 5), [0, -500], vel(180, 5))
    else:  # collision course but 2 hours away
        e = classify_encounter([0, 0], vel(0, 1), [0, 20000], vel(180, 1))
    assert (e.kind, e.role) == ("none", "")


def _track(start, course_fn, speed, steps=120, dt=5.0):
    p, out = np.array(start, float), []
    for k in range(steps):
        out.append(p.copy())
        p = p + vel(course_fn(k), speed) * dt
    return np.array(out)


def test_crossing_give_way_turning_to_starboard_passes_astern_and_complies() -> None:
    tgt = _track([1000, 1000], lambda k: 270.0, 5)
    straight = _track([0, 0], lambda k: 0.0, 5)
    turned = _track([0, 0], lambda k: min(60.0, 3.0 * k), 5)  # bears away to starboard
    to_port = _track([0, 0], lambda k: -min(60.0, 3.0 * k), 5)
    ok = give_way_compliance(turned, tgt, "crossing")
    assert ok["altered_starboard"] and ok["passed"] == "astern" and ok["compliant"]
    assert not give_way_compliance(straight, tgt, "crossing")["compliant"]
    bad = give_way_compliance(to_port, tgt, "crossing")
    assert not bad["altered_starboard"] and not bad["compliant"]


def test_head_on_compliance_needs_starboard_and_port_to_port() -> None:
    tgt = _track([0, 1200], lambda k: 180.0, 5)
    starboard = _track([0, 0], lambda k: min(30.0, 2.0 * k), 5)
    port = _track([0, 0], lambda k: -min(30.0, 2.0 * k), 5)
    good = give_way_compliance(starboard, tgt, "head-on")
    assert good["passed"] == "port-to-port" and good["compliant"]
    bad = give_way_compliance(port, tgt, "head-on")
    assert bad["passed"] == "starboard-to-starboard" and not bad["compliant"]


def test_compliance_rejects_bad_tracks() -> None:
    with pytest.raises(ValueError, match="same T"):
        give_way_compliance(np.zeros((5, 2)), np.zeros((4, 2)), "crossing")
    with pytest.raises(ValueError, match="does not move"):
        give_way_compliance(np.zeros((5, 2)), np.ones((5, 2)), "crossing")
