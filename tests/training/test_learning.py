"""Learning is real: each agent's *defaults* learn, over seeds, at small budgets.

Every statement here is about the median over seeds 0, 1 and 2, not about one lucky seed: a
learner that works in one seed of three fails. The median of three is at least the bar
exactly when two of the three seeds reach it, so the seeds run in order and a test stops as
soon as two agree (:func:`median_reaches`): two seeds when the defaults learn, three when one
seed does not. One seed's run is not the same run on every CPU (oneDNN picks AVX-512 or AVX2
kernels and an RL run amplifies the rounding), which is why no statement rests on one seed.

`make test-learning` (HARNESS_LEARNING=full) runs every statement. `make test` (CI) runs the
grid statements over seeds and, on Halifax, dqn on seed 0 only, as a regression guard: the
paper CNN trains ~5x slower on an AVX2-only CPU, where the Halifax runs over seeds would take
CI past its 20 minutes (see FULL).

Grid world (the paper's motivating experiment): trained on one toy-horizontal layout,
evaluated on new agent/target placements on it and on the same layout turned by 90 degrees
(toy-vertical). Halifax (plans of d_max 0.02 for dqn, 0.01 for ddpg and td3): dqn, ddpg and td3 against random on the same
evaluation plans. Each agent is its own xdist group, so ``make test`` spreads them over both
workers. Figures are printed (``pytest -s``); the measurements behind the budgets and bars
are in docs/lab-notes/2026-12-24-learning-tests.md.
"""

from __future__ import annotations

import os
import statistics
from collections.abc import Callable, Sequence

import gymnasium
import numpy as np
import pytest
import torch

import harness  # noqa: F401
from harness.agents import make_agent
from harness.envs.grid_world import GridWorldEnv
from harness.training import evaluate, train

pytestmark = pytest.mark.slow
SEEDS = (0, 1, 2)
#: `make test-learning` (HARNESS_LEARNING=full) runs every statement over SEEDS. `make test`
#: (CI) runs the grid over SEEDS, dqn on Halifax on seed 0 (every one of 8 measured seeds
#: cleared its bar), and ddpg and td3 not at all: a seed of theirs costs ~150 s here at the
#: budget where every measured seed learned, ~5x that on an AVX2-only CPU, which would take CI
#: past its 20 minutes there (docs/lab-notes/2026-12-24-learning-tests.md, "CI on the AVX2
#: CPU"). Their code is guarded in CI by the recorded-run and unit tests of tests/agents.
FULL = os.environ.get("HARNESS_LEARNING") == "full"
HALIFAX_SEEDS = SEEDS if FULL else (0,)


def median_reaches(run: Callable[[int], float], bar: float, seeds: Sequence[int] = SEEDS,
                   ) -> tuple[bool, list[tuple[int, float]]]:
    """Whether the median of ``run(seed)`` over ``seeds`` is at least ``bar``, running seeds
    in order only until the median is decided (an odd number of seeds: the median reaches the
    bar exactly when a majority does). Returns the verdict and the ``(seed, value)`` pairs run."""
    need = len(seeds) // 2 + 1
    done: list[tuple[int, float]] = []
    for seed in seeds:
        done.append((seed, run(seed)))
        above = sum(v >= bar for _, v in done)
        if above >= need or len(done) - above >= need:
            break
    return sum(v >= bar for _, v in done) >= need, done


def _line(done: list[tuple[int, float]]) -> str:
    return ", ".join(f"seed {s} {v:.1f}" for s, v in done)


def test_median_reaches_stops_once_the_median_is_decided():
    calls: list[int] = []

    def run(values):
        def f(seed):
            calls.append(seed)
            return values[seed]
        return f

    assert median_reaches(run([50, 60, 0]), 40) == (True, [(0, 50), (1, 60)]) and calls == [0, 1]
    calls.clear()
    assert median_reaches(run([50, 10, 45]), 40)[0] and calls == [0, 1, 2]
    calls.clear()
    assert not median_reaches(run([90, 10, 20]), 40)[0] and calls == [0, 1, 2]
    calls.clear()
    assert not median_reaches(run([10, 20, 99]), 40)[0] and calls == [0, 1]
    values = [90.0, 10.0, 45.0]
    assert median_reaches(run(values), 40)[0] == (statistics.median(values) >= 40)


@pytest.fixture(autouse=True)
def _one_thread():
    """One intra-op thread: on a shared 2-core machine two threads collapse under contention."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def train_keep_best(agent, env, test_env, batches: int, plans: int, augmentation: str = "none",
                    updates_per_step: float = 1.0, test_plans: int = 100,
                    first_plan_seed: int = 0) -> list[float]:
    """The paper's protocol (and ``harness run``'s): train in batches, test after each on the
    same held-out test plans, keep the best batch's weights. Returns the test RATD per batch."""
    curve, best, best_state = [], -1.0, None
    for b in range(batches):
        train(agent, env, plans, augmentation, seed=first_plan_seed + b,
              updates_per_step=updates_per_step,
              plan_offset=b * plans, total_plans=batches * plans)
        ratd = evaluate(agent, test_env, test_plans, seed=777).ratd
        curve.append(ratd)
        if ratd > best:
            best, best_state = ratd, agent.state_dict()
    agent.load_state_dict(best_state)
    return curve


# -- grid world ---------------------------------------------------------------------------
#: dqn with its *defaults*: the `default` preset's grid row (harness_plugins.agents.dqn), so
#: one update per step here is half an update per environment step (its update_ratio 0.5).
GRID = dict(batches=2, plans=150, updates_per_step=1.0)  # per seed; SAR gets the same
EVAL_PLANS = 200
#: bars on the median over seeds 0-2 (random ~5 %, greedy ~55 % on toy-horizontal; the
#: measurements at this budget: the lab note above, "CI on the AVX2 CPU")
GRID_MIN_HORIZONTAL = 70.0
GRID_MIN_HORIZONTAL_SAR = 60.0
GRID_MIN_SAR_GAIN_VERTICAL = 15.0


def grid_env(family: str) -> GridWorldEnv:
    return GridWorldEnv(map=family, resample_layout=False)  # the map's seed-0 layout


_GRID_RUNS: dict[tuple[str, int], dict[str, float]] = {}


def grid_run(augmentation: str, seed: int) -> dict[str, float]:
    """dqn trained with ``augmentation`` on seed ``seed`` (once per process), evaluated on
    both wall families."""
    key = (augmentation, seed)
    if key not in _GRID_RUNS:
        env = grid_env("toy-horizontal")
        agent = make_agent("dqn", env, seed=seed)  # the defaults: preset 'default', family 'grid'
        assert (agent.preset, agent.family) == ("default", "grid")
        curve = train_keep_best(agent, env, grid_env("toy-horizontal"), GRID["batches"],
                                GRID["plans"], augmentation, GRID["updates_per_step"],
                                first_plan_seed=1000 * seed)
        _GRID_RUNS[key] = {fam: evaluate(agent, grid_env(fam), EVAL_PLANS, seed=1000).ratd
                           for fam in ("toy-horizontal", "toy-vertical")}
        print(f"\ngrid dqn+{augmentation} seed {seed}: test RATD per batch {curve}, "
              f"evaluation {_GRID_RUNS[key]}")
    return _GRID_RUNS[key]


def test_grid_layouts_are_rotations():
    h, v = grid_env("toy-horizontal"), grid_env("toy-vertical")
    h.reset(seed=0)
    v.reset(seed=0)
    assert (v.layout == np.rot90(h.layout)).all()


@pytest.mark.xdist_group("learning-grid")
def test_grid_dqn_learns_horizontal():
    env = grid_env("toy-horizontal")
    floor = evaluate(make_agent("random", env), env, EVAL_PLANS, seed=1000).ratd
    bar = max(GRID_MIN_HORIZONTAL, floor + 35)
    ok, done = median_reaches(lambda s: grid_run("none", s)["toy-horizontal"], bar)
    assert ok, f"grid dqn's median horizontal RATD is below {bar:.0f} % (random {floor:.0f} %): {_line(done)}"


@pytest.mark.xdist_group("learning-grid")
def test_grid_sar_learns_horizontal_and_generalises_to_vertical():
    ok, done = median_reaches(lambda s: grid_run("sar", s)["toy-horizontal"], GRID_MIN_HORIZONTAL_SAR)
    assert ok, f"grid dqn+sar's median horizontal RATD is below {GRID_MIN_HORIZONTAL_SAR:.0f} %: {_line(done)}"
    ok, done = median_reaches(lambda s: grid_run("sar", s)["toy-vertical"] - grid_run("none", s)["toy-vertical"],
                              GRID_MIN_SAR_GAIN_VERTICAL)
    assert ok, (f"SAR's median gain on toy-vertical is below {GRID_MIN_SAR_GAIN_VERTICAL:.0f} "
                f"points: {_line(done)}")


# -- Halifax ---------------------------------------------------------------------------------
HALIFAX_EVAL = dict(plans=100, seed=12345)
HALIFAX_TEST_PLANS = 50
#: per agent, with its *defaults* (the `default` preset's nav row): (batches, plans per batch,
#: updates per step), d_max, and the bar on the median over seeds 0-2 in RATD points above
#: random on the same plans (random 3 - 6 %). One update per step is what the suites give:
#: ddpg's and td3's update_ratio 2 makes it two gradient steps per environment step; at half
#: that (one step, the budget these tests had before) td3 collapsed to <= 5 % in 4 of 6 seeds
#: and ddpg in 2 of 8. Plans of at most 0.01 degrees keep their runs to ~150 s on one core.
HALIFAX = {"dqn": ((2, 50, 1.0), 0.02, 25.0), "ddpg": ((2, 100, 1.0), 0.01, 40.0),
           "td3": ((2, 100, 1.0), 0.01, 40.0)}


_ENVS: dict[tuple[str, float], object] = {}


def halifax_env(action_type: str, d_max: float = 0.02):
    if (action_type, d_max) not in _ENVS:  # the map is a dependency (GSHHG): no skip if it fails
        _ENVS[action_type, d_max] = gymnasium.make("harness/VesselNav-v0", map="halifax",
                                                   d_max=d_max, action_type=action_type)
    return _ENVS[action_type, d_max]


def _ratd(name: str, env, **hp) -> float:
    return evaluate(make_agent(name, env, seed=0, **hp), env, **HALIFAX_EVAL).ratd


@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
def test_halifax_baselines(action_type):
    env = halifax_env(action_type)
    rnd, greedy = _ratd("random", env), _ratd("greedy", env)
    print(f"\nhalifax {action_type}: random {rnd:.0f} %, greedy (planner only) {greedy:.0f} %")
    assert rnd < 20 and greedy > rnd + 40


def _halifax_threads() -> int:
    """Two torch threads in a serial run (the paper CNN gains from them), one under an xdist
    worker (``make test``): there a second thread only contends with the other worker."""
    return 1 if os.environ.get("PYTEST_XDIST_WORKER") else min(2, os.cpu_count() or 1)


def _train_on_halifax(name: str, action_type: str, seed: int) -> float:
    (batches, plans, ups), d_max, _ = HALIFAX[name]
    env, test_env = halifax_env(action_type, d_max), gymnasium.make(
        "harness/VesselNav-v0", map="halifax", d_max=d_max, action_type=action_type)
    agent = make_agent(name, env, seed=seed)  # the defaults: preset 'default', family 'nav'
    assert (agent.preset, agent.family) == ("default", "nav")
    torch.set_num_threads(_halifax_threads())
    curve = train_keep_best(agent, env, test_env, batches, plans, "none", ups,
                            test_plans=HALIFAX_TEST_PLANS, first_plan_seed=1000 * seed)
    ratd = evaluate(agent, env, **HALIFAX_EVAL).ratd
    print(f"\nhalifax {name} seed {seed}: test RATD per batch {curve} -> evaluation {ratd:.0f} %")
    return ratd


@pytest.mark.parametrize("name,action_type", [
    pytest.param("dqn", "discrete", marks=pytest.mark.xdist_group("learning-dqn")),
    *([pytest.param("ddpg", "continuous", marks=pytest.mark.xdist_group("learning-ddpg")),
       pytest.param("td3", "continuous", marks=pytest.mark.xdist_group("learning-td3"))]
      if FULL else [])])
def test_halifax_defaults_learn_over_seeds(name, action_type):
    _, d_max, margin = HALIFAX[name]
    rnd = _ratd("random", halifax_env(action_type, d_max))
    bar = rnd + margin
    seeds = HALIFAX_SEEDS
    ok, done = median_reaches(lambda s: _train_on_halifax(name, action_type, s), bar, seeds)
    assert ok, (f"{name} with its defaults: the median RATD over seeds {seeds} is below "
                f"{bar:.0f} % (random {rnd:.0f} % + {margin:.0f}): {_line(done)}")
