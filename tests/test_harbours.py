"""The harbour catalogue, map labels in suites, the ``mix`` map and ``harness map list``."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.envs.nav.env import VesselNavEnv
from harness.envs.nav.mixed import MixedMapEnv
from harness.errors import ConfigError, HarnessError
from harness.maps import load_map, map_components
from harness.registry import get_registry
from harness.runner.cell import eval_seed, make_env
from harness.suite.cells import expand
from harness.suite.load import load_suite, parse_suite
from harness.suite.schema import as_map_ref
from harness_plugins.maps.harbours import HARBOURS

ROOT = Path(__file__).resolve().parents[1]
REG = get_registry()
#: real maps that build with no parameters (halifax, montreal, the catalogue, third-party ones)
FIXED_REAL_MAPS = [n for n in REG.names("map")
                   if REG.info("map", n).capabilities.get("env_kind") == "nav"
                   and getattr(REG.info("map", n).obj, "default_bbox", None) is not None]


def test_catalogue_has_ten_harbours_beyond_the_paper() -> None:
    names = {h.name for h in HARBOURS}
    assert len(names) == len(HARBOURS) >= 10
    assert not names & {"halifax", "montreal"}
    assert names <= set(FIXED_REAL_MAPS), "every catalogue row is a registered map"
    for h in HARBOURS:
        assert REG.info("map", h.name).description  # harness list shows a description


@pytest.mark.parametrize("name", FIXED_REAL_MAPS)
def test_fixed_real_map_builds_has_water_and_gives_100_plans(name: str) -> None:
    geomap = load_map(name)  # cached after the first build
    assert 0.05 < geomap.water_fraction < 0.95, "water and something to avoid"
    env = VesselNavEnv(map=name)  # the defaults: d_max 0.02, 30 obstacles, floyd + rdp
    env.plan_sampler.reseed(0)
    lengths = []
    for i in range(100):
        plan, _ = env.plan_sampler.make_plan(i)
        assert len(plan.path) >= 2 and not geomap.is_land(*plan.path.T).any()
        lengths.append(float(np.hypot(*(np.asarray(plan.destination) - plan.origin))))
    assert max(lengths) <= 0.02 + 1e-9
    env.close()


# -- map labels ----------------------------------------------------------------------------
LABELLED = textwrap.dedent("""\
    name: labels
    seeds: [0]
    agents:
      - {name: greedy}
      - {name: random, train_maps: [bos]}
    train_maps: [halifax, {name: gshhs, label: bos, params: {bbox: [-71.06, -70.90, 42.30, 42.40]}}]
    test_maps:
      - halifax
      - {name: gshhs, label: bos, params: {bbox: [-71.06, -70.90, 42.30, 42.40]}}
      - {name: gshhs, label: nyc, params: {bbox: [-74.10, -73.95, 40.55, 40.72]}}
    train: {batches: 1, plans: 2, test_plans: 2}
    evaluate: {plans: 3}
    """)


def test_map_labels_name_cells_and_agent_filters() -> None:
    suite = parse_suite(LABELLED, "labels.yaml")
    cells = expand(suite)
    assert sorted(c.dirname.split("__")[2] for c in cells) == ["bos", "bos", "halifax"]
    random_cell = next(c for c in cells if c.agent.name == "random")
    assert random_cell.train_map.display == "bos"  # agent train_maps name maps by label
    assert [m.display for m in random_cell.test_maps] == ["halifax", "bos", "nyc"]


def test_two_maps_under_one_name_are_refused_with_the_line() -> None:
    text = LABELLED.replace("label: nyc", "label: bos")
    with pytest.raises(ConfigError, match=r"labels\.yaml:\d+: .*two different maps are called 'bos'"):
        parse_suite(text, "labels.yaml")
    unlabelled = LABELLED.replace("label: nyc, ", "").replace("label: bos, ", "")
    with pytest.raises(ConfigError, match="two different maps are called 'gshhs'.*distinct `label`"):
        parse_suite(unlabelled, "labels.yaml")
    with pytest.raises(ConfigError, match="label"):
        parse_suite(LABELLED.replace("label: nyc", "label: 'a/b'"), "labels.yaml")


def test_a_label_changes_neither_old_cell_keys_nor_plans() -> None:
    # suites without map labels keep the cell folders of the committed reference results
    ref = ROOT / "results" / "reference" / "defaults-halifax"
    if not (ref / "cells").is_dir():
        pytest.skip("reference results not present")
    suite, _ = load_suite(ROOT / "suites" / "defaults-halifax.yaml")
    assert {c.dirname for c in expand(suite)} == {p.name for p in (ref / "cells").iterdir()}
    # the same map under a label is evaluated on the same plans
    cell = expand(parse_suite(LABELLED, "labels.yaml"))[0]
    bare = as_map_ref("halifax")
    labelled = bare.model_copy(update={"label": "hfx"})
    assert eval_seed(cell, bare, "eval") == eval_seed(cell, labelled, "eval")


def test_labelled_maps_run_and_show_under_their_labels(tmp_path: Path) -> None:
    path = tmp_path / "labels.yaml"
    path.write_text(LABELLED)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--jobs", "1"]) == 0
    import pandas as pd

    board = pd.read_csv(tmp_path / "out" / "leaderboard.csv")
    assert set(board["test_map"]) == {"halifax", "bos", "nyc"}
    assert set(board["train_map"]) == {"halifax", "bos"}
    summary = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert {"bos", "nyc"} <= set(summary["test_map"])


# -- the mix map -----------------------------------------------------------------------------
def test_mix_parameters_are_checked() -> None:
    assert map_components("mix", {"maps": ["boston", {"name": "sydney"}]}) == [
        ("boston", {}), ("sydney", {})]
    assert map_components("halifax", {}) is None
    for bad, match in ((["boston"], "at least two"), (["boston", "toy-horizontal"], "real maps only"),
                       (["boston", "boston"], "twice"), (["boston", {"name": "mix"}], "another mix"),
                       (["boston", 3], "map name or"), (["boston", "no-such-map"], "no-such-map")):
        with pytest.raises(HarnessError, match=match):
            map_components("mix", {"maps": bad})
    with pytest.raises(HarnessError, match="no raster of its own"):
        load_map("mix", maps=["boston", "sydney"])


def _mix_cell(maps: list[str], **env: object):
    text = textwrap.dedent(f"""\
        name: mixed
        agents: [{{name: greedy}}]
        train_maps: [{{name: mix, label: m, params: {{maps: {json.dumps(maps)}}}}}]
        test_maps: [halifax]
        env: {json.dumps(env)}
        """)
    return expand(parse_suite(text, "mix.yaml"))[0]


def test_mixed_env_hands_out_plans_in_turn_and_keeps_a_plan_on_its_map() -> None:
    cell = _mix_cell(["boston", "sydney", "rotterdam"], episode="goal")
    env = make_env(cell, cell.train_map, "discrete")
    assert isinstance(env, MixedMapEnv)
    _, info = env.reset(seed=3)
    maps, plan_ids = [info["map"]], [(info["map"], info["plan_id"])]
    while len(plan_ids) < 7:
        _, _, term, trunc, info = env.step(env.action_space.sample())
        if term or trunc:
            ended = info.get("plan_ended", True)
            before = env.active_map
            _, info = env.reset()
            if not ended:
                assert env.active_map == before, "a plan in progress stays on its map"
            else:
                maps.append(info["map"])
                plan_ids.append((info["map"], info["plan_id"]))
    assert maps[:6] == ["boston", "sydney", "rotterdam"] * 2
    assert env.unwrapped.core.geomap.name == env.active_map  # what augmentations read
    # the same seed gives the same plans; another seed other plans
    first = [make_env(cell, cell.train_map, "discrete").reset(seed=s)[1]["position"] for s in (3, 3, 4)]
    assert np.allclose(first[0], first[1]) and not np.allclose(first[0], first[2])


def test_mix_runs_as_a_train_map(tmp_path: Path) -> None:
    path = tmp_path / "mix.yaml"
    path.write_text(textwrap.dedent("""\
        name: mixrun
        agents: [{name: dqn, params: {learning_starts: 8, batch_size: 8}}]
        train_maps: [{name: mix, label: two, params: {maps: [boston, sydney]}}]
        test_maps: [halifax, two]
        train: {batches: 1, plans: 4, test_plans: 2, updates_per_step: 0.05}
        evaluate: {plans: 4}
        """).replace("[halifax, two]", "[halifax, {name: mix, label: two, params: {maps: [boston, sydney]}}]"))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--jobs", "1"]) == 0
    res = json.loads(next((tmp_path / "out" / "cells").glob("*/result.json")).read_text())
    assert res["status"] == "ok" and set(res["evaluation"]) == {"halifax", "two"}


def test_map_list_shows_the_catalogue(capsys: pytest.CaptureFixture) -> None:
    assert main(["map", "list", "--json"]) == 0
    rows = {r["name"]: r for r in map(json.loads, capsys.readouterr().out.splitlines())}
    for h in HARBOURS:
        assert rows[h.name]["bbox"] == list(h.bbox) and rows[h.name]["kind"] == "nav"
    assert rows["mix"]["bbox"] is None


def test_difficulty_joins_plan_geometry_and_ratd(tmp_path: Path, capsys) -> None:
    """``harness difficulty`` (harness.runner.difficulty)."""
    import csv

    ref = ROOT / "results" / "reference" / "harbours"
    args = ["difficulty", "--maps", "halifax", "boston", "--plans", "5", "--out", str(tmp_path / "d.csv")]
    if (ref / "summary.csv").is_file():
        args.insert(1, str(ref))
    assert main(args) == 0
    rows = {r["map"]: r for r in csv.DictReader((tmp_path / "d.csv").open())}
    assert set(rows) == {"halifax", "boston"}
    for r in rows.values():
        assert float(r["tortuosity_mean"]) >= 1.0 and 0.0 <= float(r["near_land_5px"]) <= 1.0
        assert 0.5 < float(r["path_km_median"]) < 3.0  # d_max 0.02 deg is ~2.2 km
        if str(ref) in args:
            assert 0.0 <= float(r["random_iqm"]) < float(r["greedy_iqm"]) <= float(r["avoid_iqm"])
    if (ref / "difficulty.csv").is_file():  # the committed table's RATD is its folder's summary
        from harness.runner.difficulty import ratd_columns

        ratd = ratd_columns(ref)
        for r in csv.DictReader((ref / "difficulty.csv").open()):
            point, lo, hi, _ = ratd[("greedy", r["map"])]
            assert (float(r["greedy_iqm"]), r["greedy_ci"]) == (round(point, 1), f"[{lo:.1f}, {hi:.1f}]")


def test_difficulty_user_errors_are_one_line(tmp_path: Path, capsys) -> None:
    assert main(["difficulty", str(tmp_path), "--maps", "halifax", "--plans", "2"]) == 2
    assert "has no summary.csv" in capsys.readouterr().err
    assert main(["difficulty", "--maps", "halifax", "--plans", "0"]) == 2
    assert "--plans must be at least 1" in capsys.readouterr().err
