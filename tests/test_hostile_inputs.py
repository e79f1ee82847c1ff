"""Hostile inputs, round 3: each class of bad input is one line on stderr and exit code 2 (CLI)
or a ConfigError (Python), nothing is written outside the results folder or half-written inside
it, and damaged results are left out with a warning rather than crashing a reader."""

from __future__ import annotations

import json
import shutil
import textwrap
from pathlib import Path

import pytest

from harness.cli import main
from harness.errors import ConfigError

TINY = textwrap.dedent("""\
    name: hostile
    seeds: [0]
    agents:
      - {name: random}
    augmentations: [none]
    train_maps: [toy-horizontal]
    test_maps: [toy-horizontal]
    train: {batches: 1, plans: 2, test_plans: 2}
    evaluate: {plans: 4}
    """)

NAV = TINY.replace("toy-horizontal", "halifax")


def _one_line(capsys, *needles: str) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("harness: error: ") and "\n" not in err, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


def _refused(tmp_path: Path, capsys, text: str, *needles: str, argv: tuple = ()) -> str:
    """Run the suite text; assert exit 2, one line naming the problem, nothing written."""
    path = tmp_path / "suite.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet", "--no-plots", *argv]) == 2
    err = _one_line(capsys, *needles)
    assert not out.exists(), "a refused suite must write nothing"
    return err


def _files(root: Path) -> set[str]:
    return {str(p) for p in root.rglob("*")}


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, Path]:
    """A finished two-cell run (random, seeds 0 and 1, toy map) to damage or guard."""
    tmp = tmp_path_factory.mktemp("finished")
    suite = tmp / "suite.yaml"
    suite.write_text(TINY.replace("seeds: [0]", "seeds: [0, 1]"))
    assert main(["run", str(suite), "--out", str(tmp / "out"), "--quiet", "--no-plots"]) == 0
    return suite, tmp / "out"


# -- 1. writes outside the results folder --------------------------------------------------------
@pytest.mark.parametrize("label", ["../../../../../escaped", "/tmp/hostile-absolute", "a/b",
                                   "\\udcff", "a\\0b", ".hidden", "", "x" * 65])
def test_agent_labels_cannot_leave_or_nest_in_the_results_folder(tmp_path, capsys, label):
    work = tmp_path / "deep" / "er" / "still"
    work.mkdir(parents=True)
    before = _files(tmp_path)
    text = TINY.replace("- {name: random}", f'- {{name: random, label: "{label}"}}')
    _refused(work, capsys, text, "suite.yaml:4", "agents.0.label")
    assert _files(tmp_path) == before | {str(work / "suite.yaml")}
    assert not list(Path("/tmp").glob("hostile-absolute*"))


@pytest.mark.parametrize("name", ["../random", "ran/dom", "\\0"])
def test_agent_names_that_would_be_paths_are_refused(tmp_path, capsys, name):
    _refused(tmp_path, capsys, TINY.replace("- {name: random}", f'- {{name: "{name}"}}'),
             "agents.0.name")


def test_a_plugin_whose_name_cannot_be_a_folder_is_broken():
    from harness.hookspecs import hookimpl
    from harness.registry import Registry

    class Bad:
        name = "../evil"
        capabilities = {"action_types": ["discrete"]}

    class Plugin:
        @staticmethod
        @hookimpl
        def register_agents():
            return [Bad]

    reg = Registry.discover(extra_plugins=[Plugin])
    assert "../evil" not in reg.names("agent")
    assert any("cannot name a results folder" in b.error for b in reg.broken)
    assert "random" in reg.names("agent")


# -- 2. the reference guard ----------------------------------------------------------------------
@pytest.fixture
def reference(finished, tmp_path) -> Path:
    ref = tmp_path / "reference" / "X"
    shutil.copytree(finished[1], ref)
    (ref / ".reference").write_text("committed\n")
    return ref


@pytest.mark.parametrize("argv", [
    ["run", "{suite}", "--out", "{ref}/cells/sub"],
    ["run", "{suite}", "--out", "{ref}/cells/../cells/deeper/still"],
    ["plot", "{ref}", "--out", "{ref}/figures"],
    ["plot", "{ref}", "--out", "{ref}/cells/x/figs"],
    ["report", "{ref}", "--out", "{ref}/report.html", "--episodes", "0"],
    ["report", "{ref}", "--out", "{cell}/result.json", "--episodes", "0"],
    ["report", "{ref}", "--episodes", "0"],
    ["leaderboard", "{ref}", "--write"],
    ["figures", "vesselnav", "--out", "{ref}/cells/frame.png"],
    ["ais", "synth", "--map", "halifax", "--out", "{ref}/traffic.csv"],
])
def test_no_output_path_inside_a_reference_folder(finished, reference, capsys, argv):
    cell = next(reference.glob("cells/*"))
    argv = [a.format(suite=finished[0], ref=reference, cell=cell) for a in argv]
    before = {p: p.read_bytes() for p in reference.rglob("*") if p.is_file()}
    assert main(argv) == 2, argv
    _one_line(capsys, "committed reference results", str(reference))
    assert {p: p.read_bytes() for p in reference.rglob("*") if p.is_file()} == before
    assert {p for p in reference.rglob("*")} == {p for p in before} | {
        p for p in reference.rglob("*") if p.is_dir()}


def test_a_symlink_into_a_reference_folder_is_refused(reference, tmp_path, capsys):
    link = tmp_path / "link"
    link.symlink_to(reference / "cells")
    assert main(["plot", str(reference), "--out", str(link / "figs")]) == 2
    _one_line(capsys, "committed reference results")
    assert not (reference / "cells" / "figs").exists()


def test_library_writers_refuse_reference_folders_too(reference):
    from harness.runner.leaderboard import write_tables
    from harness.runner.plots import write_figures
    from harness.runner.report import write_report

    for call in (lambda: write_tables(reference), lambda: write_figures(reference),
                 lambda: write_report(reference, out=reference / "cells" / "r.html", episodes=0)):
        with pytest.raises(ConfigError, match="committed reference results"):
            call()


# -- 3. NaN and infinite hyper-parameters ----------------------------------------------------------
#: parameters a plugin needs to be built at all (everything else has a default)
REQUIRED = {("map", "open-water"): {"bbox": [-63.6, -63.5, 44.6, 44.7]}}


def _numeric_fields():
    """(kind, plugin, field) of every float/int field of every built-in plugin's Config."""
    import typing

    from harness.config import config_fields, plugin_config
    from harness.kinds import KINDS
    from harness.registry import get_registry

    reg = get_registry()
    out = []
    for kind in KINDS:
        for name in reg.names(kind):
            if reg.info(kind, name).distribution not in ("vessel-harness", "<local>"):
                continue
            config = plugin_config(reg.get(kind, name))
            if config is None:
                continue
            hints = typing.get_type_hints(config)
            for f in config_fields(config):
                text = str(hints.get(f.name))
                if text in ("<class 'float'>", "<class 'int'>", "float | None", "int | None"):
                    out.append((kind, name, f.name))
    return out


NUMERIC_FIELDS = _numeric_fields()


def test_every_plugin_kind_has_numeric_fields_to_check():
    kinds = {k for k, _, _ in NUMERIC_FIELDS}
    assert {"agent", "planner", "simplifier", "map", "augmentation", "dynamics"} <= kinds, kinds
    assert len(NUMERIC_FIELDS) > 100


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), float("-inf")],
                         ids=["nan", "inf", "-inf"])
def test_no_numeric_hyper_parameter_of_any_plugin_takes_nan_or_inf(bad):
    from harness.agents.config import resolve_config
    from harness.registry import get_registry, validate_params

    reg = get_registry()
    missed = []
    for kind, name, field in NUMERIC_FIELDS:
        params = {**REQUIRED.get((kind, name), {}), field: bad}
        try:
            if kind == "agent":
                resolve_config(reg.get(kind, name), "nav", params, f"agent {name!r}")
            else:
                validate_params(kind, name, params)
        except ConfigError as exc:
            if field not in str(exc):
                missed.append(f"{kind} {name}.{field}: {exc}")
        except Exception as exc:  # noqa: BLE001 - a traceback is what this test catches
            missed.append(f"{kind} {name}.{field}: {type(exc).__name__}: {exc}")
        else:
            missed.append(f"{kind} {name}.{field} took {bad}")
    assert not missed, "\n".join(missed)


@pytest.mark.parametrize("agent,param,needle", [
    ("dqn", "gamma: .nan", "gamma must be a finite number"),
    ("dqn", "eps_end: .nan", "eps_end must be a finite number"),
    ("dqn", "target_update_interval: .nan", "target_update_interval must be a finite number"),
    ("dqn", "buffer_size: .inf", "buffer_size must be a finite number"),
    ("ddpg", "tau: .nan", "tau must be a finite number"),
    ("td3", "target_noise: -.inf", "target_noise must be a finite number"),
])
def test_nan_hyper_parameters_are_refused_at_load(tmp_path, capsys, agent, param, needle):
    text = NAV.replace("- {name: random}", f"- {{name: {agent}, params: {{{param}}}}}")
    if agent != "dqn":
        text += "env: {action_type: continuous}\n"
    _refused(tmp_path, capsys, text, "suite.yaml:4", needle)


def test_nan_inside_lists_and_mappings_of_plugin_parameters():
    from harness.registry import validate_params

    with pytest.raises(ConfigError, match=r"bbox\[1\] must be a finite number"):
        validate_params("map", "gshhs", {"bbox": [-63.6, float("nan"), 44.6, 44.7]})
    with pytest.raises(ConfigError, match=r"penalties\[0\] must be a finite number"):
        validate_params("planner", "astar", {"penalties": [float("inf")]})


def test_check_range_refuses_nan_and_inf_whatever_the_bounds():
    from harness.config import check_range

    for value in (float("nan"), float("inf")):
        with pytest.raises(ConfigError, match="finite"):
            check_range("agent 'x'", "lr", value, 0.0, lo_open=True)
        with pytest.raises(ConfigError, match="finite"):
            check_range(None, "anything", value)


# -- 4. settings that would fail at run time are refused at load ---------------------------------
@pytest.mark.parametrize("env,needle", [
    ("{kind: multi, d_max: .nan}", "d_max must be a finite number"),
    ("{kind: multi, traffic_vessels: 1000000000}", "traffic_vessels must be at most 10,000"),
    ("{traffic: synthetic, traffic_vessels: 1000000000}", "traffic_vessels must be at most 10,000"),
    ("{kind: multi, velocity: 1.0e+9}", "velocity must be at most 1 degrees"),
    ("{velocity: 1.0e+9}", "velocity must be at most 1 degrees"),
    ("{velocity: 0.5}", "pixels a step on map 'halifax'"),
    ("{kind: multi, velocity: 0.5}", "pixels a step on map 'halifax'"),
    ("{kind: multi, d_max: 1.0e+9}", "d_max must be at most 10 degrees"),
    ("{d_max: 1.0e+9}", "d_max must be at most 10 degrees"),
    ("{kind: multi, d_min: 0.05, d_max: 0.02}", "d_min (0.05) must be smaller than d_max (0.02)"),
    ("{kind: multi, d_min: [0.01, 0.03], d_max: 0.02}", "d_min (0.03) must be smaller"),
    ("{kind: multi, ego: 100000}", "ego must be at most 1,000"),
    ("{kind: multi, egos: 2}", "no parameter 'egos'"),
    ("{kind: multi, time_step: .inf}", "time_step must be a finite number"),
    ("{kind: multi, traffic_vessels: 9000, traffic_duration: 86400}", "track points"),
    ("{traffic: synthetic, traffic_speed: [[1.0e+9, 1.0e+9]]}", "<= 100"),
    ("{kind: multi, traffic_speed: [[5, 1.0e+9]]}", "<= 100"),
    ("{traffic_ais: /dev/zero}", "/dev/zero is a character device"),
    ("{kind: multi, traffic: ais, ais: /dev/zero}", "/dev/zero is a character device"),
    ("{traffic_ais: /nonexistent/ais.csv}", "AIS file /nonexistent/ais.csv not found"),
])
def test_env_settings_that_fail_at_run_time_are_refused_at_load(tmp_path, capsys, env, needle):
    _refused(tmp_path, capsys, NAV + f"env: {env}\n", "suite.yaml:10", needle)


@pytest.mark.parametrize("agent", ["dqn", "td3"])
def test_replay_capacity_is_bounded_at_load(tmp_path, capsys, agent):
    text = NAV.replace("- {name: random}", f"- {{name: {agent}, params: {{buffer_size: 1000000000000}}}}")
    if agent == "td3":
        text += "env: {action_type: continuous}\n"
    _refused(tmp_path, capsys, text, "suite.yaml:4", "buffer_size must be in [1, 10000000]")


def test_replay_buffer_itself_refuses_a_capacity_beyond_the_cap():
    from harness.agents.replay import ReplayBuffer

    with pytest.raises(ConfigError, match="10,000,000"):
        ReplayBuffer(10**12, (51, 51))


def test_the_env_runs_the_same_checks_as_the_loader():
    from harness.envs.multi.env import MultiVesselNavEnv
    from harness.envs.nav.env import VesselNavEnv

    with pytest.raises(ConfigError, match="traffic_vessels must be at most"):
        MultiVesselNavEnv(map="halifax", traffic_vessels=10**9)
    with pytest.raises(ConfigError, match="pixels a step"):
        VesselNavEnv(map="halifax", velocity=0.5)


def test_a_d_max_larger_than_the_map_says_so_when_no_plan_is_found():
    from harness.envs.nav.env import VesselNavEnv
    from harness.errors import MapError

    env = VesselNavEnv(map="halifax", d_max=9.0, plan_attempts=1, obstacles=0)
    with pytest.raises(MapError, match="larger than the map"):
        for seed in range(5):
            env.reset(seed=seed)


# -- 5. hangs ------------------------------------------------------------------------------------
def test_a_million_seeds_is_refused_at_once(tmp_path, capsys):
    import time

    t0 = time.perf_counter()
    _refused(tmp_path, capsys, TINY, "lists 1,000,001 seeds", "HARNESS_MAX_CELLS",
             argv=("--seeds", "0-1000000"))
    assert time.perf_counter() - t0 < 2.0


def test_seed_repeats_are_found_in_linear_time():
    import time

    from harness.suite.overrides import parse_seeds

    t0 = time.perf_counter()
    assert len(parse_seeds("0-9999")) == 10_000
    with pytest.raises(ConfigError, match="seed 9998 twice"):
        parse_seeds("0-9998,9998")
    assert time.perf_counter() - t0 < 1.0


def test_seeds_that_push_the_suite_over_the_cell_limit(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("HARNESS_MAX_CELLS", "3")
    text = TINY.replace("- {name: random}", "- {name: random}\n  - {name: greedy}")
    _refused(tmp_path, capsys, text, "--seeds makes the suite 4 cells", argv=("--seeds", "0-1"))


@pytest.mark.parametrize("speed", ["1e9,1e9", "5,1e9", "nan,nan", "0,5", "inf,inf"])
def test_synthetic_traffic_speed_is_bounded(tmp_path, capsys, speed):
    out = tmp_path / "t.csv"
    assert main(["ais", "synth", "--map", "halifax", "--speed", speed, "--out", str(out)]) == 2
    _one_line(capsys, "--speed", "<= 100")
    assert not out.exists()


def test_synthetic_traffic_speed_is_bounded_in_the_library_too():
    from harness.ais.synth import synthetic_traffic
    from harness.maps import load_map

    with pytest.raises(ConfigError, match="<= 100"):
        synthetic_traffic(load_map("halifax"), 2, 60.0, speed_kn=(1e9, 1e9))


@pytest.mark.parametrize("command", ["show", "check"])
def test_ais_readers_have_a_file_size_cap(tmp_path, capsys, monkeypatch, command):
    log = tmp_path / "big.nmea"
    log.write_text("!AIVDM,1,1,,A,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\n" * 100)
    monkeypatch.setenv("HARNESS_MAX_AIS_BYTES", "1000")
    argv = ["ais", command, str(log), "--map", "halifax"]
    if command == "show":
        argv += ["--out", str(tmp_path / "t.png")]
    assert main(argv) == 2
    _one_line(capsys, "more than the limit of 1,000", "HARNESS_MAX_AIS_BYTES")
    assert not (tmp_path / "t.png").exists()


@pytest.mark.parametrize("what", ["fifo", "/dev/zero", "folder"])
def test_a_suite_that_is_not_a_regular_file_is_refused_before_it_is_opened(tmp_path, capsys, what):
    import os

    if what == "fifo":
        path = tmp_path / "suite.yaml"
        os.mkfifo(path)  # opening it for reading would block forever
    elif what == "folder":
        path = tmp_path
    else:
        path = Path(what)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    _one_line(capsys, "not a regular file")
    assert not out.exists()


@pytest.mark.parametrize("argv", [
    ["map", "show", "halifax", "--dpi", "100000"],
    ["map", "show", "halifax", "--dpi", "0"],
    ["plan", "halifax", "--from", "-63.57,44.63", "--to", "-63.55,44.64", "--dpi", "100000"],
])
def test_dpi_is_bounded(tmp_path, capsys, argv):
    out = tmp_path / "m.png"
    assert main([*argv, "--out", str(out)]) == 2
    _one_line(capsys, "--dpi must be in [1, 600]")
    assert not out.exists()


# -- 8. and 9. smaller CLI problems ----------------------------------------------------------------
def test_ais_synth_with_a_negative_seed_is_one_line(tmp_path, capsys):
    assert main(["ais", "synth", "--map", "halifax", "--seed=-1", "--out", str(tmp_path / "t.csv")]) == 2
    _one_line(capsys, "--seed must be a non-negative integer")


@pytest.mark.parametrize("limit", ["-1", "0", "nan", "inf"])
def test_the_ais_speed_filter_cannot_be_switched_off_by_a_bad_limit(tmp_path, capsys, limit,
                                                                    reference_data):
    ais = reference_data / "ais" / "ais_ferry_simple.csv"
    assert main(["ais", "check", str(ais), "--map", "halifax", f"--max-speed={limit}"]) == 2
    _one_line(capsys, "must be a finite number of knots > 0")


# -- 6. memory -------------------------------------------------------------------------------------
def _png_header_only(path: Path, width: int, height: int) -> None:
    """A valid PNG header claiming ``width`` x ``height`` grey pixels (the data is not there:
    nothing may decode it)."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
                     + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))


def _bounded(code: str, limit_gb: float = 2.0, timeout: float = 60):
    """Run ``code`` in a fresh interpreter under an address-space limit (a regression fails
    instead of taking the machine down)."""
    import subprocess
    import sys

    prelude = (f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({int(limit_gb * 2**30)},"
               f" {int(limit_gb * 2**30)}))\n")
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=timeout)


def test_an_image_map_is_sized_from_its_header_before_decoding(tmp_path):
    png = tmp_path / "huge.png"
    _png_header_only(png, 32_000, 32_000)
    res = _bounded(f"""
        from harness.errors import HarnessError
        from harness.maps import load_map
        try:
            load_map("image", path={str(png)!r}, bbox="0,1,0,1")
        except HarnessError as exc:
            print("REFUSED", exc)
        """)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "REFUSED" in res.stdout and "1,024,000,000 pixels, more than max_pixels" in res.stdout


def test_an_npy_map_is_sized_from_its_header_too(tmp_path):
    import numpy as np

    from harness.errors import MapError
    from harness.maps import load_map

    np.save(tmp_path / "m.npy", np.zeros((300, 300), bool))
    with pytest.raises(MapError, match="90,000 pixels, more than max_pixels"):
        load_map("image", path=str(tmp_path / "m.npy"), bbox="0,1,0,1", max_pixels=1000)


@pytest.mark.parametrize("threads", ["100000", "0"])
def test_threads_are_capped(tmp_path, capsys, threads):
    _refused(tmp_path, capsys, TINY, "--threads", "[1, 256]", argv=("--threads", threads))


def test_jobs_are_capped(tmp_path, capsys):
    _refused(tmp_path, capsys, TINY, "--jobs must be in [1, 256]", argv=("--jobs", "100000"))


def test_result_and_suite_records_linked_to_dev_zero_are_damaged_not_read(finished, tmp_path, capsys):
    suite, src = finished
    out = tmp_path / "out"
    shutil.copytree(src, out)
    victim = sorted(out.glob("cells/*/result.json"))[0]
    victim.unlink()
    victim.symlink_to("/dev/zero")
    (out / "suite.json").unlink()
    (out / "suite.json").symlink_to("/dev/zero")
    assert main(["leaderboard", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"harness: warning: {victim}" in err and "character device" in err
    assert main(["run", str(suite), "--out", str(out), "--resume", "--quiet", "--no-plots"]) == 0
    assert "1 cell(s) run, 1 kept" in capsys.readouterr().out
    assert not victim.is_symlink() and json.loads(victim.read_text())["status"] == "ok"


def test_a_claims_file_that_is_a_device_is_refused(finished, capsys):
    assert main(["claims", str(finished[1]), "--claims", "/dev/zero"]) == 2
    _one_line(capsys, "claims file /dev/zero is a character device")


# -- 7. damaged result.json: one schema for every reader -----------------------------------------
def _ev(r):
    return r["evaluation"]["toy-horizontal"]


DAMAGE = {
    "plans 0": lambda r: _ev(r).update(plans=0, successes=0),
    "plans 1e400": lambda r: _ev(r).update(plans=10**400),
    "counts as strings": lambda r: _ev(r).update(outcomes={"hit_land": "3"}),
    "successes as string": lambda r: _ev(r).update(successes="3"),
    "negative outcome count": lambda r: _ev(r).update(outcomes={"hit_land": -1}),
    "outcome above plans": lambda r: _ev(r).update(outcomes={"timeout": 10**6}),
    "agent without name": lambda r: r["config"]["agent"].pop("name"),
    "env a string": lambda r: r["config"].update(env="abc"),
    "wall_s a string": lambda r: r.update(wall_s="x"),
    "wall_s NaN": lambda r: r.update(wall_s=float("nan")),
    "plan_records an int": lambda r: _ev(r).update(plan_records=5),
    # the JSON layout of older folders (records inside result.json) is still validated
    "plan_records ragged": lambda r: _ev(r).update(plan_records={"success": [True, False],
                                                                 "planned": [1.0]}),
    "recorded negative": lambda r: _ev(r).update(recorded=-1),
    "risk a string": lambda r: _ev(r).update(risk="x"),
    "training_curve a dict": lambda r: r.update(training_curve={"a": 1}),
    "training_curve of strings": lambda r: r.update(training_curve=["x"]),
    "nested 100,000 deep": None,
}


@pytest.fixture(scope="module")
def damaged(finished, tmp_path_factory) -> dict[str, tuple[Path, Path]]:
    """One copy of the finished run per kind of damage, its first cell damaged."""
    root = tmp_path_factory.mktemp("damaged")
    out = {}
    for i, (name, damage) in enumerate(DAMAGE.items()):
        folder = root / f"d{i}"
        shutil.copytree(finished[1], folder)
        victim = sorted(folder.glob("cells/*/result.json"))[0]
        if damage is None:
            victim.write_text("[" * 100_000 + "]" * 100_000)
        else:
            res = json.loads(victim.read_text())
            damage(res)
            victim.write_text(json.dumps(res))
        out[name] = (folder, victim)
    return out


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_every_reader_leaves_a_damaged_cell_out_with_a_warning(damaged, capsys, damage):
    folder, victim = damaged[damage]
    for argv in (["leaderboard", str(folder)], ["leaderboard", str(folder), "--summary"],
                 ["compare", str(folder), "random", "random", "--min-seeds", "1"]):
        assert main(argv) == 0, (argv, capsys.readouterr().err)
        err = capsys.readouterr().err
        assert "Traceback" not in err
        assert err.count(f"harness: warning: {victim}") == 1 and err.count("\n") == 1, err


@pytest.mark.parametrize("damage", ["plans 0", "negative outcome count", "training_curve a dict",
                                    "plan_records ragged"])
def test_plot_and_report_leave_a_damaged_cell_out(damaged, tmp_path, capsys, damage):
    folder, victim = damaged[damage]
    assert main(["plot", str(folder), "--out", str(tmp_path / "figs")]) == 0
    assert f"harness: warning: {victim}" in capsys.readouterr().err
    assert main(["report", str(folder), "--out", str(tmp_path / "r.html"), "--episodes", "0"]) == 0
    page = (tmp_path / "r.html").read_text()
    assert f"cell {victim.parent.name}: result.json is damaged" in page
    assert "Traceback" not in capsys.readouterr().err


def test_the_schema_holds_for_every_committed_result():
    from harness.runner.results import result_problem

    paths = sorted(Path(__file__).resolve().parents[1].glob("results/**/cells/*/result.json"))
    if not paths:
        pytest.skip("no committed results")
    bad = [(p, result_problem(json.loads(p.read_text()))) for p in paths[::7]]
    assert not [b for b in bad if b[1]], bad[:3]


def test_resume_reruns_a_cell_with_negative_counts(damaged, tmp_path, capsys, finished):
    folder, victim = damaged["negative outcome count"]
    out = tmp_path / "out"
    shutil.copytree(folder, out)
    victim = out / victim.relative_to(folder)
    assert main(["run", str(finished[0]), "--out", str(out), "--resume", "--quiet", "--no-plots"]) == 0
    assert "1 cell(s) run, 1 kept" in capsys.readouterr().out
    outcomes = json.loads(victim.read_text())["evaluation"]["toy-horizontal"]["outcomes"]
    assert all(v >= 0 for v in outcomes.values())


# -- 8. tracebacks -------------------------------------------------------------------------------
@pytest.mark.parametrize("doc,needle", [
    ('{"type": "FeatureCollection", "features": [[1, 2]]}', "must be a JSON object"),
    ('{"type": "FeatureCollection", "features": ' + "[" * 50_000 + "]" * 50_000 + "}",
     "nested too deeply"),
    ('{"type": "Polygon", "coordinates": [[[[0, 0]]]]}', "list of [lon, lat] positions"),
    ('{"type": "MultiPolygon", "coordinates": 7}', "must be a list"),
    ('{"type": "GeometryCollection", "geometries": {"a": 1}}', "must be a list"),
])
def test_malformed_geojson_is_one_line(tmp_path, capsys, doc, needle):
    path = tmp_path / "land.geojson"
    path.write_text(doc)
    out = tmp_path / "m.png"
    assert main(["map", "show", "shapefile", "-p", f"path={path}", "-p", "bbox=0,1,0,1",
                 "--out", str(out)]) == 2
    _one_line(capsys, "GeoJSON", needle)
    assert not out.exists()


def test_ray_that_cannot_start_is_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch):
    ray = pytest.importorskip("ray")

    def refuse(*args, **kwargs):
        raise ConnectionError("Could not find any running Ray instance")

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", refuse)
    _refused(tmp_path, capsys, TINY, "--executor ray: could not start", "ConnectionError",
             argv=("--executor", "ray"))


@pytest.mark.parametrize("env_id", ["harness/GridWorld-v0", "harness/VesselNav-v0"])
@pytest.mark.parametrize("options", [[1, 2], "plan", {1: 2}, {"plan": [1, 2]}])
def test_reset_options_must_be_a_dict(env_id, options):
    import gymnasium

    import harness  # noqa: F401 - registers the envs

    kwargs = {"map": "halifax", "obstacles": 0} if "Vessel" in env_id else {}
    env = gymnasium.make(env_id, **kwargs).unwrapped
    with pytest.raises(ValueError, match=r"reset\(options="):
        env.reset(seed=0, options=options)
    env.reset(seed=0, options=None)


def test_multi_vessel_reset_options_must_be_a_dict():
    from harness.envs.multi.env import MultiVesselNavEnv

    env = MultiVesselNavEnv(map="halifax", ego=1, traffic="none")
    with pytest.raises(ValueError, match=r"reset\(options="):
        env.reset(seed=0, options=[1, 2])


# -- 9. smaller silent problems ------------------------------------------------------------------
@pytest.mark.parametrize("env", ["{d_max: [0.02, 0.02]}", "{obstacles: [3, 5, 3]}",
                                 "{traffic_speed: [[5, 15], [5, 15]]}"])
def test_repeated_values_in_a_crossed_env_list_are_refused(tmp_path, capsys, env):
    _refused(tmp_path, capsys, NAV + f"env: {env}\n", "suite.yaml:10", "twice", "unique")


@pytest.mark.parametrize("action", ["complex-array", "complex-list", "strings"])
def test_a_non_real_continuous_action_is_refused_not_cut(action):
    import numpy as np

    from harness.envs.nav.env import VesselNavEnv

    value = {"complex-array": np.array([0.5 + 1j, 0.1]), "complex-list": [0.5j, 0.0],
             "strings": ["a", "b"]}[action]
    env = VesselNavEnv(map="halifax", obstacles=0, action_type="continuous")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="real numbers"):
        env.step(value)
    env.step(np.array([0.5, 0.1]))


@pytest.mark.parametrize("edit,line,needle", [
    (("- {name: random}", "- {name: random}\n  - {name: nosuch}"), 5, "unknown agent 'nosuch'"),
    (("augmentations: [none]", "augmentations: [none, bogus]"), 5, "unknown augmentation"),
    (("train_maps: [toy-horizontal]", "train_maps: [toy-horizontal, atlantis]"), 6, "unknown map"),
    (("- {name: random}", "- {name: random}\n  - {name: td3}"), 5, "combinations that cannot work"),
    (("- {name: random}", "- {name: random, train_maps: [halifax]}"), 4, "not in the suite's"),
])
def test_plugin_and_combination_errors_name_file_and_line(tmp_path, capsys, edit, line, needle):
    _refused(tmp_path, capsys, TINY.replace(*edit), f"suite.yaml:{line}:", needle)


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc")
def test_a_killed_worker_fails_only_the_cell_it_held(tmp_path):
    """(~20 s: two pools of two spawned workers) kill -9 of one worker of --jobs 2."""
    import os
    import signal
    import subprocess
    import sys
    import time

    suite = tmp_path / "s.yaml"
    suite.write_text(TINY.replace("seeds: [0]", "seeds: [0, 1, 2, 3]").replace(
        "plans: 2, test_plans", "plans: 10000, test_plans"))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "harness.cli", "run", str(suite), "--out",
                             str(out), "--jobs", "2", "--quiet", "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def workers() -> list[int]:
        kids = [int(k) for t in Path(f"/proc/{proc.pid}/task").glob("*/children")
                for k in t.read_text().split()]
        return [k for k in kids if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()]

    deadline = time.time() + 90
    while time.time() < deadline and len(list(out.glob("cells/*"))) < 2:
        time.sleep(0.1)
    time.sleep(0.3)
    os.kill(workers()[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=180)
    status = [json.loads(p.read_text())["status"] for p in sorted(out.glob("cells/*/result.json"))]
    assert sorted(status) == ["failed", "ok", "ok", "ok"], (status, err[-2000:])
    assert proc.returncode == 1


def test_the_readme_limits_table_states_the_caps_in_the_code():
    from harness.agents.replay import MAX_CAPACITY
    from harness.ais.data import MAX_SPEED_KN
    from harness.ais.readers import MAX_AIS_BYTES
    from harness.cli.common import MAX_DPI
    from harness.envs.multi.settings import MAX_EGO
    from harness.envs.nav.settings import MAX_D_MAX, MAX_STEP_PX, MAX_TRAFFIC_VESSELS, MAX_VELOCITY
    from harness.maps import DEFAULT_MAX_PIXELS
    from harness.names import MAX_NAME_LENGTH
    from harness.runner.engine import MAX_JOBS, MAX_THREADS
    from harness.runner.results import MAX_RESULT_BYTES, MAX_SUITE_RECORD_BYTES
    from harness_plugins.maps.shapefile import MAX_GEOJSON_BYTES

    section = (Path(__file__).resolve().parents[1] / "docs" / "reference" / "limits.md").read_text()
    rows = {
        "`velocity`": [f"at most {MAX_VELOCITY:g} degree", f"{MAX_STEP_PX:,} pixels"],
        "`d_max`": [f"at most {MAX_D_MAX:g} degrees"],
        "moving traffic": [f"{MAX_TRAFFIC_VESSELS:,}", f"{MAX_SPEED_KN:g} kn", f"{MAX_EGO:,}"],
        "AIS file": [f"{MAX_AIS_BYTES:,} bytes"],
        "replay `buffer_size`": [f"{MAX_CAPACITY:,} transitions"],
        "image map": [f"{DEFAULT_MAX_PIXELS:,}"],
        "GeoJSON": [f"{MAX_GEOJSON_BYTES:,} bytes"],
        "`--dpi`": [f"1 – {MAX_DPI}"],
        "`--threads`": [f"1 – {MAX_THREADS} / 1 – {MAX_JOBS}"],
        "`result.json`": [f"{MAX_RESULT_BYTES:,} / {MAX_SUITE_RECORD_BYTES:,} bytes"],
    }
    lines = section.splitlines()
    for start, needles in rows.items():
        row = next((ln for ln in lines if ln.startswith(f"| {start}")), None)
        assert row is not None, f"no limits row (docs/reference/limits.md) for {start}"
        for needle in needles:
            assert needle in row, (start, needle, row)
    assert f"at most {MAX_NAME_LENGTH} characters" in " ".join(section.split())
