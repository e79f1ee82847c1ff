"""``harness protocol``: the frozen tracks of protocol v1."""

from __future__ import annotations

import argparse

from harness.cli.common import add_command


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub, "protocol", "the benchmark's frozen tracks: list them, check their hashes",
        ["harness protocol list", "harness protocol check static-halifax-montreal",
         "harness verify results/my-run --track traffic-halifax"],
        description="Protocol v1: tracks whose suite a submission may change only in its agents "
                    "(names, hyper-parameters, augmentations). Each track's hash covers the fixed "
                    "suite and its evaluation plans (origin, destination, planned length); "
                    "'check' recomputes it by sailing greedy on every plan. A folder is checked "
                    "against a track with: harness verify DIR --track NAME.")
    psub = p.add_subparsers(dest="protocol_command", metavar="ACTION")
    ls = add_command(psub, "list", "the tracks, their suite files and hashes", ["harness protocol list"],
                     description="Every track of protocol v1: its suite file and its hash.")
    ls.set_defaults(func=run_list)
    ck = add_command(psub, "check", "recompute tracks' hashes from the code (seconds to minutes)",
                     ["harness protocol check encounters-imazu"],
                     description="Recompute each track's hash by sailing greedy on its "
                                 "evaluation plans; exit 1 when one differs from protocol v1's.")
    ck.add_argument("tracks", nargs="*", metavar="TRACK", help="tracks to check (default: all)")
    ck.set_defaults(func=run_check)
    p.set_defaults(func=lambda args: (p.print_help(), 0)[1])


def run_list(args: argparse.Namespace) -> int:
    from harness.runner.protocol import PROTOCOL_VERSION, TRACKS_DIR, protocol_file

    for name, t in protocol_file()["tracks"].items():
        print(f"v{PROTOCOL_VERSION} {name}: {TRACKS_DIR / t['suite']}  hash {t['hash'][:16]}  "
              f"({t['plan_groups']} plan groups)")
    return 0


def run_check(args: argparse.Namespace) -> int:
    from harness.runner.protocol import generated_hash, protocol_file, track_names, track_suite

    names = args.tracks or track_names()
    for n in names:
        track_suite(n)  # an unknown name: one line, exit 2
    bad = 0
    for n in names:
        got, groups = generated_hash(n)
        want = protocol_file()["tracks"][n]["hash"]
        ok = got == want
        bad += not ok
        print(f"{n}: {'ok' if ok else 'CHANGED'} ({groups} plan groups, {got[:16]}"
              + ("" if ok else f" where protocol v1 has {want[:16]}: the maps, planner or plan "
                               "sampler changed; that is a new protocol version") + ")")
    return 1 if bad else 0
