"""Hostile and unusual input: every case is one line on stderr and exit code 2 (CLI) or a
ConfigError (Python), nothing is written for a refused suite, and work and memory stay bounded
(the resource cases run in a subprocess under an address-space limit, so a regression fails
instead of taking the machine down)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import pytest

from harness.cli import main
from harness.errors import ConfigError

BASE = textwrap.dedent("""\
    name: hard
    seeds: [0]
    agents:
      - {name: random}
    train_maps: [halifax]
    test_maps: [halifax]
    train: {batches: 1, plans: 2, test_plans: 2}
    evaluate: {plans: 3}
    """)


def _refused(tmp_path: Path, capsys, text: str | bytes, *needles: str, argv: tuple = ()) -> str:
    """Run the suite text; assert exit 2, one line naming the problem, nothing written."""
    path = tmp_path / "suite.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("harness: error: ") and "\n" not in err, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    assert not out.exists(), "a refused suite must write nothing"
    return err


# -- resource exhaustion -------------------------------------------------------------------------
def _bounded(code: str, limit_gb: float = 3.0, timeout: float = 60) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter under an address-space limit and a time limit."""
    prelude = (f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({int(limit_gb * 2**30)},"
               f" {int(limit_gb * 2**30)}))\n")
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout)


def test_forty_crossed_env_keys_are_counted_not_built(tmp_path, capsys):
    env = ", ".join(f"reward_step{i}: [0, 1]" for i in range(40))
    err = _refused(tmp_path, capsys, BASE + f"env: {{{env}}}\n", "1,099,511,627,776 cells",
                   "HARNESS_MAX_CELLS")
    assert "limit of 10,000" in err


def test_cell_limit_can_be_raised(tmp_path, capsys, monkeypatch):
    text = BASE.replace("seeds: [0]", "seeds: [0, 1, 2]")
    monkeypatch.setenv("HARNESS_MAX_CELLS", "2")
    _refused(tmp_path, capsys, text, "3 cells")
    monkeypatch.setenv("HARNESS_MAX_CELLS", "many")
    _refused(tmp_path, capsys, text, "HARNESS_MAX_CELLS must be an integer")


BOMB = ("a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
        "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
        "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
        "g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]\nh: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g, *g]\n")


@pytest.mark.parametrize("where", ["env", "params"])
def test_yaml_alias_bomb_is_refused_in_bounded_memory(tmp_path, where):
    anchors = textwrap.indent(BOMB, "  ")
    if where == "env":
        text = BASE + "anchors:\n" + anchors + "env: {d_max: *h}\n"
    else:
        text = "anchors:\n" + anchors + BASE.replace("- {name: random}", "- {name: random, params: {x: *h}}")
    (tmp_path / "s.yaml").write_text(text)
    t0 = time.perf_counter()
    res = _bounded(f"""
        import sys
        from harness.cli import main
        sys.exit(main(["run", {str(tmp_path / 's.yaml')!r}, "--out", {str(tmp_path / 'o')!r}]))
        """)
    assert res.returncode == 2, res.stderr[-2000:]
    assert "expands to more than 100,000 values" in res.stderr and "Traceback" not in res.stderr
    assert time.perf_counter() - t0 < 30


def test_deep_nesting_is_one_line_not_a_stack(tmp_path, capsys):
    deep = "[" * 20_000 + "]" * 20_000
    err = _refused(tmp_path, capsys, BASE + f"env: {{d_max: {deep}}}\n", "nested")
    assert len(err) < 300


@pytest.mark.parametrize("obstacles", [2_000_000, 10**9])
def test_impossible_obstacle_counts_are_refused_before_allocating(obstacles):
    res = _bounded(f"""
        import gymnasium, harness
        from harness.errors import ConfigError
        try:
            gymnasium.make("harness/VesselNav-v0", map="halifax", obstacles={obstacles}).reset(seed=0)
        except ConfigError as exc:
            print("REFUSED", exc)
        """)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "REFUSED obstacles must be at most 10,000" in res.stdout


@pytest.mark.parametrize("evaluate,needle", [
    ("{plans: 1.0e+12}", "valid integer"),
    ("{plans: 1000000000000}", "less than or equal to 1000000"),
    ("{plans: 900000}", "HARNESS_MAX_PLANS"),
])
def test_evaluation_budgets_are_bounded(tmp_path, capsys, evaluate, needle):
    text = BASE.replace("evaluate: {plans: 3}", f"evaluate: {evaluate}").replace(
        "seeds: [0]", "seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]")
    if "900000" in evaluate:
        text = text.replace("test_maps: [halifax]", "test_maps: [halifax, montreal]")
        os.environ["HARNESS_MAX_PLANS"] = "1000000"
    try:
        _refused(tmp_path, capsys, text, needle)
    finally:
        os.environ.pop("HARNESS_MAX_PLANS", None)


@pytest.mark.parametrize("scale", ["inf", "nan", "-1", "0", "1e9"])
def test_bad_scale_is_one_line(tmp_path, capsys, scale):
    _refused(tmp_path, capsys, BASE, "--scale", argv=("--scale", scale))


def test_ais_resampling_of_a_real_track_is_bounded(capsys, reference_data):
    track = reference_data / "ais" / "ais_ferry_simple.csv"
    assert main(["ais", "check", str(track), "--map", "halifax", "--time-step", "0.00001"]) == 2
    assert "track points (limit 20,000,000)" in capsys.readouterr().err


def test_ais_synthetic_work_is_bounded(capsys):
    for duration in ("inf", "nan", "1e12"):
        assert main(["ais", "synth", "--map", "halifax", "--duration", duration, "--out", "x.csv"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("harness: error: ") and "\n" not in err


# -- validation at load --------------------------------------------------------------------------
@pytest.mark.parametrize("edit,needles", [
    (("env: {}", "env: {d_max: 0}"), ("suite.yaml:9", "d_max must be > 0.0")),
    (("env: {}", "env: {velocity: -0.001}"), ("velocity must be > 0.0",)),
    (("env: {}", "env: {obstacles: -1}"), ("obstacles must be >= 0",)),
    (("env: {}", "env: {dmax: 0.02}"), ("no setting 'dmax'", "did you mean 'd_max'")),
    (("- {name: random}", "- {name: dqn, params: {lr: fast}}"), ("suite.yaml:4", "lr must be a number")),
    (("- {name: random}", "- {name: dqn, params: {batch_size: 0}}"), ("batch_size must be in",)),
    (("- {name: random}", "- {name: dqn, params: {lrate: 0.1}}"), ("no hyper-parameter 'lrate'",)),
    (("- {name: random}", "- {name: dqn, params: {preset: fancy}}"), ("no preset 'fancy'",)),
    (("test_maps: [halifax]", "test_maps: [halifax, {name: gshhs, params: {bbox: [170, 190, 0, 10]}}]"),
     ("suite.yaml:6", "gshhs")),
    (("test_maps: [halifax]",
      "test_maps: [halifax, {name: gshhs, params: {bbox: [-100.5, -100.4, 40.0, 40.1]}}]"),
     ("no water",)),
])
def test_settings_are_validated_before_anything_runs(tmp_path, capsys, edit, needles):
    text = (BASE + "env: {}\n").replace(*edit)
    _refused(tmp_path, capsys, text, *needles)


@pytest.mark.parametrize("edit,needles", [
    (("seeds: [0]", 'seeds: ["0", "1"]'), ("suite.yaml:2", "valid integer")),
    (("seeds: [0]", "seeds: [true]"), ("valid integer",)),
    (("seeds: [0]", "seeds: [0, 1, 0]"), ("listed twice",)),
    (("test_maps: [halifax]", "test_maps: [halifax, halifax]"), ("listed twice",)),
    (("train_maps: [halifax]", "train_maps: [halifax, halifax]"), ("listed twice",)),
    (("seeds: [0]", "seeds: [0]\naugmentations: [none, sar, none]"), ("listed twice",)),
    (("seeds: [0]", "seeds: [0]\nseeds: [1]"), ("key 'seeds' appears twice", "first on line 2")),
    (("name: hard", 'name: ".."'), ("name",)),
    (("name: hard", 'name: "../escape"'), ("name",)),
    (("name: hard", 'name: ".hidden"'), ("name",)),
])
def test_coercion_duplicates_and_unsafe_names_are_refused(tmp_path, capsys, edit, needles):
    _refused(tmp_path, capsys, BASE.replace(*edit), *needles)
    assert not (tmp_path.parent / "escape").exists()


def test_binary_and_non_utf8_suites(tmp_path, capsys):
    _refused(tmp_path, capsys, b"\xff\xfe\x00n\x00a\x00m\x00e", "not UTF-8")
    _refused(tmp_path, capsys, b"name: a\x00b\n", "NUL bytes")


# -- damaged or unusual results folders ----------------------------------------------------------
@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, Path]:
    tmp = tmp_path_factory.mktemp("finished")
    suite = tmp / "suite.yaml"
    suite.write_text(BASE.replace("seeds: [0]", "seeds: [0, 1]").replace("halifax", "toy-horizontal"))
    assert main(["run", str(suite), "--out", str(tmp / "out"), "--quiet", "--no-plots"]) == 0
    return suite, tmp / "out"


@pytest.mark.parametrize("damage", [b"[1,2]", b"null", b"\x00\xff\xfe binary", b'{"cell": 3}',
                                    b'{"status": "ok", "cell": "x", "config": [], "evaluation": 1}'])
def test_damaged_result_is_skipped_with_a_warning_and_rerun_by_resume(finished, tmp_path, capsys, damage):
    import shutil

    suite, src = finished
    out = tmp_path / "out"
    shutil.copytree(src, out)
    victim = sorted(out.glob("cells/*/result.json"))[0]
    victim.write_bytes(damage)
    assert main(["leaderboard", str(out)]) == 0
    captured = capsys.readouterr()
    assert f"harness: warning: {victim}" in captured.err and "Traceback" not in captured.err
    assert main(["run", str(suite), "--out", str(out), "--resume", "--quiet", "--no-plots"]) == 0
    assert "1 cell(s) run, 1 kept" in capsys.readouterr().out
    assert json.loads(victim.read_text())["status"] == "ok"


def test_damaged_suite_json_and_leftover_tmp_files(finished, tmp_path, capsys):
    import shutil

    suite, src = finished
    out = tmp_path / "out"
    shutil.copytree(src, out)
    (out / "suite.json").write_text("[1, 2]")
    stale = [out / "leaderboard.csv.tmp", next(out.glob("cells/*")) / "result.json.tmp"]
    for f in stale:
        f.write_text("half")
    assert main(["run", str(suite), "--out", str(out), "--resume", "--quiet", "--no-plots"]) == 0
    assert not any(f.exists() for f in stale)
    assert isinstance(json.loads((out / "suite.json").read_text()), dict)


def test_out_that_is_a_file_or_below_one(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(BASE.replace("halifax", "toy-horizontal"))
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out, needle in ((afile, "is a file"), (afile / "below", "is below the file")):
        assert main(["run", str(tmp_path / "s.yaml"), "--out", str(out), "--quiet"]) == 2
        err = capsys.readouterr().err.strip()
        assert needle in err and "\n" not in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores file permissions")
def test_read_only_results_folder(finished, tmp_path, capsys):
    import shutil

    suite, src = finished
    out = tmp_path / "ro"
    shutil.copytree(src, out)
    os.chmod(out, 0o555)
    try:
        assert main(["leaderboard", str(out)]) == 0  # reading needs no writing
        for argv in (["run", str(suite), "--out", str(out), "--resume"], ["plot", str(out)]):
            assert main(argv) == 2
            assert "Traceback" not in capsys.readouterr().err
    finally:
        os.chmod(out, 0o755)


def _marked(mark: str) -> list[int]:
    pids = []
    for env in Path("/proc").glob("[0-9]*/environ"):
        try:
            if mark.encode() in env.read_bytes():
                pids.append(int(env.parent.name))
        except OSError:
            continue
    return pids


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("when", ["starting", "training"])
def test_nothing_of_a_killed_run_outlives_it(tmp_path, when):
    suite = tmp_path / "s.yaml"
    suite.write_text(textwrap.dedent("""\
        name: kill
        seeds: [0, 1, 2, 3]
        agents:
          - {name: dqn, params: {net: small, batch_size: 8}}
        train_maps: [toy-horizontal]
        test_maps: [toy-horizontal]
        train: {batches: 5, plans: 400, test_plans: 5}
        evaluate: {plans: 10}
        """))
    mark = f"HARNESS_KILL_TEST_{uuid.uuid4().hex}"
    env = {**os.environ, mark: "1"}
    proc = subprocess.Popen([sys.executable, "-m", "harness.cli", "run", str(suite), "--out",
                             str(tmp_path / "out"), "--jobs", "2", "--quiet"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and len(_marked(mark)) < 3:  # parent + 2 workers (+ tracker)
        time.sleep(0.3)
    assert len(_marked(mark)) >= 3, "the workers did not start"
    if when == "training":  # the workers are inside cells
        while time.time() < deadline and len(list((tmp_path / "out").glob("cells/*"))) < 2:
            time.sleep(0.3)
        time.sleep(1.0)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 20
    while time.time() < deadline and _marked(mark):
        time.sleep(0.3)
    left = _marked(mark)
    names = []
    for pid in left:
        with contextlib.suppress(OSError):
            names.append(Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:200])
        os.kill(pid, signal.SIGKILL)
    assert not left, f"{len(left)} process(es) outlived the killed run: {names}"


# -- plugins -------------------------------------------------------------------------------------
class _Boom:
    @property
    def name(self):
        raise RuntimeError("no name for you")


class _NotMapping:
    name = "not-mapping"
    capabilities = ["discrete"]


class _Mixed:
    name = "mixed"
    capabilities = {"action_types": {"discrete"}, "tags": ["a", 1]}


class _NotJson:
    name = "not-json"
    capabilities = {"action_types": {"discrete"}, "thing": object()}


class _ExitPlugin:
    @staticmethod
    def register_agents():
        raise SystemExit(0)


def _bad_plugins():
    from harness.hookspecs import hookimpl

    class P:
        @staticmethod
        @hookimpl
        def register_agents():
            return [_Boom(), _NotMapping, _Mixed, _NotJson]

    class Q:
        @staticmethod
        @hookimpl
        def register_agents():
            raise SystemExit(0)

    return [P, Q]


def test_misbehaving_plugins_are_broken_and_the_rest_works(capsys):
    from harness.registry import Registry

    reg = Registry.discover(extra_plugins=_bad_plugins())
    errors = " | ".join(b.error for b in reg.broken)
    assert "`name` raised RuntimeError" in errors
    assert "capabilities must be a mapping" in errors
    assert "mixes types" in errors
    assert "must be a plain value" in errors
    assert "raised SystemExit" in errors
    assert "dqn" in reg.names("agent")
    json.dumps(reg.listing())  # every listing is JSON


def test_plugin_calling_sys_exit_at_import_is_broken(tmp_path):
    pkg = tmp_path / "site"
    (pkg / "exitplug").mkdir(parents=True)
    (pkg / "exitplug" / "__init__.py").write_text("import sys\nsys.exit(0)\n")
    dist = pkg / "exitplug-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: exitplug\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[harness]\nexitplug = exitplug\n")
    env = {**os.environ, "PYTHONPATH": f"{pkg}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    res = subprocess.run([sys.executable, "-m", "harness.cli", "list", "--json"], capture_output=True,
                         text=True, env=env, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = json.loads(res.stdout)
    broken = [r for r in rows if r["status"] == "broken"]
    assert any("exitplug" in r["entry_point"] and "SystemExit" in r["description"] for r in broken)
    assert any(r["name"] == "dqn" for r in rows)


# -- AIS format detection ------------------------------------------------------------------------
def test_nmea_detection_survives_one_junk_line(tmp_path):
    pytest.importorskip("pyais")
    from harness.ais.readers import read_ais

    sentences = ["!AIVDM,1,1,,A,15M67FC000G?ufbE`FepT@3n00Sa,0*5C",
                 "!AIVDM,1,1,,B,15NG6V0P01G?cFhE`R2IU?wn28R>,0*05"]
    path = tmp_path / "log.txt"
    path.write_text("my capture, 2026\n" + "\n".join(f"{s}" for s in sentences * 5) + "\n")
    try:
        data = read_ais(path)
    except ConfigError as exc:  # these sentences carry no time: a NMEA error, not a CSV one
        assert "csv" not in str(exc).lower(), exc
    else:
        assert data.report.format == "nmea"
