"""``harness verify`` (issue "A benchmark others can submit to"): a results folder as run is
verified; a tampered summary.csv, a changed evaluation plan, a missing seed and a checkpoint
that does not reproduce its cell are each rejected with their own one-line reason."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from harness.cli import main

LEARNING = ("name: tiny-verify\nseeds: [0, 1]\nagents: [{name: greedy}, {name: dqn, params: {net: small}}]\n"
            "augmentations: [none]\ntrain_maps: [toy-horizontal]\ntest_maps: [toy-horizontal]\n"
            "train: {batches: 1, plans: 4, test_plans: 4}\nevaluate: {plans: 20}\n")


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    base = tmp_path_factory.mktemp("verify")
    suite = base / "s.yaml"
    suite.write_text(LEARNING)
    assert main(["run", str(suite), "--out", str(base / "run"), "--no-plots", "--quiet"]) == 0
    return base / "run"


@pytest.fixture
def run(finished, tmp_path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(finished, out)
    return out


def _verdict(capsys, argv) -> tuple[int, str]:
    code = main(["verify", *map(str, argv)])
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1, lines
    return code, lines[0]


def test_a_folder_as_run_is_verified_and_its_cells_re_evaluate(run, capsys):
    code, line = _verdict(capsys, [run, "--rerun", "4"])
    assert code == 0 and line.startswith("verified:") and "4 cell(s) re-evaluated" in line


def test_a_tampered_summary_is_rejected(run, capsys):
    p = run / "summary.csv"
    lines = p.read_text().splitlines()
    head, row = lines[0].split(","), lines[1].split(",")
    i = head.index("ratd_iqm")
    row[i] = str(float(row[i]) + 5)
    p.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    code, line = _verdict(capsys, [run])
    assert code == 1 and "summary.csv differs from the table rebuilt" in line


def test_a_changed_evaluation_plan_is_rejected(run, capsys):
    import pyarrow.parquet as pq

    t = pq.read_table(run / "plans.parquet").to_pandas()
    first = t["cell"].iloc[0]
    rows = t.index[(t["cell"] == first) & (t["plan"] == 3)]
    t.loc[rows, "origin_x"] += 0.5  # one plan of one cell sailed from elsewhere
    import pyarrow as pa

    pq.write_table(pa.Table.from_pandas(t, preserve_index=False,
                                        schema=pq.read_schema(run / "plans.parquet")),
                   run / "plans.parquet")
    code, line = _verdict(capsys, [run, "--rerun", "0"])
    assert code == 1 and "plan 3" in line and "a changed evaluation plan" in line


def test_a_missing_seed_is_rejected(run, capsys):
    (victim,) = [d for d in (run / "cells").iterdir() if d.name.startswith("greedy") and "__s1__" in d.name]
    shutil.rmtree(victim)
    code, line = _verdict(capsys, [run])
    assert code == 1 and "missing seed(s) [1] of greedy" in line


def test_a_checkpoint_that_does_not_reproduce_its_cell_is_rejected(run, capsys):
    import torch

    (cell,) = [d for d in (run / "cells").iterdir() if d.name.startswith("dqn") and "__s0__" in d.name]
    ckpt = torch.load(cell / "best.pt", weights_only=True)
    for name, w in ckpt["state"]["q"].items():  # other weights: every view gives action 0
        w.zero_()
        if name.endswith("bias") and w.numel() == ckpt["n_actions"]:
            w[0] = 1.0
    torch.save(ckpt, cell / "best.pt")
    code, line = _verdict(capsys, [run, "--rerun", "4"])
    assert code == 1 and f"cell {cell.name} re-evaluated" in line and "do not reproduce" in line


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["verify", str(tmp_path / "nothing")]) == 2
    assert main(["verify", str(tmp_path), "--rerun", "-1"]) == 2


REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
#: reference folders that are not the output of one `harness run`: the SB3 comparison (its own
#: runs.csv) and a study kept as tables only
NOT_RUNS = {"sb3-comparison": "suite.json is missing", "defaults-halifax-no-preact": "no finished cell"}


@pytest.mark.parametrize("name", sorted(p.name for p in REFERENCE.iterdir() if p.is_dir()))
def test_every_reference_folder_verifies(name):
    from harness.runner.verify import verify

    got = verify(REFERENCE / name, rerun=0)
    if name in NOT_RUNS:
        assert NOT_RUNS[name] in got["problems"][0]
    else:
        assert got["problems"] == [] and got["cells"] > 0
