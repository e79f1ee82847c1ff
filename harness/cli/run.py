"""``harness run``, ``harness leaderboard`` and ``harness plot``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from harness.cli.common import add_command
from harness.errors import ConfigError, HarnessError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(sub, "run", "run a suite file: train every cell, evaluate it, write the tables",
                    ["harness run suites/quick.yaml", "harness run suites/quick.yaml --resume",
                     "harness run suites/harbours.yaml --seeds 0-4 --scale 0.1 --out results/try",
                     "harness run suites/harbours.yaml --dry-run"],
                    description="Writes the results folder --out DIR (default results/<suite name>): "
                                "cells/, plans.parquet, leaderboard.csv, summary.csv, figures/. "
                                "Progress with an ETA on a terminal, one line per finished cell "
                                "otherwise.")
    p.add_argument("suite", help="suite YAML file (see suites/)")
    p.add_argument("--out", metavar="DIR", help="the results folder (default results/<suite name>)")
    p.add_argument("--resume", action="store_true",
                   help="keep finished cells, run only missing or failed ones")
    p.add_argument("--jobs", type=int, default=None, help="parallel cells (default: one per core)")
    p.add_argument("--threads", type=int, default=None,
                   help="torch threads per cell (default: HARNESS_THREADS, else 1); a seed's "
                        "results are bit-identical only at the same thread count")
    p.add_argument("--executor", choices=["local", "ray"], default="local")
    p.add_argument("--ray-address", default=None, help="address of an existing Ray cluster")
    p.add_argument("--scale", type=float, default=None,
                   help="multiply the suite's training and evaluation budgets (e.g. 0.1 for a try-out)")
    p.add_argument("--seeds", default=None, metavar="LIST",
                   help="run these seeds instead of the suite's (e.g. 0-4 or 0,2,5); part of the "
                        "fingerprint that --resume checks, which may only add seeds")
    p.add_argument("--dry-run", action="store_true",
                   help="print the cells, the environment steps and updates they imply and an "
                        "estimated wall time from a short calibration; run and write nothing "
                        "(with --resume: only the cells left in --out)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--tensorboard", action="store_true",
                   help="also write each cell's training curve as TensorBoard events under "
                        "DIR/tensorboard/<cell>/ (tensorboard --logdir DIR/tensorboard; needs the "
                        "'tensorboard' extra; local jobs)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=run)

    lb = add_command(sub, "leaderboard", "print a results folder's leaderboard (one row per cell and test map)",
                     ["harness leaderboard results/quick", "harness leaderboard results/quick --summary",
                      "harness leaderboard results/quick --write"],
                     description="Rates are in %. Read only, unless --write.")
    lb.add_argument("dir", help="results folder of a run")
    lb.add_argument("--summary", action="store_true", help="print the over-seeds summary instead")
    lb.add_argument("--write", action="store_true",
                    help="also rebuild DIR/leaderboard.csv and DIR/summary.csv from the cells")
    lb.set_defaults(func=leaderboard)

    pl = add_command(sub, "plot", "draw a results folder's figures",
                     ["harness plot results/quick", "harness plot results/quick --format pdf --out figs"],
                     description="One colour per agent, a panel per test map and a row per value "
                                 "of every factor the suite varies, 95 % intervals.")
    pl.add_argument("dir", help="results folder of a run")
    pl.add_argument("--out", metavar="DIR", help="the folder for the figures (default DIR/figures)")
    pl.add_argument("--format", choices=["png", "svg", "pdf"], default="png",
                    help="file format (default png)")
    pl.set_defaults(func=plot)

    cp = add_command(sub, "compare", "is B better than A? IQM difference and probability of "
                                      "improvement, with 95 %% stratified-bootstrap intervals",
                     ["harness compare results/quick greedy dqn",
                      "harness compare results/quick label=dqn label=dqn,augmentation=sar --map montreal",
                      "harness compare results/quick greedy dqn --metric spl --json"],
                     description="Over the seeds both sides have, per test map and pooled.")
    cp.add_argument("dir", help="results folder of a run")
    cp.add_argument("a", help="filter for A: a label (A1) or key=value pairs (label=A1,augmentation=sar)")
    cp.add_argument("b", help="filter for B, like A")
    cp.add_argument("--metric", default="ratd",
                    help="ratd (default), spl, collision, timeout, near_miss or a COLREG rule's "
                         "share kept: rule_8, rule_13, rule_14, rule_15, rule_16, rule_17")
    cp.add_argument("--map", action="append", default=None, metavar="M",
                    help="compare on this test map only (repeatable; default: every map both have)")
    cp.add_argument("--min-seeds", type=int, default=None, metavar="N",
                    help="refuse fewer seeds than N per side (default 5)")
    cp.add_argument("--json", action="store_true", help="machine-readable output")
    cp.set_defaults(func=compare)

    cl = add_command(sub, "claims", "decide a suite's claims (e.g. the paper's) on a results folder",
                     ["harness claims results/reference/paper-generalization-small",
                      "harness claims results/paper-toy-sar-small --markdown"],
                     description="Each claim reads agree, disagree or undecided; the rule is in "
                                 "docs/results.md.")
    cl.add_argument("dir", help="results folder of a run")
    cl.add_argument("--claims", help="claims YAML (default suites/<suite name>.claims.yaml)")
    cl.add_argument("--min-seeds", type=int, default=None, metavar="N",
                    help="fewer seeds than N make a claim undecided (default 5)")
    cl.add_argument("--markdown", action="store_true", help="a Markdown table (docs/results.md)")
    cl.add_argument("--json", action="store_true", help="machine-readable output")
    cl.set_defaults(func=claims)

    rp = add_command(sub, "report", "write one self-contained HTML page of a results folder",
                     ["harness report results/quick", "harness report results/reference/harbours --out harbours.html"],
                     description="The answer first (best agent per map against the strongest "
                                 "baseline), then figures, then the tables.")
    rp.add_argument("dir", help="results folder of a run")
    rp.add_argument("--out", metavar="FILE", help="the HTML file (default DIR/report.html)")
    rp.add_argument("--episodes", type=int, default=1, metavar="N",
                    help="render an episode of the N best and N worst cells (0: none; default 1)")
    rp.set_defaults(func=report)


def run(args: argparse.Namespace) -> int:
    from harness.runner.engine import check_jobs, resolve_threads, run_suite
    from harness.runner.leaderboard import format_board, write_tables

    check_jobs(args.jobs)
    resolve_threads(args.jobs or 1, args.threads)  # --threads 100000: one line before loading
    if args.scale is not None and not args.scale > 0:
        raise ConfigError("--scale must be a positive number")
    from harness.suite.overrides import parse_seeds

    seeds = parse_seeds(args.seeds) if args.seeds is not None else None
    if args.dry_run:
        from harness.runner.estimate import dry_run

        say = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
        print(dry_run(args.suite, jobs=args.jobs, threads=args.threads, scale=args.scale,
                      seeds=seeds, progress=say, resume_out=args.out, resume=args.resume))
        return 0
    if args.tensorboard:
        from harness.runner.cell import TENSORBOARD_ENV, check_tensorboard

        check_tensorboard()  # one line now, not a failure in every cell
        os.environ[TENSORBOARD_ENV] = "1"  # read by the cells (local workers inherit it)
    summary = run_suite(args.suite, out_dir=args.out, resume=args.resume, jobs=args.jobs,
                        executor=args.executor, ray_address=args.ray_address,
                        progress=not args.quiet, scale=args.scale, threads=args.threads,
                        seeds=seeds)
    board, _ = write_tables(summary.out_dir)
    if not args.no_plots and not board.empty:
        from harness.runner.plots import write_figures

        write_figures(summary.out_dir)
    print(format_board(board))
    print(f"\n{len(summary.ran)} cell(s) run, {len(summary.skipped)} kept, {len(summary.failed)} failed "
          f"in {summary.wall_s:.0f} s; results in {summary.out_dir}/ (leaderboard.csv, summary.csv)")
    if summary.rerun_changed:
        print(f"{len(summary.rerun_changed)} of the cells run had finished with other hyper-parameters; "
              f"their old results are in {summary.out_dir}/superseded/")
    if summary.failed:
        print("failed cells (traceback in their result.json; rerun with --resume):", file=sys.stderr)
        for name in summary.failed:
            print(f"  {summary.out_dir}/cells/{name}", file=sys.stderr)
        return 1
    return 0


def check_writable(out: Path, option: str, fix: str | None = None) -> None:
    """Committed reference results (a ``.reference`` file in the folder or above it) are only
    read (:func:`harness.runner.reference.refuse_reference`)."""
    from harness.runner.reference import refuse_reference

    refuse_reference(out, option, fix=fix)


def results_dir(path: str) -> Path:
    out = Path(path)
    if not (out / "cells").is_dir():
        raise ConfigError(f"{out} is not a results directory of `harness run` (no cells/ folder)")
    return out


def leaderboard(args: argparse.Namespace) -> int:
    from harness.runner.leaderboard import (
        build_leaderboard,
        build_summary,
        format_board,
        write_tables,
    )

    out = results_dir(args.dir)
    if args.write:  # a damaged cell is one warning line on stderr (leaderboard.read_results)
        check_writable(out, "--write", fix="leave out --write (printing only reads), or rebuild "
                                           "the tables of a copy of the folder")
        board, summary = write_tables(out)
    else:  # only read: printing a committed reference folder never modifies it
        board = build_leaderboard(out)
        summary = build_summary(board) if args.summary else None  # its bootstrap is most of it
    if args.summary:  # rates and intervals to one decimal; settings (d_max, ...) as they are
        rates = [c for c in summary.columns if c.startswith(("ratd_", "collision_", "timeout_",
                                                               "spl_", "near_miss_", "gap_"))
                 or c in ("train_map_ratd", "generalisation_gap")]
        print(summary.round({c: 1 for c in rates}).to_string(index=False))
    else:
        print(format_board(board, max_rows=10_000))
    return 0


def plot(args: argparse.Namespace) -> int:
    from harness.runner.plots import write_figures

    out = results_dir(args.dir)
    check_writable(Path(args.out) if args.out else out / "figures", "--out DIR")
    for path in write_figures(out, fig_dir=args.out, fmt=args.format):
        print(path)
    return 0


def _min_seeds(value: int | None) -> int:
    from harness.runner.leaderboard import MIN_SEEDS

    if value is None:
        return MIN_SEEDS
    if value < 1:
        raise ConfigError("--min-seeds must be at least 1")
    return value


def compare(args: argparse.Namespace) -> int:
    import json

    from harness.runner.compare import compare as run_compare
    from harness.runner.compare import format_comparison

    result = run_compare(args.dir, args.a, args.b, metric=args.metric, maps=args.map,
                         min_seeds=_min_seeds(args.min_seeds))
    _say_if_in_progress(Path(args.dir))
    print(json.dumps(result.as_dict(), indent=2) if args.json else format_comparison(result))
    return 0


def _say_if_in_progress(folder: Path) -> None:
    """On stderr, when ``folder`` is a run that is not finished (``harness compare`` and
    ``claims``): its comparisons may still move."""
    from harness.runner.install import run_cells

    try:
        names = run_cells(folder)
    except HarnessError:
        return  # not a folder `harness run` wrote (e.g. assembled by hand): nothing to say
    # cells not run yet; a damaged or failed result has its own warning (one line a problem)
    missing = [n for n in names if not (folder / "cells" / n / "result.json").exists()]
    if missing:
        print(f"harness: {folder} is a run in progress: {len(names) - len(missing)} of {len(names)} "
              f"cells finished; the figures below use those (`harness run {folder / 'suite.yaml'} "
              f"--resume --out {folder}` finishes it)", file=sys.stderr)


def claims(args: argparse.Namespace) -> int:
    from harness.runner.compare import (
        claims_json,
        default_claims_file,
        evaluate_claims,
        format_claims,
        load_claims,
    )

    path = args.claims or default_claims_file(results_dir(args.dir))
    results = evaluate_claims(args.dir, load_claims(path), min_seeds=_min_seeds(args.min_seeds))
    _say_if_in_progress(Path(args.dir))
    if args.json:
        print(claims_json(results))
    else:
        print(format_claims(results, markdown=args.markdown))
    return 0


def report(args: argparse.Namespace) -> int:
    from harness.runner.report import write_report

    if args.episodes < 0:
        raise ConfigError("--episodes must be 0 or more")
    check_writable(Path(args.out) if args.out else Path(args.dir) / "report.html", "--out FILE.html")
    print(write_report(args.dir, out=args.out, episodes=args.episodes))
    return 0
