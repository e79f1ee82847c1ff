"""Reactive traffic (``traffic_behaviour="colreg"``, harness.reactive): the rule-following
targets give way and stand on as the rules ask, replay their record until a risk arises, and
never touch each other; bad settings are refused."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import harness  # noqa: F401  (registers the envs)
from harness.agents import make_agent
from harness.colregs import classify_encounter, score_encounter, to_local
from harness.dynamics import KNOT
from harness.envs.nav.scenarios import ScenarioEnv
from harness.errors import ConfigError
from harness.scenarios import load_scenarios

# two traffic discs touch when their centres are this near (2 x the default obstacle_radius)
TOUCH_M = 2 * 0.00019 * 111_195


def _sail(env, agent, plans: int, seed: int, on_plan) -> None:
    obs, _ = env.reset(seed=seed)
    done = 0
    while done < plans:
        obs, _, term, trunc, info = env.step(agent.act(obs))
        if info.get("plan_ended"):
            on_plan(info)
            done += 1
        if term or trunc:
            obs, _ = env.reset()


def _plan_tracks(u) -> np.ndarray:
    """(1 + V, n, 2) metres: the own ship, then every traffic vessel as it sailed (NaN: absent)."""
    own = np.asarray(u._track)
    steps = u.traffic.s0 + np.arange(len(own))
    _, present, ll = u.traffic.plan_positions(steps)
    return to_local(np.concatenate([own[None], np.where(present[..., None], ll, np.nan)]),
                    tuple(own[0]))


def test_imazu_give_way_targets_keep_the_rules() -> None:
    """Issue "Traffic that keeps the rules": in each of the 22 Imazu situations (own ship
    `greedy`, targets reactive), every target that is the give-way vessel against the own
    ship gives way as the rules say: rule 8 (readily apparent, no turn to port), rule 16
    (early, well clear) and its situation's rule (14 head-on: port to port; 15 crossing: not
    ahead). At ``tcpa_steps: 32`` every situation starts outside the 500 m risk domain (at
    the default 12 the near-parallel cases start at close quarters, where no action is early)."""
    scenarios = load_scenarios("imazu", tcpa_steps=32, map_params={"bbox": [-63.6, -63.4, 44.2, 44.4]})
    env = ScenarioEnv(scenarios, {"traffic_behaviour": "colreg"})
    agent = make_agent("greedy", env)
    verdicts: list[tuple[str, int, str, dict]] = []

    def check(info) -> None:
        u, sc = env.unwrapped, env.scenario
        m = _plan_tracks(u)
        v_own = np.array([0.0, sc.own_speed_kn * KNOT])
        for k, tgt in enumerate(sc.targets, start=1):
            c = np.radians(tgt.course)
            v_t = np.array([np.sin(c), np.cos(c)]) * tgt.speed_kn * KNOT
            enc = classify_encounter(m[k, 0], v_t, m[0, 0], v_own, horizon=1e9)
            if enc.role == "give-way":
                rules = score_encounter(m[k], m[0], enc.kind, enc.role, dt=u.time_step)
                verdicts.append((sc.name, k, enc.kind, rules))

    _sail(env, agent, len(scenarios), 0, check)
    kinds = {v[2] for v in verdicts}
    assert len(verdicts) >= 12 and kinds == {"head-on", "crossing"}, verdicts
    situation = {"head-on": 14, "crossing": 15}
    broken = [(name, k, kind, rules) for name, k, kind, rules in verdicts
              if not (rules[8] and rules[16] and rules[situation[kind]])]
    assert not broken, broken


def test_imazu_with_reactive_targets_lets_greedy_through() -> None:
    """Replayed Imazu targets hold course into the own ship (greedy collides in all 22);
    reactive give-way targets keep out of its way: greedy reaches every goal."""
    scenarios = load_scenarios("imazu")
    outcomes = {}
    for behaviour in ("replay", "colreg"):
        env = ScenarioEnv(scenarios, {"traffic_behaviour": behaviour})
        got: list[str] = []
        _sail(env, make_agent("greedy", env), len(scenarios), 0, lambda i, g=got: g.append(i["outcome"]))
        outcomes[behaviour] = got
    assert outcomes["replay"].count("hit_vessel") >= 20
    assert outcomes["colreg"] == ["arrive_destination"] * 22


def _halifax(behaviour: str, vessels: int = 50, **kw):
    return gym.make("harness/VesselNav-v0", map="halifax", d_max=0.02, obstacles=30,
                    traffic="synthetic", traffic_vessels=vessels, frames=2,
                    traffic_behaviour=behaviour, **kw)


def _contacts(u, tally: list[float]) -> None:
    """Add the plan's traffic-traffic contacts (swept over each step) to ``tally[0]`` and
    lower ``tally[1]`` to the closest pass (metres)."""
    m = _plan_tracks(u)[1:]
    for k in range(m.shape[1] - 1):
        p, q = m[:, k], m[:, k + 1]
        ok = np.isfinite(p[:, 0]) & np.isfinite(q[:, 0])
        p, q = p[ok], q[ok]
        r0 = p[:, None] - p[None]
        dv = (q - p)[:, None] - (q - p)[None]
        vv = (dv ** 2).sum(-1)
        t = np.clip(-(r0 * dv).sum(-1) / np.where(vv > 1e-12, vv, 1.0), 0.0, 1.0)
        d = np.linalg.norm(r0 + dv * t[..., None], axis=-1)
        np.fill_diagonal(d, np.inf)
        tally[1] = min(tally[1], float(d.min(initial=np.inf)))
        tally[0] += int((d < TOUCH_M).sum() // 2)


def test_reactive_targets_never_touch_each_other() -> None:
    """50 reactive vessels on Halifax: no two traffic discs ever touch, swept over every step
    (the replayed record puts dozens of pairs on top of each other in the same plans)."""
    counts = {}
    for behaviour in ("replay", "colreg"):
        env = _halifax(behaviour)
        tally = [0.0, np.inf]
        _sail(env, make_agent("greedy", env), 8, 123, lambda info, u=env.unwrapped, t=tally: _contacts(u, t))
        counts[behaviour] = tuple(tally)
    assert counts["replay"][0] > 50, counts
    assert counts["colreg"][0] == 0 and counts["colreg"][1] >= TOUCH_M, counts


def test_a_target_far_from_everyone_sails_its_record() -> None:
    """Until a risk arises a reactive vessel is the replay: with the own ship far away and a
    single vessel, every position is the record's."""
    env = _halifax("colreg", vessels=1)
    u = env.unwrapped
    env.reset(seed=0)
    agent = make_agent("greedy", env)
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        obs, _, term, trunc, _ = env.step(agent.act(obs))
        if term or trunc:
            break
    m = _plan_tracks(u)
    if np.nanmin(np.linalg.norm(m[1] - m[0], axis=1)) < 2000:
        pytest.skip("the vessel came near the own ship on this plan")  # pragma: no cover
    steps = u.traffic.s0 + np.arange(m.shape[1])
    for s in steps:
        sim = u.traffic._plan_m(int(s))
        rec = u.traffic._record_m(int(s))
        assert np.allclose(np.nan_to_num(sim, nan=-1.0), np.nan_to_num(rec, nan=-1.0))


def test_replay_is_the_default() -> None:
    env = _halifax("replay", vessels=5)
    default = gym.make("harness/VesselNav-v0", map="halifax", d_max=0.02, obstacles=30,
                       traffic="synthetic", traffic_vessels=5, frames=2)
    assert not env.unwrapped.traffic.reactive and not default.unwrapped.traffic.reactive
    assert _halifax("colreg", vessels=5).unwrapped.traffic.reactive


@pytest.mark.parametrize("kw, needle", [
    ({"traffic_behaviour": "rules"}, "traffic_behaviour must be one of 'replay', 'colreg'"),
    ({"traffic_behaviour_params": {"catch_up": 2.0}}, "with traffic_behaviour='colreg' only"),
    ({"traffic_behaviour": "colreg", "traffic_behaviour_params": {"speed": 1}}, "unknown key"),
    ({"traffic_behaviour": "colreg", "traffic_behaviour_params": {"domain_m": 300}},
     "set those instead"),
    ({"traffic_behaviour": "colreg", "traffic_behaviour_params": {"catch_up": 0.5}}, "must be >= 1"),
    ({"traffic_behaviour": "colreg", "traffic_behaviour_params": [1, 2]}, "must be a mapping"),
])
def test_bad_behaviour_settings_are_refused(kw, needle) -> None:
    from harness.envs.nav.env import VesselNavEnv

    with pytest.raises(ConfigError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        VesselNavEnv.check_settings(traffic="synthetic", **kw)


# -- per-rule verdicts on hand-made tracks ---------------------------------------------------

def _straight(p0, course, speed, n, dt=20.0, turn_at=None, turn_to=None, slow_at=None, slow=1.0):
    p, out = np.array(p0, float), []
    c, v = course, speed
    for k in range(n):
        out.append(p.copy())
        if turn_at is not None and k == turn_at:
            c = turn_to
        if slow_at is not None and k == slow_at:
            v = speed * slow
        p = p + v * dt * np.array([np.sin(np.radians(c)), np.cos(np.radians(c))])
    return np.array(out)


def test_score_crossing_give_way() -> None:
    """Own heading north, target from the east heading west (on own's starboard: own gives
    way). Turning 45 degrees to starboard early and passing astern keeps 8, 15 and 16;
    holding on breaks all three."""
    tgt = _straight((2000.0, 2000.0), 270.0, 5.0, 60)
    own_ok = _straight((0.0, 0.0), 0.0, 5.0, 60, turn_at=2, turn_to=45.0)
    own_bad = _straight((0.0, 0.0), 0.0, 5.0, 60)
    enc = classify_encounter(own_bad[0], [0, 5.0], tgt[0], [-5.0, 0])
    assert (enc.kind, enc.role) == ("crossing", "give-way")
    ok = score_encounter(own_ok, tgt, enc.kind, enc.role, dt=20.0)
    bad = score_encounter(own_bad, tgt, enc.kind, enc.role, dt=20.0)
    assert (ok[8], ok[15], ok[16], ok[17]) == (True, True, True, None)
    assert (bad[8], bad[16]) == (False, False)


def test_score_stand_on_and_port_turns() -> None:
    """The stand-on vessel keeps rule 17 by holding course and speed; a turn to port while
    the CPA is far off breaks it."""
    tgt = _straight((-2000.0, 2000.0), 90.0, 5.0, 60)  # from the west: own stands on
    hold = _straight((0.0, 0.0), 0.0, 5.0, 60)
    port = _straight((0.0, 0.0), 0.0, 5.0, 60, turn_at=2, turn_to=315.0)
    enc = classify_encounter(hold[0], [0, 5.0], tgt[0], [5.0, 0])
    assert (enc.kind, enc.role) == ("crossing", "stand-on")
    assert score_encounter(hold, tgt, enc.kind, enc.role, dt=20.0)[17] is True
    assert score_encounter(port, tgt, enc.kind, enc.role, dt=20.0)[17] is False


def test_score_head_on() -> None:
    tgt = _straight((0.0, 4000.0), 180.0, 5.0, 60)
    starboard = _straight((0.0, 0.0), 0.0, 5.0, 60, turn_at=2, turn_to=40.0)
    port = _straight((0.0, 0.0), 0.0, 5.0, 60, turn_at=2, turn_to=320.0)
    enc = classify_encounter(starboard[0], [0, 5.0], tgt[0], [0, -5.0])
    assert enc.kind == "head-on"
    assert score_encounter(starboard, tgt, "head-on", "give-way", dt=20.0)[14] is True
    bad = score_encounter(port, tgt, "head-on", "give-way", dt=20.0)
    assert bad[14] is False and bad[8] is False


def test_colreg_reward_term_is_off_by_default_and_costs_broken_rules() -> None:
    """reward_colreg: each step's reward drops by the weight exactly when the move breaks a
    rule against a target at risk; 0 (the default) leaves every reward as it was."""
    rewards = {}
    for w in (0.0, 2.5):
        env = _halifax("replay", vessels=200, reward_colreg=w)
        agent = make_agent("greedy", env)
        obs, _ = env.reset(seed=3)
        got = []
        for _ in range(600):
            obs, r, term, trunc, _ = env.step(agent.act(obs))
            got.append(r)
            if term or trunc:
                obs, _ = env.reset()
        rewards[w] = np.array(got)
    diff = rewards[0.0] - rewards[2.5]
    assert set(np.round(diff, 9).tolist()) == {0.0, 2.5}
    assert 0 < (diff > 0).sum() < len(diff)


def test_step_violation() -> None:
    from harness.colregs import step_violation

    tgt_prev, tgt_now = np.array([[2000.0, 2100.0]]), np.array([[1900.0, 2100.0]])  # from the east
    north = [np.array([0.0, -100.0]), np.array([0.0, 0.0])]
    assert step_violation(*north, np.array([-70.7, 70.7]), tgt_now, tgt_prev, 20.0)  # to port
    assert not step_violation(*north, np.array([70.7, 70.7]), tgt_now, tgt_prev, 20.0)
    far = np.array([[9e5, 9e5]])
    assert not step_violation(*north, np.array([-70.7, 70.7]), far, far, 20.0)  # no risk


def test_reward_colreg_needs_traffic() -> None:
    from harness.envs.nav.env import VesselNavEnv

    with pytest.raises(ConfigError, match="reward_colreg .* needs traffic"):
        VesselNavEnv.check_settings(reward_colreg=1.0)


def test_multi_vessel_env_with_rule_following_traffic() -> None:
    """MultiVesselNav-v0 takes traffic_behaviour too: with "colreg" its scripted vessels keep
    apart from each other (and it still steps its egos), with "replay" nothing changes."""
    from harness.envs.multi.env import MultiVesselNavEnv

    counts = {}
    for behaviour in ("replay", "colreg"):
        env = MultiVesselNavEnv(map="halifax", ego=4, traffic="synthetic", traffic_vessels=50,
                                traffic_behaviour=behaviour)
        assert (env._fleet is None) == (behaviour == "replay")
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        touching = 0
        for _ in range(150):
            env.step({a: int(rng.integers(8)) for a in env.agents})
            keys, _, q1 = env._records[-1]
            tq = q1[np.asarray(keys) >= len(env.possible_agents)]
            m = to_local(tq, (-63.6, 44.6)) if len(tq) else np.zeros((0, 2))
            d = np.linalg.norm(m[:, None] - m[None], axis=-1)
            np.fill_diagonal(d, np.inf)
            touching += int((d < TOUCH_M).sum() // 2)
            if not env.agents:
                env.reset()
        counts[behaviour] = touching
    assert counts["replay"] > 0 and counts["colreg"] == 0, counts
