"""Agent protocol: registry, construction and hyper-parameters, acting, updates, checkpoints,
determinism."""

from __future__ import annotations

import hashlib
import pickle

import numpy as np
import pytest
import torch
from gymnasium import spaces

import harness  # noqa: F401
from harness.agents import agent_hyperparameters, make_agent
from harness.agents.base import BaseAgent
from harness.agents.nets import QNetwork, count_flops, resolve_net
from harness.agents.spec import Agent, EnvSpec
from harness.augment import Transition
from harness.envs.grid_world import GridWorldEnv
from harness.envs.nav.env import VesselNavEnv
from harness.errors import CheckpointError, ConfigError
from harness.maps import GeoMap
from harness.registry import get_registry
from harness.training.loop import evaluate, train

AGENTS = get_registry().names("agent")
NAV_OBS = spaces.Box(0, 255, (1, 51, 51), np.uint8)
GRID_OBS = spaces.Box(0, 255, (1, 10, 10), np.uint8)
DISCRETE = spaces.Discrete(8)
CONTINUOUS = spaces.Box(-1.0, 1.0, (2,), np.float32)
DIRS8 = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], float)


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """Every test here runs on one torch thread (conftest.one_torch_thread)."""


def spec_for(action_space) -> EnvSpec:
    if isinstance(action_space, spaces.Discrete):
        return EnvSpec("discrete", DIRS8[: action_space.n] if action_space.n == 8 else None)
    return EnvSpec("continuous")


def build(name: str, action_space=None, obs_space=NAV_OBS, seed: int = 0, **hp):
    cls = get_registry().get("agent", name)
    types = cls.capabilities["action_types"]
    if action_space is None:
        action_space = DISCRETE if "discrete" in types else CONTINUOUS
    return get_registry().create("agent", name, observation_space=obs_space,
                                 action_space=action_space, seed=seed,
                                 env_spec=spec_for(action_space), **hp)


def fake_transitions(n: int, action_space, obs_shape=(1, 51, 51), seed: int = 0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = (int(rng.integers(action_space.n)) if isinstance(action_space, spaces.Discrete)
             else rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(Transition(rng.integers(0, 256, obs_shape, dtype=np.uint8), a,
                              float(rng.normal()), rng.integers(0, 256, obs_shape, dtype=np.uint8),
                              bool(rng.random() < 0.1)))
    return out


def weights_hash(agent) -> str:
    h = hashlib.sha256()
    for key, value in sorted(_flatten(agent.state_dict()["state"]).items()):
        if isinstance(value, torch.Tensor):
            h.update(key.encode())
            h.update(value.detach().contiguous().numpy().tobytes())
    return h.hexdigest()


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


# -- registry and protocol ------------------------------------------------------------------
def test_builtin_agents_registered():
    assert {"dqn", "ddpg", "td3", "random", "greedy"} <= set(AGENTS)
    reg = get_registry()
    assert reg.info("agent", "dqn").capabilities["action_types"] == {"discrete"}
    assert reg.info("agent", "ddpg").capabilities["action_types"] == {"continuous"}
    assert reg.info("agent", "greedy").capabilities["action_types"] == {"discrete", "continuous"}


@pytest.mark.parametrize("name", AGENTS)
def test_agent_implements_the_protocol(name):
    cls = get_registry().get("agent", name)
    assert isinstance(cls.capabilities.get("learns"), bool)
    for action_space in (DISCRETE, CONTINUOUS):
        types = cls.capabilities["action_types"]
        kind = "discrete" if isinstance(action_space, spaces.Discrete) else "continuous"
        if kind not in types:
            with pytest.raises(ConfigError, match="supports"):
                build(name, action_space)
            continue
        agent = build(name, action_space)
        assert isinstance(agent, Agent)
        obs = np.zeros((1, 51, 51), np.uint8)
        obs[0, 10, 40] = 255  # a goal to the north-east
        for explore in (False, True):
            a = agent.act(obs, explore=explore)
            assert action_space.contains(np.asarray(a, dtype=action_space.dtype)
                                         if kind == "continuous" else a)
        agent.begin_episode()
        agent.set_progress(0.5)
        agent.observe(fake_transitions(40, action_space))
        metrics = agent.update()
        assert isinstance(metrics, dict)
        assert bool(metrics) == cls.capabilities["learns"]


@pytest.mark.parametrize("name", AGENTS)
def test_hyperparameters_documented_and_unknown_names_refused(name):
    cls = get_registry().get("agent", name)
    for hp in agent_hyperparameters(cls):
        assert hp["doc"], f"{name}.{hp['name']} has no documentation"
    with pytest.raises(ConfigError, match="valid:") as err:
        build(name, no_such_param=1)
    for hp in agent_hyperparameters(cls):
        assert hp["name"] in str(err.value)


def test_hyperparameter_overrides_and_type_checks():
    agent = build("dqn", lr=1e-3, batch_size=16, double_dqn=True, gamma=1)
    assert agent.config.lr == 1e-3 and agent.config.batch_size == 16 and agent.config.double_dqn
    assert isinstance(agent.config.gamma, float)
    with pytest.raises(ConfigError, match="did you mean 'lr'"):
        build("dqn", lrr=0.1)
    with pytest.raises(ConfigError, match="integer"):
        build("dqn", batch_size=3.5)
    with pytest.raises(ConfigError, match="gamma"):
        build("dqn", gamma=1.5)
    with pytest.raises(ConfigError, match="net"):
        build("dqn", net="huge")
    with pytest.raises(ConfigError, match="26 x 26"):
        build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4), net="paper")


def test_paper_defaults():
    # the paper's settings are the Config defaults, by name `preset: paper` (tests/agents/test_presets.py
    # covers the `default` preset that suites get without params)
    dqn = build("dqn", preset="paper").config
    assert (dqn.gamma, dqn.lr, dqn.rms_alpha, dqn.batch_size, dqn.buffer_size) == \
        (0.95, 0.00025, 0.95, 32, 100_000)
    assert (dqn.target_update_interval, dqn.eps_start, dqn.eps_end, dqn.eps_fraction, dqn.l2) == \
        (200, 1.0, 0.1, 0.5, 0.001)
    ddpg = build("ddpg", preset="paper").config
    assert (ddpg.target_update, ddpg.target_update_interval, ddpg.batch_size, ddpg.gamma) == \
        ("hard", 200, 32, 0.95)


def test_paper_cnn_shape_and_cost():
    assert resolve_net("auto", (1, 51, 51)) == "paper" and resolve_net("auto", (1, 10, 10)) == "small"
    q = QNetwork((1, 51, 51), 8, "paper")
    assert q.trunk.out_dim == 1024
    convs = [m for m in q.trunk.convs if isinstance(m, torch.nn.Conv2d)]
    assert [(c.out_channels, c.kernel_size[0], c.stride[0]) for c in convs] == \
        [(32, 4, 2), (64, 4, 2), (64, 3, 2), (64, 2, 1)]
    dense = [m.out_features for m in q.head if isinstance(m, torch.nn.Linear)]
    assert dense == [1024, 256, 128, 32, 8]
    flops = count_flops(q, torch.zeros(1, 1, 51, 51, dtype=torch.uint8))
    # forward ~13.6 MFLOP per view: 32 x (2 forwards + backward ~ 2 forwards) ~ 1.7-1.9 GFLOP/update
    assert 12e6 < flops < 15e6


def test_small_s1_keeps_the_first_conv_at_full_resolution():
    # re-centred 10 x 10 grid view: 19 x 19; "small" halves it twice (5 x 5), "small-s1" once
    fine, coarse = QNetwork((1, 10, 10), 4, "small-s1", (192, 128)), QNetwork((1, 10, 10), 4, "small", (192, 128))
    assert [m.stride[0] for m in fine.trunk.convs if isinstance(m, torch.nn.Conv2d)] == [1, 2]
    assert (fine.trunk.out_dim, coarse.trunk.out_dim) == (32 * 10 * 10, 32 * 5 * 5)
    assert fine(torch.zeros(2, 1, 10, 10, dtype=torch.uint8)).shape == (2, 4)
    with pytest.raises(ConfigError, match="net must be one of auto, paper, small, small-s1"):
        resolve_net("tiny", (1, 10, 10))


def test_epsilon_schedule_over_the_first_half():
    agent = build("dqn", preset="paper")  # the paper: 1.0 -> 0.1 over the first half
    eps = []
    for p in (0.0, 0.25, 0.5, 0.75, 1.0):
        agent.set_progress(p)
        eps.append(agent.epsilon)
    np.testing.assert_allclose(eps, [1.0, 0.55, 0.1, 0.1, 0.1])
    agent = build("dqn")  # the default preset on real maps: 1.0 -> 0.05 over the first 0.2
    agent.set_progress(0.1)
    assert agent.epsilon == pytest.approx(0.525)
    agent.set_progress(0.2)
    assert agent.epsilon == pytest.approx(0.05)


def test_dqn_target_network_copied_every_200_updates():
    # the paper's interval (the grid family's default preset copies every 50 updates)
    agent = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4), lr=1e-2,
                  preset="paper")
    agent.observe(fake_transitions(64, spaces.Discrete(4), (1, 10, 10)))
    w = lambda m: next(m.parameters()).detach().clone()  # noqa: E731
    start = w(agent.q_target)
    for _ in range(199):
        agent.update()
    assert torch.equal(w(agent.q_target), start) and not torch.equal(w(agent.q), start)
    agent.update()
    assert torch.equal(w(agent.q_target), w(agent.q))


def test_greedy_heads_for_the_goal():
    obs = np.zeros((1, 51, 51), np.uint8)
    obs[0, 5:8, 44:47] = 255  # north-east of the centre (25, 25)
    agent = build("greedy", DISCRETE)
    assert agent.act(obs) == 1  # NE
    c = build("greedy", CONTINUOUS).act(obs)
    assert c[0] > 0 and c[1] > 0 and max(abs(c)) == pytest.approx(1.0)
    obs2 = np.zeros((1, 51, 51), np.uint8)
    obs2[0, 40, 25] = 255
    assert agent.act(obs2) == 4  # S


def test_greedy_on_grid_world_uses_the_agent_pixel():
    env = GridWorldEnv(map="toy-horizontal")
    agent = make_agent("greedy", env)
    assert agent.env_spec.agent_value is not None
    obs, info = env.reset(seed=0)
    a = agent.act(obs)
    (r, c), (gr, gc) = info["position"], info["goal"]
    move = env.action_directions[a]  # (east, north)
    assert move[0] * (gc - c) + move[1] * (r - gr) > 0  # closer to the target


# -- checkpoints ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["dqn", "ddpg", "td3"])
def test_checkpoint_round_trip(tmp_path, name):
    a = build(name, seed=1, obs_space=GRID_OBS, action_space=None if name != "dqn"
              else spaces.Discrete(4))
    a.observe(fake_transitions(40, a.action_space, (1, 10, 10)))
    for _ in range(3):
        a.update()
    a.set_progress(0.3)
    a.save(tmp_path / "a.pt")
    b = build(name, seed=2, obs_space=GRID_OBS, action_space=a.action_space)
    assert weights_hash(a) != weights_hash(b)
    b.load(tmp_path / "a.pt")
    assert weights_hash(a) == weights_hash(b) and b.progress == pytest.approx(0.3)
    obs = np.random.default_rng(0).integers(0, 256, (1, 10, 10), dtype=np.uint8)
    np.testing.assert_array_equal(np.asarray(a.act(obs)), np.asarray(b.act(obs)))
    data = torch.load(tmp_path / "a.pt", weights_only=True)  # a plain state dict
    assert data["agent"] == name and data["format"] == "vessel-harness-agent"


class Evil:
    def __reduce__(self):
        return (print, ("pwned",))


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")
def test_checkpoint_with_foreign_objects_is_refused(tmp_path, capsys):
    a = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4))
    state = a.state_dict()
    state["extra"] = Evil()
    torch.save(state, tmp_path / "evil.pt")
    with pytest.raises(CheckpointError, match="refusing to load"):
        a.load(tmp_path / "evil.pt")
    assert "pwned" not in capsys.readouterr().out
    with open(tmp_path / "plain.pkl", "wb") as fh:
        pickle.dump(Evil(), fh)
    with pytest.raises(CheckpointError):
        a.load(tmp_path / "plain.pkl")


def test_truncated_checkpoint_is_refused(tmp_path):
    a = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4))
    a.save(tmp_path / "a.pt")
    data = (tmp_path / "a.pt").read_bytes()
    (tmp_path / "cut.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="truncated"):
        a.load(tmp_path / "cut.pt")
    with pytest.raises(CheckpointError, match="does not exist"):
        a.load(tmp_path / "missing.pt")


def test_shape_mismatch_is_refused(tmp_path):
    a = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4))
    a.save(tmp_path / "a.pt")
    b = build("dqn", obs_space=GRID_OBS, action_space=DISCRETE)
    with pytest.raises(CheckpointError, match="n_actions"):
        b.load(tmp_path / "a.pt")
    state = a.state_dict()
    state["state"]["q"]["head.0.weight"] = torch.zeros(3, 3)
    torch.save(state, tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match="does not fit"):
        a.load(tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match="for agent 'dqn'"):
        build("ddpg", obs_space=GRID_OBS).load(tmp_path / "a.pt")
    torch.save({"weights": torch.zeros(2)}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="not a vessel-harness"):
        a.load(tmp_path / "other.pt")


# -- determinism ------------------------------------------------------------------------------
def _small_lake() -> GeoMap:
    h, w = 120, 160
    land = np.zeros((h, w), bool)
    land[:4], land[-4:], land[:, :4], land[:, -4:] = True, True, True, True
    land[70:90, 110:130] = True
    res = 0.0002
    return GeoMap(land, (-63.6, -63.6 + w * res, 44.6, 44.6 + h * res), res, "det-lake")


def _make_env(kind: str):
    if kind == "grid":
        return GridWorldEnv(map="toy-horizontal")
    return VesselNavEnv(map=_small_lake(), planner="astar", obstacles=3, d_max=0.01,
                        action_type="continuous")


@pytest.mark.slow
@pytest.mark.parametrize("name,aug,kind", [("dqn", "sar", "grid"), ("ddpg", "none", "nav")])
def test_training_twice_gives_identical_weights_and_ratd(name, aug, kind):
    results = []
    for _ in range(2):
        env = _make_env(kind)
        agent = make_agent(name, env, seed=7, learning_starts=16)
        tr = train(agent, env, plans=8 if kind == "grid" else 6, augmentation=aug, seed=11,
                   updates_per_step=0.5, max_steps=200 if kind == "grid" else 60)
        ev = evaluate(agent, env, plans=10, seed=99)
        results.append((weights_hash(agent), ev.ratd, ev.steps, ev.plan_outcomes, tr.steps,
                        tr.updates))
    assert results[0][-1] >= 10 and results[0][2] > 10
    assert results[0] == results[1]


def test_different_seeds_give_different_weights():
    a = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4), seed=0)
    b = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4), seed=1)
    assert weights_hash(a) != weights_hash(b)
    c = build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4), seed=0)
    assert weights_hash(a) == weights_hash(c)


def test_construction_does_not_touch_global_rng():
    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    build("dqn", obs_space=GRID_OBS, action_space=spaces.Discrete(4))
    assert torch.equal(torch.rand(3), expected)


def test_base_agent_subclass_minimal():
    class Always(BaseAgent):
        """Always north."""

        name = "always"
        capabilities = {"action_types": {"discrete"}, "learns": False}

        def act(self, obs, explore=False):
            return 0

    agent = Always(NAV_OBS, DISCRETE)
    assert isinstance(agent, Agent) and agent.act(None) == 0 and agent.update() == {}


# -- network pieces ---------------------------------------------------------------------------
def test_fused_rmsprop_equals_torch_rmsprop():
    from harness.agents.nets import FusedRMSprop, param_groups

    torch.manual_seed(0)
    a, b = QNetwork((1, 10, 10), 4, "small"), QNetwork((1, 10, 10), 4, "small")
    b.load_state_dict(a.state_dict())
    start = [p.detach().clone() for p in a.parameters()]
    oa = torch.optim.RMSprop(param_groups(a, 0.001), lr=1e-3, alpha=0.95, eps=1e-7)
    ob = FusedRMSprop(param_groups(b, 0.001), lr=1e-3, alpha=0.95, eps=1e-7)
    x = torch.randint(0, 256, (16, 1, 10, 10), dtype=torch.uint8)
    for _ in range(5):
        for net, opt in ((a, oa), (b, ob)):
            opt.zero_grad()
            (net(x) ** 2).mean().backward()
            opt.step()
    moved = max((pa - p0).abs().max().item() for pa, p0 in zip(a.parameters(), start))
    assert moved > 1e-3  # against its own starting weights: the optimiser stepped
    for pa, pb in zip(a.parameters(), b.parameters()):
        torch.testing.assert_close(pa, pb, rtol=1e-5, atol=1e-7)


def test_centre_on_agent_commutes_with_rotations_and_mirrors():
    from harness.agents.nets import CentreOnAgent
    from harness.augment import transform_obs

    rng = np.random.default_rng(0)
    obs = rng.choice([0, 128], size=(6, 1, 10, 10)).astype(np.uint8)
    for i in range(6):
        obs[i, 0, rng.integers(10), rng.integers(10)] = 192
    centre = CentreOnAgent((1, 10, 10), 192, 128)
    out = centre(torch.from_numpy(obs)).numpy()
    assert out.shape == (6, 1, 19, 19) and (out[:, 0, 9, 9] == 192).all()
    for sym in [(False, 1), (False, 2), (True, 0), (True, 3)]:
        rotated = centre(torch.from_numpy(transform_obs(obs, sym))).numpy()
        np.testing.assert_array_equal(rotated, transform_obs(out, sym))
    # outside the grid reads as wall
    one = np.zeros((1, 1, 10, 10), np.uint8)
    one[0, 0, 0, 0] = 192
    o = centre(torch.from_numpy(one)).numpy()[0, 0]
    assert (o[:9] == 128).all() and (o[:, :9] == 128).all() and (o[9:, 9:] != 128).all()


def test_value_planes_mark_walls_and_goal_and_commute_with_rotations():
    from harness.agents.nets import ValuePlanes
    from harness.augment import transform_obs

    rng = np.random.default_rng(1)
    obs = rng.choice([0, 128, 192, 255], size=(4, 1, 7, 7)).astype(np.uint8)
    planes = ValuePlanes((128, 255))
    out = planes(torch.from_numpy(obs)).numpy()
    assert out.shape == (4, 2, 7, 7)
    np.testing.assert_array_equal(out[:, 0], obs[:, 0] == 128)
    np.testing.assert_array_equal(out[:, 1], obs[:, 0] == 255)
    scaled = torch.from_numpy(obs).float() / 255.0  # a float view reads the same
    np.testing.assert_array_equal(planes(scaled).numpy(), out)
    for sym in [(False, 1), (True, 2)]:
        turned = planes(torch.from_numpy(transform_obs(obs, sym))).numpy()
        np.testing.assert_array_equal(turned, transform_obs(out, sym))


def test_dqn_value_planes_widen_the_first_conv_and_need_the_goal_in_channel_0():
    env = GridWorldEnv(map="toy-horizontal")
    obs, _ = env.reset(seed=0)
    planes = make_agent("dqn", env, seed=0)  # the grid row turns them on
    plain = make_agent("dqn", env, seed=0, value_planes=False)
    paper = make_agent("dqn", env, seed=0, preset="paper")
    assert planes.config.value_planes and not paper.config.value_planes
    assert plain.q.trunk.convs[0].in_channels == 1 and planes.q.trunk.convs[0].in_channels == 3
    assert paper.q.trunk.planes is None
    assert planes.q.trunk.planes.values == (128, 255) and planes.act(obs) in range(4)
    spec = EnvSpec(action_type="discrete", goal_channel=2)
    with pytest.raises(ConfigError, match="value_planes=True reads the goal from channel 0"):
        get_registry().create("agent", "dqn", observation_space=spaces.Box(0, 255, (3, 51, 51), np.uint8),
                              action_space=spaces.Discrete(8), env_spec=spec, value_planes=True)


def _flushed() -> bool:
    return (torch.tensor([1e-40]) * 1.0).item() == 0.0  # a subnormal float32, flushed or not


def test_denormals_flushed_only_inside_agent_calls_and_never_undo_a_process_setting(monkeypatch):
    import harness.agents as agent_mod
    import harness.agents.torch_settings as torch_settings

    monkeypatch.setattr(torch_settings, "_process_flush", False)
    env = GridWorldEnv(map="toy-horizontal")
    obs, _ = env.reset(seed=0)
    agent = make_agent("dqn", env, seed=0)
    assert not _flushed()
    with agent_mod.denormals_flushed():
        assert _flushed()
    agent.act(obs)
    assert not _flushed()  # numpy / hypothesis outside the agent keep IEEE semantics
    try:
        agent_mod.configure_torch(flush_denormal=True)  # what harness run's workers do
        agent.act(obs)
        assert _flushed()
    finally:
        torch.set_flush_denormal(False)


@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
def test_avoid_beats_greedy_where_greedy_hits_what_it_sees(action_type):
    """The classical avoider: the look-ahead drops headings that run into land or an obstacle
    in view; on Halifax's evaluation plans of a fixed seed it arrives clearly more often."""
    import gymnasium

    from harness.training.loop import evaluate

    env = gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02, obstacles=30,
                         action_type=action_type)
    greedy = evaluate(make_agent("greedy", env, seed=0), env, 100, seed=11)
    avoid = evaluate(make_agent("avoid", env, seed=0), env, 100, seed=11)
    assert avoid.ratd >= greedy.ratd + 5, (avoid.ratd, greedy.ratd)
    hits = lambda r: r.plan_outcomes.get("hit_land", 0) + r.plan_outcomes.get("hit_obstacle", 0)  # noqa: E731
    assert hits(avoid) < hits(greedy)


def test_avoid_on_the_grid_world_is_refused_up_front():
    from harness.errors import ConfigError
    from harness.suite.load import parse_suite

    text = ("name: g\nagents: [{name: avoid}]\ntrain_maps: [toy-horizontal]\n"
            "test_maps: [toy-horizontal]\n")
    with pytest.raises(ConfigError, match="runs on nav maps only"):
        parse_suite(text, "g.yaml")


@pytest.mark.parametrize("motion_steps, blocked", [(2, True), (0, False)])
def test_avoid_steers_clear_of_where_a_moving_vessel_is_going(motion_steps, blocked):
    """Two stacked frames: a vessel 4 px north of the vessel's eastward ray, coming south 3 px
    per step. With its motion extrapolated the ray east is blocked (the vessel will cross it);
    without, east is free and taken."""
    from gymnasium import spaces

    from harness.agents.spec import EnvSpec
    from harness.dynamics import ACTION_DIRECTIONS
    from harness_plugins.agents.avoid import Avoid

    n = 21
    obs = np.zeros((2, n, n), np.uint8)
    obs[:, 10, 19] = 255  # the goal, due east
    obs[0, 5:7, 13:15] = 77  # the vessel now (rows 5-6)
    obs[1, 2:4, 13:15] = 77  # and one step ago (rows 2-3)
    agent = Avoid(spaces.Box(0, 255, (2, n, n), np.uint8), spaces.Discrete(8),
                  env_spec=EnvSpec("discrete", ACTION_DIRECTIONS), motion_steps=motion_steps)
    east = 2
    assert (agent.act(obs) != east) == blocked
