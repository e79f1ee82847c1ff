"""``harness reference install`` (harness.runner.install): a finished run becomes a reference
folder; an unfinished one is refused."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from harness.cli import main
from harness.runner.engine import run_suite
from harness.runner.reference import REFERENCE_MARKER


def install(*argv: str) -> int:
    return main(["reference", "install", *argv])


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory, tiny_classical_suite) -> Path:
    tmp = tmp_path_factory.mktemp("install")
    (tmp / "suite.yaml").write_text(tiny_classical_suite)
    run = tmp / "run" / "install-test"
    run_suite(tmp / "suite.yaml", out_dir=run, jobs=1, progress=False)
    return run


def _copy(run: Path, dest: Path) -> Path:
    import shutil

    shutil.copytree(run, dest)
    return dest


def test_an_unfinished_run_is_refused_in_one_line_and_nothing_is_written(finished_run, tmp_path, capsys):
    run = _copy(finished_run, tmp_path / "unfinished" / "install-test")
    victim = next((run / "cells").glob("greedy*"))
    (victim / "result.json").unlink()
    root = tmp_path / "reference"
    assert install(str(run), "--root", str(root)) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "1 of 4 cells are not finished" in err and "--resume" in err, err
    assert not root.exists() and run.is_dir()


def test_a_finished_run_is_installed_read_only_and_replaces_the_old_folder(finished_run, tmp_path):
    root = tmp_path / "reference"
    old = root / "install-test"
    (old / "cells" / "stale-cell").mkdir(parents=True)
    (old / "README.md").write_text("about this run\n")
    run = _copy(finished_run, tmp_path / "unfinished" / "install-test")
    (run / "cells" / "not-in-the-suite").mkdir()  # e.g. a cell from an older suite: not copied
    assert install(str(run), "--root", str(root)) == 0
    assert not run.exists()  # no --keep
    assert (old / REFERENCE_MARKER).is_file() and (old / "README.md").read_text() == "about this run\n"
    cells = {p.name for p in (old / "cells").iterdir()}
    assert cells == {p.name for p in (finished_run / "cells").iterdir()} and len(cells) == 4
    assert all(sorted(p.name for p in (old / "cells" / c).iterdir()) == ["result.json"] for c in cells)
    assert pd.read_csv(old / "leaderboard.csv").equals(pd.read_csv(finished_run / "leaderboard.csv"))
    assert (old / "figures").is_dir() and any((old / "figures").glob("*.png"))
    assert json.loads((old / "suite.json").read_text()) == json.loads((finished_run / "suite.json").read_text())
    assert not list(root.glob(".*install-test*"))  # no staging folder left behind
    assert main(["leaderboard", str(old), "--write"]) == 2  # the marker makes it read-only


def test_a_run_in_progress_is_refused(finished_run, tmp_path, capsys):
    from harness.runner.folder import FolderLock

    run = _copy(finished_run, tmp_path / "busy" / "install-test")
    with FolderLock(run):
        assert install(str(run), "--root", str(tmp_path / "reference")) == 2
    assert "another `harness run` is using" in capsys.readouterr().err
    assert not (tmp_path / "reference" / "install-test").exists()


def test_keep_and_name_install_a_copy_and_leave_the_run(finished_run, tmp_path, capsys):
    run = _copy(finished_run, tmp_path / "runs" / "install-test")
    root = tmp_path / "reference"
    assert install(str(run), "--root", str(root), "--name", "other", "--keep") == 0
    assert run.is_dir() and (root / "other" / REFERENCE_MARKER).is_file()
    assert "installed 4 cells into" in capsys.readouterr().out
    # installing the reference folder onto itself is one line, exit 2
    assert install(str(root / "other"), "--root", str(root), "--name", "other") == 2
    assert "already the reference folder" in capsys.readouterr().err
