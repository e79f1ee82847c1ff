"""``harness run --tensorboard`` (issue "A benchmark others can submit to": training logs where
users look): each cell's training curve also as TensorBoard events, the CSV as before."""

from __future__ import annotations

import pytest

pytest.importorskip("tensorboard")

from harness.cli import main  # noqa: E402

SUITE = ("name: tiny-learning\nseeds: [0]\nagents: [{name: dqn, params: {net: small}}]\n"
         "augmentations: [none]\ntrain_maps: [toy-horizontal]\ntest_maps: [toy-horizontal]\n"
         "train: {batches: 2, plans: 3, test_plans: 3}\nevaluate: {plans: 5}\n")


def test_tensorboard_events_hold_the_training_curve(tmp_path, monkeypatch, one_torch_thread):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from harness.runner.cell import TENSORBOARD_ENV

    monkeypatch.delenv(TENSORBOARD_ENV, raising=False)
    suite = tmp_path / "s.yaml"
    suite.write_text(SUITE)
    out = tmp_path / "out"
    assert main(["run", str(suite), "--out", str(out), "--no-plots", "--quiet",
                 "--tensorboard"]) == 0
    monkeypatch.delenv(TENSORBOARD_ENV, raising=False)  # the CLI set it for its cells
    (cell,) = (out / "cells").iterdir()
    logs = list((out / "tensorboard" / cell.name).glob("events.out.tfevents.*"))
    assert len(logs) == 1 and (cell / "train_log.csv").is_file()
    acc = EventAccumulator(str(logs[0].parent))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"ratd/train", "ratd/test", "train/updates", "train/steps"} <= tags
    test = acc.Scalars("ratd/test")
    assert [e.step for e in test] == [3, 6]
    import csv

    rows = list(csv.DictReader((cell / "train_log.csv").open()))
    assert [round(e.value, 3) for e in test] == [round(float(r["test_ratd"]), 3) for r in rows]
