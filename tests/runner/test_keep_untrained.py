"""``train: {keep_untrained: true}``: the agent before training is a candidate for the kept
batch, tested on the same test plans (issue "Traffic that keeps the rules": a residual learner
must not be kept below its prior)."""

from __future__ import annotations

import csv
import json

from harness.cli import main

SUITE = ("name: tiny-keep\nseeds: [0]\n"
         "agents: [{name: residual-td3, params: {prior: avoid, net: small, batch_size: 8}}]\n"
         "augmentations: [none]\ntrain_maps: [halifax]\ntest_maps: [halifax]\n"
         "env: {d_max: 0.02, action_type: continuous}\n"
         "train: {batches: 1, plans: 2, test_plans: 4, keep_untrained: KEEP}\nevaluate: {plans: 4}\n")


def _run(tmp_path, keep: bool) -> tuple[dict, list[dict]]:
    suite = tmp_path / f"s-{keep}.yaml"
    suite.write_text(SUITE.replace("KEEP", "true" if keep else "false"))
    out = tmp_path / f"out-{keep}"
    assert main(["run", str(suite), "--out", str(out), "--no-plots", "--quiet"]) == 0
    (cell,) = (out / "cells").iterdir()
    rows = list(csv.DictReader((cell / "train_log.csv").open()))
    return json.loads((cell / "result.json").read_text()), rows


def test_the_untrained_agent_is_a_candidate_for_the_kept_batch(tmp_path, one_torch_thread):
    res, rows = _run(tmp_path, True)
    assert rows[0]["batch"] == "0" and rows[0]["train_plans"] == "0"
    untrained = float(rows[0]["test_ratd"])
    assert res["kept_batch"] in (0, 1) and res["best_test_ratd"] >= untrained
    trained = float(rows[1]["test_ratd"])
    assert res["kept_batch"] == (1 if trained > untrained else 0)
    res, rows = _run(tmp_path, False)
    assert "kept_batch" not in res and rows[0]["batch"] == "1"
