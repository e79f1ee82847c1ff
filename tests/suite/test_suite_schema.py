"""Suite files: validation with file and line, plugin resolution, expansion into cells."""

from __future__ import annotations

import textwrap

import pytest

from harness.errors import ConfigError
from harness.suite.cells import env_settings, expand
from harness.suite.load import parse_suite

GOOD = textwrap.dedent("""\
    name: demo
    seeds: [0, 1]
    agents:
      - {name: dqn, label: A1}
      - {name: dqn, label: B1, env: {velocity: 0.0005}}
      - {name: ddpg, label: C1}
    augmentations: [none, sar]
    planners:
      - {planner: floyd, simplifier: rdp}
    train_maps: [halifax]
    test_maps: [halifax, montreal]
    env: {d_max: [0.02, 0.04], obstacles: 30}
    train: {batches: 2, plans: 20, test_plans: 5}
    evaluate: {plans: 10}
    """)


def test_good_suite_expands_to_the_cross_product():
    suite = parse_suite(GOOD, "good.yaml")
    cells = expand(suite)
    assert len(cells) == 3 * 2 * 1 * 1 * 2 * 2
    assert len({c.key for c in cells}) == len(cells)
    assert {c.env["d_max"] for c in cells} == {0.02, 0.04}
    b1 = next(c for c in cells if c.agent.display == "B1")
    assert b1.env_params()["velocity"] == 0.0005


def test_cell_seed_does_not_depend_on_list_order():
    reordered = GOOD.replace("[none, sar]", "[sar, none]").replace("[0, 1]", "[1, 0]")
    a = {c.key: c.cell_seed for c in expand(parse_suite(GOOD))}
    b = {c.key: c.cell_seed for c in expand(parse_suite(reordered))}
    assert a == b


def test_unknown_key_names_file_line_and_key():
    bad = GOOD.replace("evaluate: {plans: 10}", "evaluate: {plans: 10}\nevalute: {plans: 3}")
    with pytest.raises(ConfigError, match=r"bad\.yaml:15: evalute: unknown key 'evalute'"):
        parse_suite(bad, "bad.yaml")


def test_wrong_type_names_line():
    bad = GOOD.replace("batches: 2", "batches: two")
    with pytest.raises(ConfigError, match=r"bad\.yaml:13: train\.batches"):
        parse_suite(bad, "bad.yaml")


def test_unknown_plugin_name_is_refused_with_closest_match():
    bad = GOOD.replace("name: ddpg", "name: ddgp")
    with pytest.raises(ConfigError, match=r"unknown agent 'ddgp'.*did you mean 'ddpg'"):
        parse_suite(bad, "bad.yaml")


def test_continuous_agent_on_grid_world_is_refused():
    grid = textwrap.dedent("""\
        name: toy
        agents: [{name: dqn}, {name: ddpg}]
        train_maps: [toy-horizontal]
        test_maps: [toy-horizontal, toy-vertical]
        """)
    with pytest.raises(ConfigError, match=r"cannot work.*ddpg\+none on toy-horizontal: the grid-world has discrete"):
        parse_suite(grid, "toy.yaml")


def test_grid_and_real_maps_in_one_suite_test_on_their_own_kind():
    mixed = textwrap.dedent("""\
        name: mixed
        agents:
          - {name: dqn}
          - {name: ddpg, train_maps: [halifax]}
          - {name: random, augmentations: [none]}
        augmentations: [none, sar]
        train_maps: [toy-horizontal, halifax]
        test_maps: [toy-horizontal, toy-vertical, halifax, montreal]
        """)
    cells = expand(parse_suite(mixed, "mixed.yaml"))
    combos = {(c.agent.name, c.augmentation.name, c.train_map.name): [m.name for m in c.test_maps]
              for c in cells}
    assert combos[("dqn", "sar", "toy-horizontal")] == ["toy-horizontal", "toy-vertical"]
    assert combos[("ddpg", "none", "halifax")] == ["halifax", "montreal"]
    assert ("ddpg", "none", "toy-horizontal") not in combos
    assert ("random", "sar", "halifax") not in combos
    assert len(cells) == 4 + 2 + 2


def test_agent_train_override_changes_only_its_cells_and_scales():
    from harness.suite.overrides import scale_suite

    text = GOOD.replace("- {name: ddpg, label: C1}",
                        "- {name: ddpg, label: C1, train: {plans: 40, updates_per_step: 0.5}}")
    suite = parse_suite(text, "override.yaml")
    cells = expand(suite)
    c1 = {c.train for c in cells if c.agent.display == "C1"}
    others = {c.train for c in cells if c.agent.display != "C1"}
    assert c1 == {suite.train.model_copy(update={"plans": 40, "updates_per_step": 0.5})}
    assert others == {suite.train}
    scaled = {c.train for c in expand(scale_suite(suite, 0.5)) if c.agent.display == "C1"}
    assert [(t.batches, t.plans, t.test_plans, t.updates_per_step) for t in scaled] == [(1, 20, 2, 0.5)]
    with pytest.raises(ConfigError, match="plan"):
        parse_suite(GOOD.replace("- {name: ddpg, label: C1}",
                                 "- {name: ddpg, label: C1, train: {plan: 40}}"), "bad.yaml")


def test_train_map_without_test_map_of_its_kind_is_refused():
    bad = GOOD.replace("test_maps: [halifax, montreal]", "test_maps: [toy-vertical]")
    with pytest.raises(ConfigError, match="no test map is"):
        parse_suite(bad, "bad.yaml")


@pytest.mark.parametrize("text, match", [
    ("- just\n- a list\n", "must be a YAML mapping"),
    ("name: [unclosed\n", "not valid YAML"),
    ("name: x\nagents: []\ntrain_maps: [halifax]\ntest_maps: [halifax]\n", "agents"),
    ("name: 'has space'\nagents: [{name: dqn}]\ntrain_maps: [halifax]\ntest_maps: [halifax]\n", "name"),
    ("name: x\nagents: [{name: dqn}, {name: dqn}]\ntrain_maps: [halifax]\ntest_maps: [halifax]\n",
     "labels must be unique"),
])
def test_malformed_suites(text, match):
    with pytest.raises(ConfigError, match=match):
        parse_suite(text, "m.yaml")


def test_yaml_tags_cannot_construct_objects():
    evil = "name: !!python/object/apply:os.system ['echo hi']\nagents: [{name: dqn}]\n"
    with pytest.raises(ConfigError, match="not valid YAML"):
        parse_suite(evil, "evil.yaml")


def test_env_settings_cross_lists_only():
    assert env_settings({"d_max": [0.01, 0.02], "obstacles": 30}) == [
        {"d_max": 0.01, "obstacles": 30}, {"d_max": 0.02, "obstacles": 30}]
    assert env_settings({}) == [{}]


def test_exclude_leaves_matching_settings_out_and_refuses_what_matches_nothing():
    text = GOOD.replace("env: {d_max: [0.02, 0.04], obstacles: 30}",
                        "env: {d_max: [0.02, 0.04], obstacles: [0, 30]}\n"
                        "exclude:\n  - {d_max: 0.04, obstacles: 0}")
    cells = expand(parse_suite(text, "x.yaml"))
    settings = {(c.env["d_max"], c.env["obstacles"]) for c in cells}
    assert settings == {(0.02, 0), (0.02, 30), (0.04, 30)} and len(cells) == 3 * 2 * 3 * 2
    # the cells left are the ones (same keys) the suite without exclude has
    full = {c.key for c in expand(parse_suite(text.split("exclude:")[0], "x.yaml"))}
    assert {c.key for c in cells} < full
    for bad, says in [("  - {velocity: 0.001}", "does not list"),
                      ("  - {d_max: 0.03}", "not one of the suite's values"),
                      ("  - {}", "is empty")]:
        with pytest.raises(ConfigError, match=says):
            parse_suite(text.replace("  - {d_max: 0.04, obstacles: 0}", bad), "x.yaml")


SUITES = sorted(p for p in (__import__("pathlib").Path(__file__).resolve().parents[2] / "suites").glob("*.yaml")
                if not p.name.endswith(".claims.yaml"))


@pytest.mark.parametrize("path", SUITES, ids=[p.name for p in SUITES])
def test_shipped_suites_are_valid(path):
    from harness.suite.load import load_suite

    suite, _ = load_suite(path)
    assert expand(suite)


def test_train_env_changes_the_training_env_only_and_keeps_other_keys():
    text = GOOD.replace("- {name: ddpg, label: C1}",
                        "- {name: ddpg, label: C1, train_env: {obstacles: 0}}")
    cells = expand(parse_suite(text, "train-env.yaml"))
    plain = {c.key for c in expand(parse_suite(GOOD, "good.yaml"))}
    c1 = [c for c in cells if c.agent.display == "C1"]
    # an agent without train_env keeps its key; one with it is a different cell
    assert {c.key for c in cells if c.agent.display != "C1"} < plain
    assert not {c.key for c in c1} & plain
    for c in c1:
        assert c.env_params()["obstacles"] == 30 and c.for_training().env_params()["obstacles"] == 0
    assert all(c.for_training() is c for c in cells if c.agent.display != "C1")


@pytest.mark.parametrize("train_env, match", [
    ("{frames: 2}", r"bad\.yaml:6: .*train_env sets 'frames', which changes what the agent sees"),
    ("{obstacle: 0}", r"bad\.yaml:6: train_env: .*no setting 'obstacle'; did you mean 'obstacles'"),
    ("{d_max: -1}", r"bad\.yaml:6: train_env: .*d_max"),
])
def test_a_bad_train_env_is_refused_at_load(train_env, match):
    text = GOOD.replace("- {name: ddpg, label: C1}", f"- {{name: ddpg, label: C1, train_env: {train_env}}}")
    with pytest.raises(ConfigError, match=match):
        parse_suite(text, "bad.yaml")
