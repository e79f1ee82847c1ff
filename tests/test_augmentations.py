"""Augmentations: geometry properties, SAR/D4 equivariance against the real environments,
HER relabelling against the environment's own transitions, composition and sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import harness  # noqa: F401  (registers the envs)
from harness.augment import (
    ActionGeometry,
    SampleBatch,
    Transition,
    make_augmentation,
    transform_obs,
    transform_transition,
    vector_matrix,
)
from harness.envs.grid_world import GridWorldEnv
from harness.envs.nav.env import VesselNavEnv
from harness.errors import ConfigError, PluginNotFoundError
from harness.maps import GeoMap
from harness.planning import PathPlanner, PlanResult, Simplifier
from harness.registry import get_registry

RES = 0.0002
SYMS = [(f, k) for f in (False, True) for k in range(4)]


# -- environments on small maps -------------------------------------------------------------
class StraightPlanner(PathPlanner):
    name = "test-straight"

    def prepare(self, geomap):
        self.geomap = geomap
        return self

    def plan(self, start, goal):
        return PlanResult(np.array([start, goal], float), True)


class KeepAll(Simplifier):
    name = "test-keep"

    def keep_indices(self, path, geomap=None):
        return np.arange(len(path))


def lake(h: int = 120, w: int = 160) -> GeoMap:
    land = np.zeros((h, w), bool)
    land[:4], land[-4:], land[:, :4], land[:, -4:] = True, True, True, True
    land[70:90, 110:130] = True
    land[10:50, 60] = True
    for i in range(30):
        land[60 + i, 10 + i] = True
    land[20:26, 90:93] = True  # asymmetric blob: mirror images differ
    return GeoMap(land, (-63.6, -63.6 + w * RES, 44.6, 44.6 + h * RES), RES, "test-lake")


def nav_env(gm: GeoMap, action_type: str = "discrete") -> VesselNavEnv:
    return VesselNavEnv(map=gm, planner=StraightPlanner(), simplifier=KeepAll(), obstacles=3,
                        d_max=0.01, action_type=action_type)


def centre(gm: GeoMap, r: float, c: float) -> tuple[float, float]:
    lon, lat = gm.index_to_lonlat(r, c)
    return float(lon), float(lat)


def map_point(gm: GeoMap, gm2: GeoMap, p, sym) -> tuple[float, float]:
    """The lon/lat of ``p`` after the symmetry (flip east-west, then k CCW turns)."""
    flip, k = sym
    y, x = (float(v) for v in gm.lonlat_to_pixel(*p))
    h, w = gm.shape
    if flip:
        x = w - x
    for _ in range(k % 4):
        y, x, h, w = w - x, y, w, h
    lon, lat = gm2.pixel_to_lonlat(y, x)
    return float(lon), float(lat)


def transformed_map(gm: GeoMap, sym) -> GeoMap:
    flip, k = sym
    base = GeoMap(gm.land[:, ::-1].copy(), gm.bbox, gm.resolution, gm.name + "@flip") if flip else gm
    return base.rot90(k) if k else base


@pytest.fixture(scope="module")
def geomap() -> GeoMap:
    return lake()


def nav_episode(env: VesselNavEnv, gm: GeoMap, seed: int, action_type: str, steps: int = 40,
                plan=None):
    """Record one episode (list of Transition) from a fixed plan with random actions."""
    origin, dest, path, obstacles = plan or default_plan(gm)
    env.set_plan(origin, dest, obstacles=obstacles, path=path)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        if action_type == "discrete":
            a = int(rng.choice([1, 2, 3, 2, 0, 4]))  # mostly eastwards, towards the goal
        else:  # multiples of 1 px keep the vessel on pixel centres (exact comparison)
            a = (rng.integers(-3, 6, 2) * 0.2).astype(np.float32)
        nxt, r, term, trunc, info = env.step(a)
        out.append(Transition(obs, a, r, nxt, term, trunc, info))
        obs = nxt
        if term or trunc:
            break
    return out


def default_plan(gm):
    origin, dest = centre(gm, 30, 75), centre(gm, 44, 97)
    path = [origin, centre(gm, 40, 85), dest]
    obstacles = [centre(gm, 33, 80), centre(gm, 24, 70), centre(gm, 45, 88)]
    return origin, dest, path, obstacles


# -- pure geometry --------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(3, 9), st.integers(3, 9))
def test_rotating_four_times_is_identity(seed, c, h, w):
    rng = np.random.default_rng(seed)
    obs = rng.integers(0, 256, (c, h, w), dtype=np.uint8)
    x = obs
    for _ in range(4):
        x = transform_obs(x, (False, 1))
    np.testing.assert_array_equal(x, obs)
    np.testing.assert_array_equal(transform_obs(transform_obs(obs, (True, 0)), (True, 0)), obs)
    v = rng.normal(size=2)
    np.testing.assert_allclose(np.linalg.matrix_power(vector_matrix((False, 1)), 4) @ v, v)


@pytest.mark.parametrize("sym", SYMS)
def test_image_and_vector_transforms_agree(sym):
    """A pixel at (east, north) from the centre moves to matrix @ (east, north): row 0 is north."""
    for e, n in [(3, 0), (0, 2), (1, -4), (-2, 3)]:
        img = np.zeros((1, 11, 11), np.uint8)
        img[0, 5 - n, 5 + e] = 255
        out = transform_obs(img, sym)
        r, c = np.argwhere(out[0] == 255)[0]
        np.testing.assert_allclose([c - 5, 5 - r], vector_matrix(sym) @ [e, n])


def test_quarter_turn_is_counter_clockwise_compass():
    m = vector_matrix((False, 1))
    np.testing.assert_allclose(m @ [0, 1], [-1, 0])  # north -> west
    np.testing.assert_allclose(m @ [1, 1], [-1, 1])  # NE -> NW


@pytest.mark.parametrize("make", [lambda gm: nav_env(gm), lambda gm: GridWorldEnv()],
                         ids=["compass8", "grid4"])
def test_action_tables_match_directions(geomap, make):
    env = make(geomap)
    geom = ActionGeometry(env)
    dirs = np.asarray(env.action_directions, float)
    for sym in SYMS:
        table = geom.tables[sym]
        assert sorted(table.tolist()) == list(range(len(dirs)))  # a permutation
        np.testing.assert_allclose(dirs[table], dirs @ vector_matrix(sym).T, atol=1e-9)
    for a in range(len(dirs)):  # four quarter turns: identity
        b = a
        for _ in range(4):
            b = geom.action(b, (False, 1))
        assert b == a


def test_continuous_actions_rotate_as_vectors(geomap):
    geom = ActionGeometry(nav_env(geomap, "continuous"))
    a = np.array([0.3, -0.8], np.float32)
    np.testing.assert_allclose(geom.action(a, (False, 1)), [0.8, 0.3], atol=1e-6)
    np.testing.assert_allclose(geom.action(a, (True, 0)), [-0.3, -0.8], atol=1e-6)
    b = a
    for _ in range(4):
        b = geom.action(b, (False, 1))
    np.testing.assert_allclose(b, a, atol=1e-6)
    batch = np.stack([a, -a, a[::-1]])
    for sym in SYMS:
        np.testing.assert_allclose(geom.actions(batch, sym),
                                   np.stack([geom.action(x, sym) for x in batch]), atol=1e-6)


# -- SAR and D4 reproduce the environment on the transformed map -----------------------------
@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
@pytest.mark.parametrize("sym", [(False, 1), (False, 2), (False, 3), (True, 0), (True, 1)])
def test_symmetric_transition_is_what_the_transformed_env_produces(geomap, action_type, sym):
    gm2 = transformed_map(geomap, sym)
    a_env, b_env = nav_env(geomap, action_type), nav_env(gm2, action_type)
    geom = ActionGeometry(a_env)
    origin, dest, path, obstacles = default_plan(geomap)
    plan2 = ([map_point(geomap, gm2, p, sym) for p in (origin, dest)]
             + [[map_point(geomap, gm2, p, sym) for p in path],
                [map_point(geomap, gm2, p, sym) for p in obstacles]])
    checked = 0
    for seed in range(3):
        episode = nav_episode(a_env, geomap, seed, action_type)
        b_env.set_plan(plan2[0], plan2[1], obstacles=plan2[3], path=plan2[2])
        b_env.reset(seed=seed)
        for t in episode:
            u = transform_transition(t, sym, geom, "test")
            nxt, r, term, trunc, info = b_env.step(u.action)
            np.testing.assert_array_equal(u.next_obs, nxt)
            assert u.reward == pytest.approx(r, abs=1e-9)
            assert (u.terminated, u.truncated) == (term, trunc)
            assert info["outcome"] == t.info["outcome"]
            checked += 1
        assert len({t.info["outcome"] for t in episode}) >= 1
    assert checked >= 20


@pytest.mark.parametrize("k", [1, 2, 3])
def test_sar_on_grid_world_matches_rotated_grid(k):
    gen = get_registry().get("map", "toy-horizontal")
    rng = np.random.default_rng(k)
    sar = make_augmentation("sar")
    for trial in range(6):
        walls = gen.generate(rng)
        a_env = GridWorldEnv(layout=walls)
        b_env = GridWorldEnv(layout=np.rot90(walls, k))
        sar.bind(a_env)
        obs, info = a_env.reset(seed=trial)
        episode = []
        for _ in range(20):
            a = int(rng.integers(4))
            nxt, r, term, trunc, inf = a_env.step(a)
            episode.append(Transition(obs, a, r, nxt, term, trunc, inf))
            obs = nxt
            if term or trunc:
                break
        stored = sar.augment(episode, a_env)
        assert len(stored) == 4 * len(episode)
        rotated = [s for s in stored if s.info.get("symmetry") == (False, k)]

        def rot(p, shape=walls.shape):
            r_, c_ = p
            h, w = shape
            for _ in range(k):
                r_, c_, h, w = w - 1 - c_, r_, w, h
            return r_, c_

        b_env.set_plan(rot(info["position"]), rot(info["goal"]))
        ob, _ = b_env.reset(seed=trial)
        np.testing.assert_array_equal(rotated[0].obs, ob)
        for u in rotated:
            nxt, r, term, trunc, _ = b_env.step(u.action)
            np.testing.assert_array_equal(u.next_obs, nxt)
            assert (u.reward, u.terminated, u.truncated) == (pytest.approx(r), term, trunc)


def test_sar_stores_four_and_d4_eight(geomap):
    env = nav_env(geomap)
    episode = nav_episode(env, geomap, 0, "discrete", steps=5)
    for spec, n in (("none", 1), ("sar", 4), ("d4", 8)):
        aug = make_augmentation(spec)
        aug.bind(env)
        out = aug.augment(episode, env)
        assert len(out) == n * len(episode)
        assert out[0] is episode[0]  # the original first, unchanged
        if n > 1:  # all copies distinct images (the view is not symmetric)
            imgs = {out[i].obs.tobytes() for i in range(n)}
            assert len(imgs) == n


# -- HER -------------------------------------------------------------------------------------
def test_her_relabels_match_real_grid_transitions():
    env = GridWorldEnv(map="toy-horizontal")
    her = make_augmentation("her", k=3)
    rng = np.random.default_rng(0)
    relabelled = 0
    for ep in range(8):
        obs, _ = env.reset(seed=ep)
        layout = env.layout.copy()
        episode = []
        while True:
            a = int(rng.integers(4))
            nxt, r, term, trunc, info = env.step(a)
            episode.append(Transition(obs, a, r, nxt, term, trunc, info))
            obs = nxt
            if term or trunc:
                break
        out = her.augment(episode, env)
        assert out[:len(episode)] == episode
        extra = out[len(episode):]
        assert len(extra) <= 3 * len(episode)
        positions = [t.info["position"] for t in episode]
        check = GridWorldEnv(layout=layout)
        for u in extra:
            i = next(i for i, t in enumerate(episode) if t.info["prev_position"] ==
                     u.info["prev_position"] and t.action == u.action)
            assert u.info["goal"] in positions[i:]  # "future" goals only
            assert u.info["augmented"] == "her"
            # the real environment with that target, from that cell, with that action:
            check.set_plan(u.info["prev_position"], u.info["goal"])
            o0, _ = check.reset(seed=0)
            np.testing.assert_array_equal(u.obs, o0)
            o1, r, term, _, inf = check.step(u.action)
            np.testing.assert_array_equal(u.next_obs, o1)
            assert (u.reward, u.terminated) == (pytest.approx(r), term)
            relabelled += 1
    assert relabelled > 20


def test_her_on_vessel_nav_matches_a_real_episode(geomap):
    env = nav_env(geomap)
    her = make_augmentation("her", k=4)
    episode = nav_episode(env, geomap, 1, "discrete", steps=30)
    obstacles = env.plan.obstacles.copy()
    out = her.augment(episode, env)
    extra = out[len(episode):]
    assert extra, "no relabelled transitions"
    arrivals = 0
    check = nav_env(geomap)
    for u in extra:
        prev, goal = u.info["prev_position"], u.info["goal"]
        assert env.goal_in_view(prev, goal)
        assert (u.obs == 255).any()  # the relabelled goal is drawn
        if u.info["position"] == goal:
            arrivals += 1
            assert u.terminated and u.reward == pytest.approx(5.0)
        dy = abs(geomap.lonlat_to_pixel(*goal)[0] - geomap.lonlat_to_pixel(*prev)[0])
        dx = abs(geomap.lonlat_to_pixel(*goal)[1] - geomap.lonlat_to_pixel(*prev)[1])
        if max(dy, dx) < 23 and u.info["outcome"] != "arrive_target":
            # the real env, planning straight to that goal, gives the same transition
            check.set_plan(prev, goal, obstacles=obstacles, path=[prev, goal])
            o0, _ = check.reset(seed=0)
            np.testing.assert_array_equal(u.obs, o0)
            o1, r, term, _, info = check.step(u.action)
            np.testing.assert_array_equal(u.next_obs, o1)
            assert (u.reward, u.terminated) == (pytest.approx(r, abs=1e-9), term)
    assert arrivals >= 1


def test_her_rejects_bad_k_and_envs_without_relabelling():
    with pytest.raises(ConfigError, match="k"):
        make_augmentation("her", k=0)

    class Bare:
        unwrapped = object()

    t = Transition(np.zeros((1, 3, 3), np.uint8), 0, 0.0, np.zeros((1, 3, 3), np.uint8), True,
                   False, {"position": (0, 0), "prev_position": (0, 0)})
    with pytest.raises(ConfigError, match="local_view"):
        make_augmentation("her").augment([t], Bare())


# -- composition, registry ------------------------------------------------------------------
def test_composition_runs_her_before_sar_in_either_order(geomap):
    env = nav_env(geomap)
    episode = nav_episode(env, geomap, 1, "discrete", steps=20)
    n_her = len(make_augmentation("her", k=2, seed=5).augment(episode, env)) - len(episode)
    assert n_her > 0
    for spec in ("sar+her", "her+sar"):
        aug = make_augmentation(spec, k=2, seed=5)
        aug.bind(env)
        out = aug.augment(episode, env)
        assert len(out) == 4 * (len(episode) + n_her)
        assert {t.info.get("augmented") for t in out} >= {"her", "sar"}
    aug = make_augmentation("sar+her", **{"her.k": 1})
    assert [p.name for p in aug.parts] == ["her", "sar"] and aug.parts[0].k == 1


def test_composition_errors():
    with pytest.raises(ConfigError, match="no parameter 'kk'"):
        make_augmentation("sar+her", kk=2)
    with pytest.raises(ConfigError, match="twice"):
        make_augmentation("sar+sar")
    with pytest.raises(PluginNotFoundError):
        make_augmentation("sar+nope")
    with pytest.raises(ConfigError, match="mode"):
        make_augmentation("d4", mode="sometimes")


@pytest.mark.parametrize("name", get_registry().names("augmentation"))
def test_every_augmentation_keeps_the_originals(geomap, name):
    env = nav_env(geomap)
    episode = nav_episode(env, geomap, 2, "discrete", steps=6)
    aug = make_augmentation(name)
    aug.bind(env)
    out = aug.augment(episode, env)
    for t in episode:
        assert any(o is t for o in out)
    for o in out:
        assert o.obs.dtype == np.uint8 and o.obs.shape == episode[0].obs.shape


@pytest.mark.parametrize("spec", ["d4", "sar"])
def test_sample_mode_applies_one_symmetry_per_sample(geomap, spec):
    env = nav_env(geomap)
    aug = make_augmentation(spec, mode="sample")
    aug.bind(env)
    episode = nav_episode(env, geomap, 0, "discrete", steps=10)
    assert aug.augment(episode, env) == episode  # stored once
    fn = aug.sample_transform()
    geom = ActionGeometry(env)
    batch = SampleBatch(np.stack([t.obs for t in episode]), np.array([t.action for t in episode]),
                        np.array([t.reward for t in episode], np.float32),
                        np.stack([t.next_obs for t in episode]), np.zeros(len(episode), np.float32))
    seen = set()
    rng = np.random.default_rng(0)
    for _ in range(20):
        out = fn(batch, rng)
        for i in range(len(episode)):
            match = [s for s in aug.symmetries
                     if np.array_equal(transform_obs(batch.obs[i], s), out.obs[i])
                     and np.array_equal(transform_obs(batch.next_obs[i], s), out.next_obs[i])
                     and geom.action(batch.actions[i], s) == out.actions[i]]
            assert match, "sampled transition is not a symmetric copy of the stored one"
            seen.add(match[0])
    assert len(seen) == len(aug.symmetries)
    np.testing.assert_array_equal(batch.obs, np.stack([t.obs for t in episode]))  # not mutated
