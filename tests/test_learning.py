"""Learning is real: small budgets, fixed seeds, each test well under a minute on 2 cores.

Grid world (the paper's motivating experiment): trained on toy-horizontal only, evaluated
on horizontal and vertical layouts. Halifax (d_max 0.02): dqn and ddpg against random and
greedy on the same evaluation plans. Figures are printed (``pytest -s``).
"""

from __future__ import annotations

import gymnasium
import pytest
import torch

import harness  # noqa: F401
from harness.agent import make_agent
from harness.envs.grid_world import GridWorldEnv
from harness.training import evaluate, train

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _one_thread():
    """One intra-op thread: on a shared 2-core machine two threads collapse under contention."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


# -- grid world ------------------------------------------------------------------------------
GRID_HP = dict(GRID_HP_PLACEHOLDER=None)
