"""The Parquet layout of a results folder (harness.runner.records): written cell by cell and
packed, read by every reader, migrated from the JSON layout, robust to kill -9 and damage."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest
from _results_support import to_json_layout

from harness.errors import HarnessError
from harness.results import load_plans
from harness.runner.engine import run_suite
from harness.runner.folder import FolderLock
from harness.runner.leaderboard import table_texts
from harness.runner.migrate import migrate
from harness.runner.records import RECORDS_NAME

SUITE = textwrap.dedent("""\
    name: records-test
    seeds: [0, 1]
    agents:
      - {name: random}
      - {name: greedy}
    augmentations: [none]
    train_maps: [halifax]
    test_maps: [halifax, montreal]
    env: {d_max: 0.02}
    evaluate: {plans: 6}
    """)


def _tables(folder: Path) -> dict[str, str]:
    """The folder's tables without the wall-clock column (the only one a rerun changes)."""
    texts, board, _ = table_texts(folder)
    return {"leaderboard": board.drop(columns=["wall_s"]).to_csv(index=False),
            "summary": texts["summary.csv"]}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("records")
    (tmp / "suite.yaml").write_text(SUITE)
    assert run_suite(tmp / "suite.yaml", out_dir=tmp / "out", jobs=1, progress=False).ok
    return tmp / "out"


def test_a_run_packs_every_cells_records_into_one_file(run_dir: Path) -> None:
    assert (run_dir / RECORDS_NAME).is_file() and not list(run_dir.glob(f"cells/*/{RECORDS_NAME}"))
    df = load_plans(run_dir)
    assert len(df) == 4 * 2 * 6  # cells x test maps x plans
    assert set(df.label) == {"random", "greedy"} and set(df.seed) == {0, 1}
    board = pd.read_csv(run_dir / "leaderboard.csv")
    by_plan = df.groupby(["label", "seed", "test_map"]).success.mean().mul(100)
    for row in board.itertuples():
        assert by_plan[row.label, row.seed, row.test_map] == pytest.approx(row.ratd, abs=0.01)  # %.4g in the CSV


def test_the_json_layout_reads_the_same_and_migrates_to_the_same_tables(run_dir: Path, tmp_path: Path) -> None:
    old = tmp_path / "old"
    shutil.copytree(run_dir, old)
    to_json_layout(old)
    assert _tables(old) == _tables(run_dir)  # every reader reads the JSON layout too
    before = sum(p.stat().st_size for p in old.rglob("*") if p.is_file())
    s = migrate(old)
    assert s.cells == 4 and s.rows == 48 and s.bytes_after < before
    assert _tables(old) == _tables(run_dir)
    pd.testing.assert_frame_equal(load_plans(old).sort_values(["cell", "test_map", "plan"]).reset_index(drop=True),
                                  load_plans(run_dir).sort_values(["cell", "test_map", "plan"]).reset_index(drop=True))
    stamp = {p: p.stat().st_mtime_ns for p in old.rglob("*") if p.is_file() and p.name != ".harness.lock"}
    again = migrate(old)  # idempotent: nothing rewritten
    assert again.cells == 0 and {p: p.stat().st_mtime_ns for p in old.rglob("*")
                                 if p.is_file() and p.name != ".harness.lock"} == stamp


def test_migrate_refuses_a_folder_being_written_and_a_reference_folder(run_dir: Path, tmp_path: Path) -> None:
    folder = tmp_path / "f"
    shutil.copytree(run_dir, folder)
    with FolderLock(folder), pytest.raises(HarnessError, match="another `harness run` is using"):
        migrate(folder)
    (folder / ".reference").write_text("")
    with pytest.raises(HarnessError, match="--allow-reference"):
        migrate(folder)
    r = subprocess.run([sys.executable, "-m", "harness.cli", "results", "migrate", str(tmp_path / "nope")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "not a results folder" in r.stderr


@pytest.mark.parametrize("damage", ["truncated", "not parquet", "column dropped"])
def test_a_damaged_records_file_is_named_and_rerun_by_resume(run_dir: Path, tmp_path: Path, damage: str) -> None:
    import pyarrow.parquet as pq

    folder = tmp_path / "out"
    shutil.copytree(run_dir, folder)
    path = folder / RECORDS_NAME
    if damage == "truncated":
        path.write_bytes(path.read_bytes()[:200])
    elif damage == "not parquet":
        path.write_text("{}")
    else:
        pq.write_table(pq.read_table(path).drop_columns(["success"]), path)
    r = subprocess.run([sys.executable, "-m", "harness.cli", "leaderboard", str(folder)],
                       capture_output=True, text=True)
    lines = [ln for ln in r.stderr.splitlines() if RECORDS_NAME in ln]
    assert lines and f"records file {path} is damaged" in lines[0] and "--resume" in lines[0]
    summary = run_suite(folder / "suite.yaml", out_dir=folder, resume=True, jobs=1, progress=False)
    assert len(summary.ran) == 4 and not summary.skipped
    assert _tables(folder) == _tables(run_dir)


def _harness_run(suite: Path, out: Path, *extra: str) -> subprocess.Popen:
    env = {**os.environ, "HARNESS_THREADS": "1"}
    return subprocess.Popen([sys.executable, "-m", "harness.cli", "run", str(suite), "--out", str(out),
                             "--jobs", "1", "--no-plots", *extra], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


@pytest.mark.slow
def test_kill_9_mid_run_then_resume_gives_the_uninterrupted_tables(run_dir: Path, tmp_path: Path) -> None:
    suite = run_dir / "suite.yaml"
    out = tmp_path / "killed"
    proc = _harness_run(suite, out)
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob(f"cells/*/{RECORDS_NAME}")):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its workers, between two cells' writes
    proc.wait()
    staged = list(out.glob(f"cells/*/{RECORDS_NAME}"))
    assert staged and not (out / RECORDS_NAME).exists()
    # a write the kill cut short: half a records file beside a cell, half a folder file
    (staged[0].parent / f"{RECORDS_NAME}.tmp").write_bytes(staged[0].read_bytes()[:100])
    (out / f"{RECORDS_NAME}.tmp").write_bytes(b"PAR1")
    assert len(load_plans(out)) == 12 * len(list(out.glob("cells/*/result.json")))  # read as staged
    proc = _harness_run(suite, out, "--resume")
    assert proc.wait(timeout=300) == 0
    assert not list(out.rglob("*.tmp")) and not list(out.glob(f"cells/*/{RECORDS_NAME}"))
    assert _tables(out) == _tables(run_dir)


def test_the_reference_docs_list_every_column_with_its_type():
    from harness.results import PLAN_COLUMNS

    page = (Path(__file__).resolve().parents[2] / "docs" / "reference" / "results.md").read_text()
    rows = {ln.split("|")[1].strip(" `"): ln.split("|")[2].strip()
            for ln in page.splitlines() if ln.startswith("| `")}
    assert rows == {name: spec[0] for name, spec in PLAN_COLUMNS.items()}


def test_a_version_1_file_with_float64_positions_reads_as_version_2(tmp_path: Path) -> None:
    """Schema 2 stores positions in float32; a file of schema 1 (float64) still reads, cast."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from harness.runner.records import read_records

    cols = {"cell": ["c"], "test_map": ["halifax"], "plan": [0], "outcome": ["timeout"],
            "success": [False], "end_x": [-63.512345678], "end_y": [44.612345678]}
    types = {"plan": pa.int32(), "success": pa.bool_(), "end_x": pa.float64(), "end_y": pa.float64()}
    schema = pa.schema([(k, types.get(k, pa.string())) for k in cols], metadata={"harness.records": "1"})
    pq.write_table(pa.table(cols, schema=schema), tmp_path / RECORDS_NAME)
    t = read_records(tmp_path / RECORDS_NAME)
    assert t.schema.field("end_x").type == pa.float32()
    assert abs(t.column("end_x")[0].as_py() - (-63.512345678)) < 1e-5  # ~0.3 m
