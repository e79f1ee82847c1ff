"""Vessel dynamics plugins: conformance, kinematic = today's env, Nomoto's physics, limits,
the env integration and the suite's refusals."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

import harness  # noqa: F401  (registers the envs)
from harness.errors import ConfigError, HarnessError
from harness.registry import get_registry
from harness.testing.dynamics import check_dynamics
from harness_plugins.dynamics.kinematic import Kinematic
from harness_plugins.dynamics.nomoto import Nomoto, NomotoRudder


def bound(cls, time_step=20.0, **params):
    d = cls(**params)
    d.bind(action_type="discrete", velocity=0.001, time_step=time_step, latitude=44.6)
    return d


def track(d, actions, heading=0.0):
    d.reset(heading)
    pos, out = np.zeros(2), [np.zeros(2)]
    for a in actions:
        dlon, dlat = d.step(a)
        pos = pos + [dlon * d.m_lon, dlat * d.m_lat]  # metres east, north
        out.append(pos.copy())
    return np.array(out)


@pytest.mark.parametrize("name", get_registry().names("dynamics"))
def test_every_dynamics_plugin_conforms(name):
    check_dynamics(name)


def test_kinematic_moves_as_the_env_always_did():
    env = gymnasium.make("harness/VesselNav-v0", obstacles=0).unwrapped
    k = Kinematic()
    k.bind(action_type="discrete", velocity=env.velocity, time_step=20.0, latitude=44.6)
    for a in range(8):
        assert k.step(a) == pytest.approx(env.core.action_delta(a), abs=0)
    kc = Kinematic()
    kc.bind(action_type="continuous", velocity=env.velocity, time_step=20.0, latitude=44.6)
    envc = gymnasium.make("harness/VesselNav-v0", obstacles=0, action_type="continuous").unwrapped
    for a in np.random.default_rng(0).uniform(-1, 1, (20, 2)):
        assert kc.step(a) == pytest.approx(envc.core.action_delta(a), abs=1e-15)
    # and the default env is the kinematic one, unchanged
    assert env.dynamics.name == "kinematic" and env.control == "direction"


@pytest.mark.parametrize("vessel", ["small", "large"])
def test_zero_rudder_keeps_a_straight_course(vessel):
    d = bound(NomotoRudder, vessel=vessel)
    pts = track(d, [2] * 30, heading=30.0)  # action 2: midships
    direction = np.array([math.sin(math.radians(30)), math.cos(math.radians(30))])
    along = pts @ direction
    across = pts @ np.array([direction[1], -direction[0]])
    assert np.abs(across).max() < 1e-6
    assert along[-1] == pytest.approx(30 * 20.0 * d.u, rel=1e-9)
    assert d.state()["heading"] == pytest.approx(30.0)


@pytest.mark.parametrize("vessel", ["small", "large"])
def test_constant_rudder_turns_on_the_steady_circle(vessel):
    d = bound(NomotoRudder, time_step=5.0, vessel=vessel)
    n = int(12 * d.T / 5.0) + 200  # well past the transient (several T)
    pts = track(d, [3] * n)  # half starboard
    tail = pts[-120:]
    # fit a circle to the tail: centre and radius by least squares
    A = np.column_stack([2 * tail, np.ones(len(tail))])
    b = (tail ** 2).sum(1)
    cx, cy, c = np.linalg.lstsq(A, b, rcond=None)[0]
    radius = math.sqrt(c + cx ** 2 + cy ** 2)
    expected = d.turning_radius(0.5 * math.degrees(d.rudder_max))
    assert radius == pytest.approx(expected, rel=0.01)
    assert d.state()["yaw_rate"] > 0  # positive rudder: a turn to starboard (clockwise)
    assert d.state()["rudder"] == pytest.approx(0.5 * math.degrees(d.rudder_max))


def test_rudder_angle_and_rate_limits():
    d = bound(NomotoRudder, time_step=2.0)  # small: 35 deg, 10 deg/s
    d.reset(0.0)
    seen = []
    for a in [4, 4, 4, 4, 4, 0, 0, 0, 0, 0, 0, 0, 0]:  # hard starboard, then hard port
        d.step(a)
        seen.append(d.state()["rudder"])
    assert seen[0] == pytest.approx(20.0)  # 10 deg/s for 2 s
    assert max(seen) == pytest.approx(35.0) and min(seen) == pytest.approx(-35.0)
    assert np.abs(np.diff(seen)).max() <= 20.0 + 1e-9
    assert all(abs(v) <= 35.0 + 1e-9 for v in seen)


def test_heading_autopilot_settles_on_the_commanded_heading():
    for vessel, steps in (("small", 6), ("large", 40)):
        d = bound(Nomoto, vessel=vessel)
        d.reset(0.0)
        for _ in range(steps):
            d.step(2)  # east
        assert d.state()["heading"] == pytest.approx(90.0, abs=1.0), vessel
        assert abs(d.state()["rudder"]) <= math.degrees(d.rudder_max) + 1e-9


def test_nomoto_in_the_env():
    env = gymnasium.make("harness/VesselNav-v0", dynamics="nomoto-rudder").unwrapped
    assert env.action_space == gymnasium.spaces.Discrete(5) and env.action_directions is None
    obs, _ = env.reset(seed=0)
    from harness.envs.nav.episode import HEADING

    assert (obs == HEADING).sum() >= 1  # the heading is drawn ahead of the vessel
    _, _, _, _, info = env.step(4)
    assert info["vessel_state"]["rudder"] > 0
    with pytest.raises(ConfigError, match="do not rotate"):
        env.rotate_action(0, 1)
    with pytest.raises(ValueError, match="invalid action"):
        env.step(7)
    cont = gymnasium.make("harness/VesselNav-v0", dynamics="nomoto", action_type="continuous").unwrapped
    cont.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        cont.step(np.array([np.nan, 0.0]))
    heading = gymnasium.make("harness/VesselNav-v0", dynamics="nomoto").unwrapped
    assert heading.action_directions is not None and heading.rotate_action(0, 1) == 6


@pytest.mark.parametrize("kw, match", [
    ({"dynamics": "sails"}, "sails"),
    ({"dynamics": "nomoto", "dynamics_params": {"vessel": "huge"}}, "vessel must be one of"),
    ({"dynamics": "nomoto", "dynamics_params": {"K": -1}}, "K"),
])
def test_bad_dynamics_settings_are_named(kw, match):
    from harness.envs.nav.env import VesselNavEnv

    with pytest.raises(HarnessError, match=match):  # ConfigError / PluginNotFoundError
        VesselNavEnv.check_settings(**kw)


def test_suite_refuses_rotations_and_direction_agents_under_rudder_control():
    from harness.suite.load import parse_suite

    def suite(agent, aug, dyn):
        return (f"name: d\nagents: [{{name: {agent}}}]\naugmentations: [{aug}]\n"
                f"train_maps: [halifax]\ntest_maps: [halifax]\nenv: {{dynamics: {dyn}}}\n")

    with pytest.raises(ConfigError, match="rotates directions"):
        parse_suite(suite("dqn", "sar", "nomoto-rudder"), "d.yaml")
    with pytest.raises(ConfigError, match="steers by directions"):
        parse_suite(suite("greedy", "none", "nomoto-rudder"), "d.yaml")
    assert parse_suite(suite("dqn", "sar", "nomoto"), "d.yaml")
    assert parse_suite(suite("dqn", "her", "nomoto-rudder"), "d.yaml")


@pytest.mark.parametrize("name", get_registry().names("dynamics"))
def test_harness_list_shows_dynamics_parameters(name, capsys):
    from harness.cli import main

    assert main(["list", "--params", name]) == 0
    assert f"dynamics {name!r}" in capsys.readouterr().out


def test_speed_commands_respect_the_acceleration_limit():
    d = bound(NomotoRudder, speed_control=True)
    assert d.action_space().n == 15
    d.reset(0.0)
    full = d.u
    # action 2: midships at half speed (row 0 of the 5 x 3): slows by at most accel per second
    speeds = []
    for _ in range(4):
        d.step(2)  # midships, half speed
        speeds.append(d.u)
    assert speeds[0] == pytest.approx(max(0.5 * full, full - 0.2 * 20.0))
    assert speeds[-1] == pytest.approx(0.5 * full)
    assert all(b <= a + 1e-12 for a, b in zip(speeds, speeds[1:]))
    d.step(12)  # midships, full speed: back up at most 0.2 m/s^2 x 20 s
    assert d.u == pytest.approx(min(full, 0.5 * full + 4.0))
    c = NomotoRudder(speed_control=True)
    c.bind(action_type="continuous", velocity=0.001, time_step=20.0, latitude=44.6)
    assert c.action_space().shape == (2,)
    c.reset(0.0)
    c.step(np.array([0.0, -1.0]))
    assert c.u == pytest.approx(max(0.5 * c.u_service, c.u_service - 4.0))


def test_speed_control_needs_rudder_commands():
    with pytest.raises(ConfigError, match="speed_control needs rudder commands"):
        Nomoto(speed_control=True)
    check_dynamics("nomoto-rudder", speed_control=True)
