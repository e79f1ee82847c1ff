"""`harness compare` / `harness claims` and the rliable statistics in summary.csv, on results
folders built from known per-seed scores."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.runner.compare import compare, evaluate_claims, load_claims
from harness.runner.leaderboard import build_leaderboard, build_summary, write_tables


def _result(label: str, seed: int, successes: dict[str, int], aug: str = "none",
            plans: int = 100, collisions: int = 0) -> dict:
    return {
        "cell": f"{label}-{aug}-{seed}", "dirname": f"{label}__{aug}__halifax__s{seed}__x", "status": "ok",
        "config": {"suite": "cmp", "agent": {"name": "dqn", "display": label},
                   "augmentation": {"name": aug}, "planners": {"planner": "floyd", "simplifier": "rdp"},
                   "train_map": {"name": "halifax"}, "env_kind": "nav",
                   "env": {"d_max": 0.02, "obstacles": 30}, "seed": seed},
        "evaluation": {m: {"plans": plans, "successes": s,
                           "outcomes": {"arrive_destination": s, "hit_land": min(collisions, plans - s),
                                        "timeout": plans - s - min(collisions, plans - s)}}
                       for m, s in successes.items()},
        "train_steps": 10, "wall_s": 1.0,
    }


def _folder(tmp_path: Path, results: list[dict]) -> Path:
    out = tmp_path / "res"
    for r in results:
        d = out / "cells" / r["dirname"]
        d.mkdir(parents=True)
        (d / "result.json").write_text(json.dumps(r))
    return out


@pytest.fixture
def two_agents(tmp_path: Path) -> Path:
    rng = np.random.default_rng(0)
    results = []
    for seed in range(6):
        results.append(_result("weak", seed, {"halifax": int(rng.integers(10, 30)),
                                              "montreal": int(rng.integers(10, 30))}, collisions=50))
        results.append(_result("strong", seed, {"halifax": int(rng.integers(70, 90)),
                                                "montreal": int(rng.integers(70, 90))}, collisions=5))
        same = {"halifax": 40 + seed, "montreal": 50 + seed}
        results.append(_result("copy1", seed, same))
        results.append(_result("copy2", seed, same))
    results.append(_result("strong", 0, {"halifax": 60, "montreal": 60}, aug="sar"))
    return _folder(tmp_path, results)


def test_clearly_better_agent_and_two_copies(two_agents: Path) -> None:
    c = compare(two_agents, "weak", "label=strong,augmentation=none")
    assert c.p_b_better[0] == pytest.approx(1.0) and c.p_b_better[1] > 0.5
    assert c.verdict == "B is better than A" and not c.few_seeds
    assert c.iqm_diff[1] > 0 and c.maps == ["halifax", "montreal"]
    same = compare(two_agents, "copy1", "copy2")
    assert same.p_b_better[0] == pytest.approx(0.5) and same.verdict == "not distinguishable"
    assert same.iqm_diff[0] == pytest.approx(0.0)
    # lower is better for collisions: strong collides less, so it is better there too
    col = compare(two_agents, "weak", "label=strong,augmentation=none", metric="collision")
    assert col.verdict == "B is better than A" and col.iqm_b[0] < col.iqm_a[0]
    one_map = compare(two_agents, "strong,augmentation=none", "weak", maps=["montreal"])
    assert one_map.maps == ["montreal"] and one_map.verdict == "A is better than B"


def test_compare_cli_text_json_and_bad_input(two_agents: Path, capsys) -> None:
    assert main(["compare", str(two_agents), "weak", "label=strong,augmentation=none"]) == 0
    out = capsys.readouterr().out
    assert "P(B > A) = 1.00" in out and "verdict: B is better than A" in out
    assert main(["compare", str(two_agents), "copy1", "copy2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "not distinguishable" and len(data["a"]["seeds"]) == 6
    bad = [
        (["nobody", "copy2"], "matches no finished cell"),
        (["strong", "copy2"], "differ in augmentation"),  # strong has none and sar rows
        (["copy1", "copy2", "--metric", "speed"], "unknown metric"),
        (["copy1", "copy2", "--map", "boston"], "not a test map"),
        (["colour=red", "copy2"], "unknown key"),
        (["label=strong,augmentation=sar", "copy1"], "has 1 seed(s)"),
    ]
    for argv, message in bad:
        assert main(["compare", str(two_agents), *argv]) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and message in err, (argv, err)
    assert main(["compare", str(two_agents.parent), "a", "b"]) == 2
    assert "not a results folder" in capsys.readouterr().err
    # with --min-seeds 1 a one-seed side is compared, and flagged provisional
    assert main(["compare", str(two_agents), "label=strong,augmentation=sar", "copy1",
                 "--min-seeds", "1"]) == 0
    assert "provisional" in capsys.readouterr().out


def test_summary_has_iqm_ci_median_and_flags_few_seeds(two_agents: Path) -> None:
    _, summary = write_tables(two_agents)
    on_disk = pd.read_csv(two_agents / "summary.csv")
    for col in ("seeds", "few_seeds", "ratd_mean", "ratd_median", "ratd_iqm", "ratd_iqm_low",
                "ratd_iqm_high", "collision_iqm", "timeout_iqm", "spl_iqm"):
        assert col in on_disk.columns, col
    strong = summary[(summary.label == "strong") & (summary.augmentation == "none")
                     & (summary.test_map == "halifax")].iloc[0]
    board = build_leaderboard(two_agents)
    vals = board[(board.label == "strong") & (board.augmentation == "none")
                 & (board.test_map == "halifax")]["ratd"].to_numpy()
    from scipy.stats import trim_mean

    assert strong.ratd_iqm == pytest.approx(trim_mean(vals, 0.25))
    assert strong.ratd_iqm_low <= strong.ratd_iqm <= strong.ratd_iqm_high
    assert strong.ratd_median == pytest.approx(np.median(vals)) and not strong.few_seeds
    assert strong.collision_iqm == pytest.approx(5.0)
    sar = summary[summary.augmentation == "sar"].iloc[0]
    assert sar.few_seeds and sar.seeds == 1
    assert build_summary(board).equals(build_summary(board))  # fixed bootstrap seed


def test_claims_file_agree_disagree_undecided(two_agents: Path, tmp_path: Path, capsys) -> None:
    claims = tmp_path / "c.claims.yaml"
    claims.write_text(
        "claims:\n"
        "  - {id: up, text: strong beats weak, a: {label: weak}, b: {label: strong, augmentation: none}}\n"
        "  - {id: down, text: weak beats strong, a: {label: strong, augmentation: none}, b: weak,"
        " map: halifax}\n"
        "  - {id: tie, text: copies differ, a: copy1, b: copy2}\n"
        "  - {id: missing, text: ghosts, a: ghost, b: copy2}\n")
    results = evaluate_claims(two_agents, load_claims(claims))
    assert [r.status for r in results] == ["agree", "disagree", "undecided", "not evaluated"]
    tie = results[2].comparison  # undecided: the interval bounds the effect, more seeds may decide
    assert tie.bound == max(abs(tie.iqm_diff[1]), abs(tie.iqm_diff[2])) and results[0].comparison.bound is None
    assert results[2].note == f"B - A within ±{tie.bound:.1f}; 6 seeds < 20: more may decide"
    assert main(["claims", str(two_agents), "--claims", str(claims)]) == 0
    assert capsys.readouterr().out.startswith("verdict: the 95 % stratified-bootstrap interval")
    assert main(["claims", str(two_agents), "--claims", str(claims), "--markdown"]) == 0
    md = capsys.readouterr().out
    assert md.startswith("| claim |") and md.count("\n") == 6 and "| agree |" in md
    assert main(["claims", str(two_agents), "--claims", str(claims), "--min-seeds", "7"]) == 0
    assert "undecided (6 seeds < 7)" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text("claims:\n  - {id: x, text: y, a: A1, b: A2, colour: red}\n")
    assert main(["claims", str(two_agents), "--claims", str(bad)]) == 2
    assert "unknown key 'colour'" in capsys.readouterr().err
    assert main(["claims", str(two_agents)]) == 2  # suite "cmp" ships no claims file
    assert "no claims file" in capsys.readouterr().err


SUITES = Path(__file__).resolve().parents[2] / "suites"
CLAIMS = sorted(SUITES.glob("*.claims.yaml"))


@pytest.mark.parametrize("path", CLAIMS, ids=[p.name for p in CLAIMS])
def test_shipped_claims_files_load_and_name_their_suite(path: Path) -> None:
    claims = load_claims(path)
    assert claims and len({c.id for c in claims}) == len(claims)
    assert (SUITES / path.name.replace(".claims.yaml", ".yaml")).is_file()
