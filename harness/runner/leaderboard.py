"""Leaderboards rebuilt from the cells' ``result.json`` files (so they can always be regenerated)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.cache import atomic_write_text
from harness.runner.stats import (
    aggregate_iqm,
    bootstrap_mean_ci,
    stratified_bootstrap_ci,
    wilson_interval,
)

LEADERBOARD_COLUMNS = [
    "suite", "agent", "label", "augmentation", "planner", "simplifier", "train_map", "test_map",
    "env_kind", "d_max", "velocity", "obstacles", "env", "ego", "traffic", "dynamics", "seed",
    "plans", "ratd",
    "ratd_low", "ratd_high", "hit_land", "hit_obstacle", "hit_vessel", "vanish", "timeout",
    "collision", "spl", "near_miss", "min_distance_m", "compliance", "train_steps", "wall_s",
    "cell",
]
def pct(count: float, n: float) -> float:
    """``count`` of ``n`` in %: every rate of every table is in % (0 - 100)."""
    return 100.0 * count / n if n else float("nan")


#: metrics summarised over seeds (all in %): RATD, collisions (land, obstacle, vessel),
#: timeouts, SPL (success weighted by planned / sailed length), near misses (moving traffic)
METRICS = {"ratd": "ratd", "collision": "collision", "timeout": "timeout", "spl": "spl",
           "near_miss": "near_miss"}
#: fewer seeds than this is flagged in summaries (one seed is never a result)
MIN_SEEDS = 5
GROUP_COLUMNS = ["suite", "agent", "label", "augmentation", "planner", "simplifier", "train_map",
                 "test_map", "env_kind", "d_max", "velocity", "obstacles", "env", "ego", "traffic",
                 "dynamics"]


def env_mode(env: dict[str, Any]) -> dict[str, Any]:
    """``env`` "single" (VesselNav / GridWorld) or "multi" (MultiVesselNav, with its number
    of ego vessels and kind of traffic). A single vessel's moving traffic is named with its
    density, e.g. ``synthetic:50``, ``/colreg`` when it keeps the rules of the road and
    ``/f2`` when the view stacks 2 frames (none of them: None)."""
    if env.get("kind") != "multi":
        kind = env.get("traffic") or ("ais" if env.get("traffic_ais") else "none")
        frames = int(env.get("frames") or 1)
        seen = f"/f{frames}" if frames > 1 else ""  # stacked frames: another observation
        if kind == "none":
            return {"env": "single", "ego": None, "traffic": f"none{seen}" if seen else None}
        n = env.get("traffic_vessels")
        count = n if n is not None else (20 if kind == "synthetic" else "all")
        reacts = env.get("traffic_behaviour") or "replay"
        how = "" if reacts == "replay" else f"/{reacts}"  # e.g. synthetic:50/colreg/f2
        return {"env": "single", "ego": None, "traffic": f"{kind}:{count}{how}{seen}"}
    traffic = env.get("traffic") or ("ais" if env.get("ais") else "synthetic")
    return {"env": "multi", "ego": env.get("ego", 4), "traffic": traffic}


def _dynamics(env: dict[str, Any], env_kind: str) -> str | None:
    """The vessel model of a real-map cell: ``kinematic`` (the default), ``nomoto``,
    ``nomoto:large`` (with the ``vessel`` of its parameters), ...; ``None`` on the grid."""
    if env_kind == "grid":
        return None
    dyn = str(env.get("dynamics") or "kinematic")
    vessel = (env.get("dynamics_params") or {}).get("vessel")
    return f"{dyn}:{vessel}" if vessel else dyn


def read_results(out_dir: str | Path, problems: list[str] | None = None) -> list[dict[str, Any]]:
    """Every readable ``cells/*/result.json`` that fits the schema (:mod:`harness.runner
    .results`) and whose per-plan records are readable (:mod:`harness.runner.records`); each
    evaluation with records gets its ``spl`` (mean over the recorded plans, computed here).
    A damaged result or records file is left out, named in ``problems`` when given, else in a
    one-line warning on stderr (:func:`harness.errors.warn`); ``--resume`` reruns its cells."""
    from harness.errors import warn
    from harness.runner.records import RecordsIndex
    from harness.runner.results import read_result

    def report(line: str) -> None:
        if problems is not None:
            problems.append(line)
        else:
            warn(line)

    results = []
    for path in sorted(Path(out_dir).glob("cells/*/result.json")):
        res, problem = read_result(path)
        if res is None:
            report(f"{path}: not a result of `harness run` (damaged: {_brief(problem)}); left "
                   "out, `harness run --resume` reruns the cell")
            continue
        results.append(res)
    if any(ev.get("recorded") for r in results if r.get("status") == "ok"
           for ev in r["evaluation"].values()):
        records = RecordsIndex(out_dir)
        for line in records.problems:
            report(line)
        missing = [r for r in results if r.get("status") == "ok" and not records.has(r)]
        if missing:
            report(f"{len(missing)} finished cell(s) have no per-plan records (e.g. "
                   f"{missing[0].get('dirname') or missing[0]['cell']}); left out, `harness run "
                   "--resume` reruns them")
            results = [r for r in results if not any(r is m for m in missing)]
        _add_spl(results, records)
    return results


def _add_spl(results: list[dict[str, Any]], records: Any) -> None:
    """Each recorded evaluation's mean SPL over its records, as :func:`_spl` computes it (one
    ``np.mean`` per evaluation, in plan order), from the records' columns."""
    import pyarrow.compute as pc

    table = records.table()
    if not table.num_rows or "planned" not in table.column_names:
        return
    t = table.select(["cell", "test_map", "plan", "success", "planned", "sailed"]).sort_by(
        [("cell", "ascending"), ("test_map", "ascending"), ("plan", "ascending")])
    cell = pc.dictionary_encode(t["cell"]).combine_chunks()
    tmap = pc.dictionary_encode(t["test_map"]).combine_chunks()
    ci, mi = cell.indices.to_numpy(), tmap.indices.to_numpy()
    planned = t["planned"].to_numpy().astype(float)  # null -> nan
    sailed = t["sailed"].to_numpy().astype(float)
    success = t["success"].to_numpy().astype(bool)
    longest = np.maximum(planned, sailed)
    with np.errstate(divide="ignore", invalid="ignore"):
        vals = np.where(~success, 0.0, np.where(longest > 0, planned / longest, 1.0))
    starts = np.flatnonzero(np.r_[True, (ci[1:] != ci[:-1]) | (mi[1:] != mi[:-1])])
    ends = np.r_[starts[1:], len(ci)]
    names, maps = cell.dictionary.to_pylist(), tmap.dictionary.to_pylist()
    spl = {}
    for a, b in zip(starts, ends):
        bad = np.isnan(planned[a:b]).any() or np.isnan(sailed[a:b]).any()
        spl[names[ci[a]], maps[mi[a]]] = float("nan") if bad else float(np.mean(vals[a:b]))
    for res in results:
        for tm, ev in res.get("evaluation", {}).items():
            if ev.get("recorded") and (res["cell"], tm) in spl:
                ev["spl"] = spl[res["cell"], tm]


def _brief(text: str | None, limit: int = 160) -> str:
    """One line of at most ``limit`` characters."""
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[:limit - 3] + "..."


def folder_suite(out_dir: str | Path) -> str | None:
    """The name of the suite a results folder was run with (its ``suite.json``), or ``None``.

    A cell's key leaves the suite name out, so a folder may hold cells first run under another
    suite (kept by ``--resume`` or copied in); its tables name the folder's suite for all."""
    import yaml

    from harness.runner.results import read_suite_record

    try:
        text = read_suite_record(out_dir)
        name = yaml.safe_load(text).get("name") if text is not None else None
    except (ValueError, TypeError, AttributeError, yaml.YAMLError, RecursionError):
        return None
    return str(name) if name else None


def leaderboard_rows(results: list[dict[str, Any]], suite: str | None = None) -> list[dict[str, Any]]:
    """One row per finished cell and test map; ``suite`` (the folder's) names every row's suite."""
    rows = []
    for res in results:
        if res.get("status") != "ok":
            continue
        cfg = res["config"]
        env = cfg.get("env", {}) if cfg.get("env_kind", "nav") != "grid" else {}  # real-map settings only
        for test_map, ev in res["evaluation"].items():
            n = int(ev["plans"])
            succ = int(ev["successes"])
            low, high = wilson_interval(succ, n)
            counts = ev.get("outcomes", {})
            rows.append({
                "suite": suite or cfg["suite"], "agent": cfg["agent"]["name"], "label": cfg["agent"]["display"],
                "augmentation": cfg["augmentation"]["name"], "planner": cfg["planners"]["planner"],
                "simplifier": cfg["planners"]["simplifier"],
                "train_map": cfg["train_map"].get("label") or cfg["train_map"]["name"],
                "test_map": test_map, "env_kind": cfg.get("env_kind", "nav"),
                "d_max": env.get("d_max"), "velocity": env.get("velocity"),
                "obstacles": env.get("obstacles"), **env_mode(env),
                "dynamics": _dynamics(env, cfg.get("env_kind", "nav")),
                "seed": cfg["seed"], "plans": n,
                "ratd": pct(succ, n), "ratd_low": low, "ratd_high": high,
                "hit_land": pct(counts.get("hit_land", 0), n),
                "hit_obstacle": pct(counts.get("hit_obstacle", 0), n),
                "hit_vessel": pct(counts.get("hit_vessel", 0), n),
                "vanish": pct(counts.get("vanish_target", 0), n), "timeout": pct(counts.get("timeout", 0), n),
                "collision": pct(sum(counts.get(k, 0) for k in ("hit_land", "hit_obstacle", "hit_vessel")), n),
                "spl": 100.0 * (ev["spl"] if "spl" in ev else _spl(ev.get("plan_records"))),
                **_risk(ev.get("risk")),
                "train_steps": res.get("train_steps", 0), "wall_s": round(res.get("wall_s", 0.0), 2),
                "cell": res["cell"],
            })
            if cfg["agent"].get("train_env"):  # trained on other settings than it is tested on
                rows[-1]["train_env"] = train_env_text(cfg["agent"]["train_env"])
            if "scenarios" in ev:  # a scenario set fixes the plans, obstacles and traffic
                frames = int(env.get("frames") or 1)
                reacts = env.get("traffic_behaviour") or "replay"
                rows[-1].update(d_max=None, obstacles=0,
                                traffic="scenarios" + ("" if reacts == "replay" else f"/{reacts}")
                                + (f"/f{frames}" if frames > 1 else ""))
    return rows


def train_env_text(settings: dict[str, Any]) -> str:
    """An agent's ``train_env`` as a table shows it, e.g. ``traffic_vessels=400``."""
    return ",".join(f"{k}={v}" for k, v in sorted(settings.items()))


def _risk(risk: dict[str, Any] | None) -> dict[str, Any]:
    """Near-miss share of plans, median closest distance (m) and give-way compliance share
    of a moving-traffic evaluation (NaN without traffic or give-way encounters), and where
    the evaluation scored the rules, the share of encounters that kept each rule
    (``rule_8`` ... ``rule_17``, NaN where a rule never applied)."""
    nan = float("nan")
    if not risk or not risk.get("plans"):
        return {"near_miss": nan, "min_distance_m": nan, "compliance": nan}
    dist = risk.get("min_distance_m_median")
    gw = int(risk.get("give_way", 0))
    out = {"near_miss": pct(risk["near_miss"], risk["plans"]),
           "min_distance_m": nan if dist is None else float(dist),
           "compliance": pct(risk.get("compliant", 0), gw) if gw else nan}
    for rule, tally in (risk.get("rules") or {}).items():
        out[f"rule_{rule}"] = pct(tally["kept"], tally["applicable"])
    return out


#: the per-rule columns (harness.colregs.SCORED_RULES), in leaderboard.csv and summary.csv
#: only where some cell scored the rules (traffic evaluated since rule table version 1)
RULE_COLUMNS = [f"rule_{r}" for r in (8, 13, 14, 15, 16, 17)]


def _spl(records: dict[str, Any] | None) -> float:
    """Mean SPL over the recorded plans (``nan`` without records or lengths)."""
    if not records or not records.get("planned"):
        return float("nan")
    vals = []
    for ok, planned, sailed in zip(records["success"], records["planned"], records["sailed"]):
        if planned is None or sailed is None:
            return float("nan")
        longest = max(planned, sailed)
        vals.append(0.0 if not ok else (planned / longest if longest > 0 else 1.0))
    return float(np.mean(vals)) if vals else float("nan")


def build_leaderboard(out_dir: str | Path, problems: list[str] | None = None) -> pd.DataFrame:
    return board_from_results(read_results(out_dir, problems), folder_suite(out_dir))


def board_from_results(results: list[dict[str, Any]], suite: str | None = None) -> pd.DataFrame:
    """The leaderboard of already-read results, sorted by RATD."""
    rows = leaderboard_rows(results, suite)
    scored = any(c in r for r in rows for c in RULE_COLUMNS)
    cols = LEADERBOARD_COLUMNS[:-3] + (RULE_COLUMNS if scored else []) + LEADERBOARD_COLUMNS[-3:]
    if any("train_env" in r for r in rows):  # only where an agent trained on its own settings
        cols.insert(cols.index("dynamics") + 1, "train_env")
    df = pd.DataFrame(rows, columns=cols)
    if not df.empty:
        df = df.sort_values(["ratd", "label", "test_map", "seed"], ascending=[False, True, True, True],
                            kind="mergesort").reset_index(drop=True)
    return df


SUMMARY_METRIC_COLUMNS = [f"{m}_{s}" for m in ("collision", "timeout", "spl", "near_miss")
                          for s in ("iqm", "iqm_low", "iqm_high")]


def build_summary(board: pd.DataFrame, reps: int = 2000) -> pd.DataFrame:
    """Per agent x augmentation x planner x test map (x setting), over seeds: the number of
    seeds (``few_seeds`` below :data:`MIN_SEEDS`), mean RATD with a bootstrap 95 % CI, median,
    IQM with rliable's stratified-bootstrap 95 % CI, the same IQM/CI for collision and timeout
    rates, SPL and (moving traffic) the near-miss rate (all in %), and the generalisation gap
    (test-map minus train-map mean RATD) with a 95 % bootstrap CI paired by seed
    (``gap_seeds``: the seeds with both)."""
    rules = [c for c in RULE_COLUMNS if c in board.columns]
    keys = GROUP_COLUMNS + (["train_env"] if "train_env" in board.columns else [])
    cols = keys + ["seeds", "few_seeds", "ratd_mean", "ratd_ci_low", "ratd_ci_high",
                            "ratd_median", "ratd_iqm", "ratd_iqm_low", "ratd_iqm_high",
                            *SUMMARY_METRIC_COLUMNS,
                            *[f"{c}_{s}" for c in rules for s in ("iqm", "iqm_low", "iqm_high")],
                            "train_map_ratd", "generalisation_gap",
                            "gap_ci_low", "gap_ci_high", "gap_seeds"]
    if board.empty:
        return pd.DataFrame(columns=cols)
    rows = []
    filled = board.astype({k: object for k in keys}).fillna({k: "" for k in keys})
    for group, part in filled.groupby(keys, sort=True, dropna=False):
        ratd = part["ratd"].to_numpy(dtype=float)
        mean, lo, hi = bootstrap_mean_ci(ratd)
        row = {**dict(zip(keys, group)), "seeds": len(part), "few_seeds": len(part) < MIN_SEEDS,
               "ratd_mean": mean, "ratd_ci_low": lo, "ratd_ci_high": hi,
               "ratd_median": float(np.median(ratd))}
        for metric in ("ratd", "collision", "timeout", "spl", "near_miss", *rules):
            vals = part[metric].to_numpy(dtype=float)
            if np.isfinite(vals).all():
                point, ilo, ihi = stratified_bootstrap_ci(vals, aggregate_iqm, reps=reps)
            else:
                point = ilo = ihi = float("nan")
            row.update({f"{metric}_iqm": point, f"{metric}_iqm_low": ilo, f"{metric}_iqm_high": ihi})
        rows.append(row)
    summary = pd.DataFrame(rows)
    own = summary[summary["test_map"] == summary["train_map"]]
    ref_keys = [k for k in keys if k != "test_map"]
    ref = own[ref_keys + ["ratd_mean"]].rename(columns={"ratd_mean": "train_map_ratd"})
    summary = summary.merge(ref, on=ref_keys, how="left")
    summary["generalisation_gap"] = summary["ratd_mean"] - summary["train_map_ratd"]
    # its 95 % bootstrap CI over seeds, paired: each seed's test-map RATD minus the same seed's
    # (same agent, same training run) train-map RATD
    per_seed = filled[ref_keys + ["test_map", "seed", "ratd"]]
    own_seed = per_seed[per_seed["test_map"] == per_seed["train_map"]].drop(columns="test_map")
    paired = per_seed.merge(own_seed, on=ref_keys + ["seed"], suffixes=("", "_train"))
    gaps: dict[tuple[Any, ...], tuple[float, float, int]] = {}
    for key, part in paired.groupby(ref_keys + ["test_map"], sort=False, dropna=False):
        diff = part["ratd"].to_numpy(float) - part["ratd_train"].to_numpy(float)
        _, lo, hi = bootstrap_mean_ci(diff, n_boot=reps)
        gaps[tuple(key)] = (lo, hi, len(diff))
    keyed = summary[ref_keys + ["test_map"]].astype(object).fillna("")
    found = [gaps.get(tuple(r), (float("nan"), float("nan"), 0)) for r in keyed.itertuples(index=False)]
    summary["gap_ci_low"] = [g[0] for g in found]
    summary["gap_ci_high"] = [g[1] for g in found]
    summary["gap_seeds"] = [g[2] for g in found]
    summary = summary.sort_values(["ratd_mean", "label", "test_map"], ascending=[False, True, True],
                                  kind="mergesort").reset_index(drop=True)
    return summary[cols]


#: the columns of ``scenarios.csv`` (one row per cell, scenario-set test map and scenario)
SCENARIO_COLUMNS = ["suite", "label", "augmentation", "planner", "train_map", "test_map", "seed",
                    "scenario", "kind", "targets", "outcome", "success", "steps",
                    "min_distance_m", "near_miss", "encounters", "give_way", "compliant", "cell"]


def scenario_rows(results: list[dict[str, Any]], suite: str | None = None) -> list[dict[str, Any]]:
    """Per-scenario outcomes of every finished cell tested on a scenario set."""
    rows = []
    for res in results:
        if res.get("status") != "ok":
            continue
        cfg = res["config"]
        for test_map, ev in res["evaluation"].items():
            for sc in ev.get("scenarios", ()):
                rows.append({
                    "suite": suite or cfg["suite"], "label": cfg["agent"]["display"],
                    "augmentation": cfg["augmentation"]["name"],
                    "planner": cfg["planners"]["planner"],
                    "train_map": cfg["train_map"].get("label") or cfg["train_map"]["name"],
                    "test_map": test_map, "seed": cfg["seed"], "scenario": sc["name"],
                    **{k: sc.get(k) for k in SCENARIO_COLUMNS[8:-1]}, "cell": res["cell"]})
    return rows


def table_texts(out_dir: str | Path) -> tuple[dict[str, str], pd.DataFrame, pd.DataFrame]:
    """The CSV files of a results folder as rebuilt from its cells: ``{file name: text}``
    (``leaderboard.csv``, ``summary.csv`` and, when a cell was tested on a scenario set,
    ``scenarios.csv``), with the leaderboard and summary frames."""
    out_dir = Path(out_dir)
    results, suite = read_results(out_dir), folder_suite(out_dir)
    board = board_from_results(results, suite)
    summary = build_summary(board)
    texts = {"leaderboard.csv": board.to_csv(index=False, float_format="%.4g"),
             "summary.csv": summary.to_csv(index=False, float_format="%.4g")}
    rows = scenario_rows(results, suite)
    if rows:
        table = pd.DataFrame(rows, columns=SCENARIO_COLUMNS).sort_values(
            ["test_map", "scenario", "label", "augmentation", "seed"], kind="mergesort")
        texts["scenarios.csv"] = table.to_csv(index=False, float_format="%.4g")
    return texts, board, summary


def write_tables(out_dir: str | Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Rebuild the folder's tables (:func:`table_texts`) from the result files, atomically."""
    from harness.runner.reference import refuse_reference

    refuse_reference(Path(out_dir), fix="rebuild the tables of a copy of the folder")
    texts, board, summary = table_texts(out_dir)
    for name, text in texts.items():
        atomic_write_text(Path(out_dir) / name, text)
    return board, summary


def format_board(board: pd.DataFrame, max_rows: int = 40) -> str:
    if board.empty:
        return "(no finished cells)"
    multi = bool((board["env"] == "multi").any())
    moving = multi or bool(board["traffic"].notna().any())
    steered = bool(board["dynamics"].dropna().ne("kinematic").any())
    cols = ["label", "augmentation", "planner", "simplifier", "train_map", "test_map", "d_max",
            *(["env"] if multi else []), *(["traffic"] if moving else []),
            *(["dynamics"] if steered else []),
            *(["train_env"] if "train_env" in board.columns else []), "seed", "plans", "ratd",
            "ratd_low", "ratd_high", "hit_land", "hit_obstacle",
            *(["hit_vessel"] if moving else []), "vanish", "timeout",
            *(["near_miss"] if moving and not multi else [])]
    view = board[cols].head(max_rows).copy()
    for c in ("ratd", "ratd_low", "ratd_high"):
        view[c] = view[c].map(lambda v: f"{v:.1f}")
    for c in ("hit_land", "hit_obstacle", "hit_vessel", "vanish", "timeout", "near_miss"):
        if c not in view:
            continue
        view[c] = view[c].map(lambda v: f"{v:.1f}")
    return view.to_string(index=False)
