"""``harness plan``: JSON output, pictures, negative longitudes, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.cli import main
from harness.maps import load_map
from harness.planning import path_in_water
from harness.registry import get_registry

START, GOAL = "-63.5063,44.6125", "-63.5389,44.5887"


def run_json(capsys, *argv: str) -> dict:
    assert main(["plan", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def run_error(capsys, *argv: str) -> str:
    assert main(["plan", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    return err


def test_plan_json_on_halifax_both_negative_forms(capsys):
    a = run_json(capsys, "halifax", f"--from={START}", f"--to={GOAL}")
    b = run_json(capsys, "halifax", "--from", START, "--to", GOAL)
    assert a["path"] == b["path"] and a["simplified"] == b["simplified"]
    path, kept = np.array(a["path"]), np.array(a["simplified"])
    assert path.shape[1] == 2 and len(path) > 10
    np.testing.assert_allclose(path[0], [-63.5063, 44.6125])
    np.testing.assert_allclose(path[-1], [-63.5389, 44.5887])
    assert 2 <= len(kept) < len(path)
    assert {tuple(p) for p in kept} <= {tuple(p) for p in path}
    assert a["length_deg"] == pytest.approx(np.hypot(*np.diff(path, axis=0).T).sum())
    assert a["planner"] == "floyd" and a["simplifier"] == "lardp" and a["simplified_in_water"]
    assert path_in_water(load_map("halifax"), kept)


def test_planner_and_simplifier_params(capsys):
    out = run_json(capsys, "halifax", "--from", START, "--to", GOAL, "--planner", "modified-floyd",
                   "--planner-param", "nodes_x=50", "--planner-param", "penalties=[4, 2]",
                   "--simplifier", "rdp", "--simplifier-param", "tolerance=0.003")
    assert out["planner_info"]["grid"] == [50, 38] and out["planner_info"]["penalties"] == [4, 2]
    fine = run_json(capsys, "halifax", "--from", START, "--to", GOAL, "--simplifier", "none")
    assert fine["simplified"] == fine["path"]


def test_plan_picture_and_text_output(capsys, tmp_path):
    png = tmp_path / "plan.png"
    assert main(["plan", "halifax", "--from", START, "--to", GOAL, "--out", str(png)]) == 0
    text = capsys.readouterr().out
    assert "floyd path of" in text and "lardp keeps" in text and str(png) in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_figure(capsys, tmp_path):
    png = tmp_path / "cmp.png"
    out = run_json(capsys, "halifax", "--from", START, "--to", GOAL, "--compare", "--out", str(png))
    assert png.read_bytes()[:4] == b"\x89PNG"
    clear = out["min_clearance_deg"]
    assert clear["modified-floyd"] > clear["floyd"]
    assert out["simplified_in_water"]["lardp"] and not out["simplified_in_water"]["rdp"]
    assert "--out" in run_error(capsys, "halifax", "--from", START, "--to", GOAL, "--compare")


@pytest.mark.parametrize(("name", "params", "start", "goal"), [
    ("montreal", [], "-74.0979,45.4739", "-73.7019,45.4459"),
    ("gshhs", ["--param", "bbox=-71.10,-70.90,42.30,42.40"], "-71.0549,42.3709", "-70.9009,42.3989"),
])
def test_plan_on_montreal_and_a_gshhs_box(capsys, name, params, start, goal):
    out = run_json(capsys, name, *params, "--from", start, "--to", goal)
    assert len(out["path"]) > 20 and out["simplified_in_water"]
    assert out["length_deg"] > 0.15


def test_resolution_option(capsys):
    out = run_json(capsys, "halifax", "--resolution", "0.0005", "--from", START, "--to", GOAL)
    assert out["planner_info"]["grid"] == [100, 75]


@pytest.mark.parametrize(("argv", "message"), [
    (["--from", "-63.60,44.66", "--to", GOAL], "on land"),
    (["--from", START, "--to", "-63.0,44.6"], "outside the map"),
    (["--from", "abc", "--to", GOAL], "LON,LAT"),
    (["--from", "-63.5,44.6,1", "--to", GOAL], "LON,LAT"),
    (["--from", START, "--to", GOAL, "--planner", "dijkstra"], "unknown planner"),
    (["--from", START, "--to", GOAL, "--planner-param", "nodes_x"], "KEY=VALUE"),
    (["--from", START, "--to", GOAL, "--planner-param", "bogus=1"], "no parameter"),
    (["--from", START, "--to", GOAL, "--simplifier-param", "tolerance=-1"], "tolerance"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, message):
    assert message in run_error(capsys, "halifax", *argv)


def test_unreachable_is_one_line_exit_2(capsys):
    geomap = load_map("halifax")
    planner = get_registry().create("planner", "floyd").prepare(geomap)
    comp = planner.graph.components
    sizes = np.bincount(comp)
    assert len(sizes) > 1  # Halifax has separate water bodies on the 100 x 75 grid
    small = np.flatnonzero(comp == np.argmin(sizes))[0]
    big = np.flatnonzero(comp == np.argmax(sizes))[0]
    a, b = planner.graph.lonlat[small], planner.graph.lonlat[big]
    err = run_error(capsys, "halifax", f"--from={a[0]},{a[1]}", f"--to={b[0]},{b[1]}")
    assert err.startswith("harness: error: no plan") and "water bodies" in err
