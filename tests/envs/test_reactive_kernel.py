"""The compiled rule-following step (harness.reactive.kernel) against its numpy version
(tests/envs/fleet_numpy.py): the same traffic, position for position, in both environments."""

from __future__ import annotations

import numpy as np
import pytest

from harness.envs.multi import reactive as multi_reactive
from harness.envs.nav import reactive as nav_reactive
from harness.reactive import RasterWater
from tests.envs.fleet_numpy import NumpyFleet

pytestmark = pytest.mark.xdist_group("reactive")


def _nav_run(monkeypatch, fleet_cls, steps: int = 300):
    from harness.envs.nav.env import VesselNavEnv

    monkeypatch.setattr(nav_reactive, "RuleFollowingFleet", fleet_cls)
    env = VesselNavEnv(map="halifax", obstacles=30, traffic="synthetic", traffic_vessels=50,
                       traffic_behaviour="colreg")
    env.reset(seed=0)
    obs, hist = [], []
    for a in np.random.default_rng(0).integers(0, 8, steps).tolist():
        o, _, te, tr, _ = env.step(a)
        obs.append(o)
        if te or tr:
            hist.append(np.stack(env.traffic._hist))
            env.reset()
    hist.append(np.stack(env.traffic._hist))
    return np.stack(obs), hist


def test_the_kernel_sails_the_numpy_fleet_in_vesselnav(monkeypatch):
    from harness.reactive import RuleFollowingFleet

    obs_k, hist_k = _nav_run(monkeypatch, RuleFollowingFleet)
    obs_n, hist_n = _nav_run(monkeypatch, NumpyFleet)
    assert len(hist_k) == len(hist_n) > 10
    for a, b in zip(hist_k, hist_n, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-6, equal_nan=True)
    assert np.array_equal(obs_k, obs_n)


def test_the_kernel_sails_the_numpy_fleet_in_multivesselnav(monkeypatch):
    from harness.envs.multi.env import MultiVesselNavEnv
    from harness.reactive import RuleFollowingFleet

    def run(cls):
        monkeypatch.setattr(multi_reactive, "RuleFollowingFleet", cls)
        env = MultiVesselNavEnv(map="halifax", ego=4, traffic="synthetic", traffic_vessels=50,
                                traffic_behaviour="colreg")
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        out = []
        for _ in range(120):
            env.step({a: int(rng.integers(8)) for a in env.agents})
            out.append(np.asarray(env._records[-1][2]))
            if not env.agents:
                env.reset()
        return out

    for a, b in zip(run(RuleFollowingFleet), run(NumpyFleet), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9, equal_nan=True)


@pytest.fixture(scope="module")
def halifax_water():
    from harness.colregs import metres_per_degree
    from harness.envs.nav.env import VesselNavEnv

    core = VesselNavEnv(map="halifax").core
    origin = np.array([core.lon_min, core.lat_max])
    return core, origin, RasterWater.of(core, origin, metres_per_degree(core.geomap.bbox))


def test_raster_water_is_the_maps_water(halifax_water):
    core, origin, water = halifax_water
    rng = np.random.default_rng(1)
    pts = rng.uniform([0, -water.land.shape[0] / water.inv_res * water.k[1]],
                      [water.land.shape[1] / water.inv_res * water.k[0], 0], (20_000, 2))
    assert np.array_equal(water(pts), core.on_water(pts / np.asarray(water.k) + origin))
    assert 0.1 < water(pts).mean() < 0.95  # both land and water were drawn


def test_the_lookahead_that_skips_open_water_answers_as_point_by_point(halifax_water):
    """_wet_ahead jumps over points within the distance to the shore: the verdict must be the
    one of testing every point (rays from water points, every heading, near and far)."""
    from harness.reactive import primitives as K

    _, _, water = halifax_water
    rng = np.random.default_rng(2)
    prm = water.params()
    h, w = water.land.shape
    pts = rng.uniform([0, -h / water.inv_res * water.k[1]], [w / water.inv_res * water.k[0], 0],
                      (4000, 2))
    pts = pts[water(pts)][:1500]
    ang = rng.uniform(0, 2 * np.pi, len(pts))
    speed = rng.choice([0.0, 2.0, 6.0, 15.0], len(pts))
    vel = np.stack([np.sin(ang), np.cos(ang)], 1) * speed[:, None]
    dt, ns = 20.0, 6
    verdicts = []
    for (px, py), (cx, cy) in zip(pts, vel, strict=True):
        steps = np.arange(1, ns + 1) * dt
        every = bool(water(np.stack([px + cx * steps, py + cy * steps], 1)).all())
        got = K.wet_ahead(px, py, cx, cy, ns, dt, water.land, water.clear, prm)
        assert got == every, (px, py, cx, cy)
        verdicts.append(every)
    assert 0.1 < np.mean(verdicts) < 0.95
