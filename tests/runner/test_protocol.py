"""Protocol v1 (issue "A benchmark others can submit to"): frozen tracks whose hash covers the
fixed suite and the content of its evaluation plans; a folder belongs to a track only with the
track's suite (but for the agents), seeds and plans."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from harness.cli import main
from harness.runner.protocol import (
    check_folder,
    generated_hash,
    protocol_file,
    recorded_hash,
    track_names,
)

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
#: the reference folder of each track (run on the track's suite with its reference agents)
MEMBERS = {"traffic-halifax": "halifax-traffic-rules-small",
           "encounters-imazu": "imazu-rules-small",
           "static-halifax-montreal": "static-halifax-montreal"}


def test_every_track_has_a_hash_and_a_reference_folder():
    tracks = protocol_file()["tracks"]
    assert sorted(tracks) == track_names() == sorted(MEMBERS)
    for name, folder in MEMBERS.items():
        assert recorded_hash(REFERENCE / folder)[0] == tracks[name]["hash"], name
        assert check_folder(REFERENCE / folder, name) == []


@pytest.mark.parametrize("name", sorted(MEMBERS))
def test_the_code_still_makes_each_tracks_plans(name):
    """A changed map, planner or plan sampler changes the plans: this fails, and the change
    needs a new protocol version."""
    got, groups = generated_hash(name)
    assert got == protocol_file()["tracks"][name]["hash"]
    assert groups == protocol_file()["tracks"][name]["plan_groups"]


@pytest.fixture
def imazu(tmp_path) -> Path:
    out = tmp_path / "imazu"
    shutil.copytree(REFERENCE / MEMBERS["encounters-imazu"], out)
    (out / ".reference").unlink()
    return out


def test_a_changed_setting_another_seed_set_or_other_plans_leave_the_track(imazu):
    text = (imazu / "suite.yaml").read_text()
    (imazu / "suite.yaml").write_text(text.replace("obstacles: 30", "obstacles: 10"))
    assert "the suite's env is not the track's" in check_folder(imazu, "encounters-imazu")[0]
    (imazu / "suite.yaml").write_text(text)
    for cell in (imazu / "cells").glob("*__s104__*"):
        shutil.rmtree(cell)
    assert "ran seeds [100, 101, 102, 103]" in check_folder(imazu, "encounters-imazu")[0]


def test_plans_other_than_the_tracks_do_not_hash_to_it(imazu):
    import pyarrow.parquet as pq

    path = imazu / "plans.parquet"
    t = pq.read_table(path)
    df = t.to_pandas()
    df.loc[df["plan"] == 0, "destination_y"] += 0.001  # every cell: consistent, but not the track's
    import pyarrow as pa

    pq.write_table(pa.Table.from_pandas(df, preserve_index=False, schema=t.schema), path)
    problems = check_folder(imazu, "encounters-imazu")
    assert len(problems) == 1 and "hash to" in problems[0]


def test_the_command_line(capsys):
    assert main(["protocol", "list"]) == 0
    assert "traffic-halifax" in capsys.readouterr().out
    assert main(["verify", str(REFERENCE / "imazu-rules-small"), "--track", "encounters-imazu",
                 "--rerun", "0"]) == 0
    assert capsys.readouterr().out.startswith("verified (track encounters-imazu")
    assert main(["verify", str(REFERENCE / "imazu-rules-small"), "--track", "traffic-halifax",
                 "--rerun", "0"]) == 1
    assert "not track traffic-halifax" in capsys.readouterr().out
    assert main(["verify", str(REFERENCE / "imazu-rules-small"), "--track", "nope"]) == 2


@pytest.mark.parametrize("setting", ["env: {obstacles: 10}", "train_env: {obstacles: 10}",
                                     "train: {plans: 400}"])
def test_an_agent_that_changes_its_own_task_leaves_the_track(imazu, setting):
    text = (imazu / "suite.yaml").read_text()
    (imazu / "suite.yaml").write_text(text.replace("  - {name: avoid}", f"  - {{name: avoid, {setting}}}"))
    field = setting.split(":")[0]
    assert f"agent avoid sets {field}: a track fixes it for every agent" in check_folder(imazu, "encounters-imazu")
