"""``harness run`` says how far it is and how long it has left, off a terminal too."""

from __future__ import annotations

import re
import textwrap

from harness.runner.engine import duration, run_suite


def test_duration_reads_as_a_person_would_write_it():
    assert [duration(s) for s in (0.4, 42, 185, 7260)] == ["0s", "42s", "3m05s", "2h01m"]


def test_every_finished_cell_is_a_log_line_with_elapsed_time_and_eta(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        name: progress-test
        seeds: [0, 1]
        agents: [{name: random}]
        augmentations: [none]
        train_maps: [toy-horizontal]
        test_maps: [toy-horizontal]
        evaluate: {plans: 3}
        """))
    assert run_suite(tmp_path / "s.yaml", out_dir=tmp_path / "out", jobs=1).ok
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("[")]
    assert len(lines) == 2
    assert all(re.fullmatch(r"\[\d/2\] \S+ ok \(\d+s elapsed, ETA \d+s\)", ln) for ln in lines), lines
    assert lines[-1].endswith("ETA 0s)")
