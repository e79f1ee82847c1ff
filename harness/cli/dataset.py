"""``harness dataset``: offline datasets (Minari) of any agent's plans on any map."""

from __future__ import annotations

import argparse

from harness.cli.common import add_command


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub, "dataset", "offline datasets: export an agent's plans as a Minari dataset",
        ["harness dataset export harness/halifax-avoid-v0 --agent avoid --episodes 1000",
         "harness dataset ais harness/halifax-ferry-ais-v0 ../shared/reference-data/ais/ais_ferry_simple.csv"],
        description="Offline datasets (needs the 'offline' extra: pip install "
                    "'vessel-harness[offline]'). Datasets live where Minari keeps them "
                    "(MINARI_DATASETS_PATH, default ~/.minari/datasets); minari.load_dataset(ID) "
                    "loads one, the 'bc' agent learns from one (params: {dataset: ID}).")
    dsub = p.add_subparsers(dest="dataset_command", metavar="ACTION")
    e = add_command(
        dsub, "export", "sail N plans of an agent in VesselNav-v0 and write them as a dataset",
        ["harness dataset export harness/halifax-avoid-v0 --agent avoid --episodes 1000 \\\n"
         "      --env d_max=0.02 --env obstacles=30",
         "harness dataset export harness/halifax-traffic-greedy-v0 --agent greedy \\\n"
         "      --env traffic=synthetic --env traffic_vessels=50 --env frames=2",
         "harness dataset export harness/my-td3-v0 --cell results/my-run/cells/<cell> --episodes 200"],
        description="Sail --episodes plans of --agent on --map (VesselNav-v0 with the --env "
                    "settings, one episode per plan) and write a Minari dataset ID "
                    "(namespace/name-vN); observation and action spaces are the env's.")
    e.add_argument("id", metavar="ID", help="the dataset id, namespace/name-vN")
    e.add_argument("--agent", default="avoid", help="a registered agent (default avoid)")
    e.add_argument("--cell", default=None, metavar="DIR/cells/CELL",
                   help="instead: a finished cell's agent as kept (best.pt for a learner) on its "
                        "training map and env")
    e.add_argument("--map", default="halifax", help="a registered map (default halifax)")
    e.add_argument("--episodes", type=int, default=1000, help="plans to sail (default 1000)")
    e.add_argument("--seed", type=int, default=0, help="env and agent seed (default 0)")
    e.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                   help="a VesselNav-v0 setting, repeatable (VALUE is YAML)")
    e.add_argument("--param", "-p", action="append", default=[], metavar="KEY=VALUE",
                   help="an agent hyper-parameter, repeatable (VALUE is YAML)")
    e.set_defaults(func=run_export)
    a = add_command(
        dsub, "ais", "write the tracks of an AIS file as a dataset of real vessel motion",
        ["harness dataset ais harness/halifax-ferry-ais-v0 ../shared/reference-data/ais/ais_ferry_simple.csv"],
        description="One episode per track (resampled every --time-step seconds; gaps longer than "
                    "--max-gap split a vessel's tracks): observations (lon, lat) in degrees, each "
                    "action the move to the next position (dlon, dlat).")
    a.add_argument("id", metavar="ID", help="the dataset id, namespace/name-vN")
    a.add_argument("file", metavar="FILE", help="an AIS file (CSV or NMEA, as harness ais reads)")
    a.add_argument("--time-step", type=float, default=20.0, help="seconds per step (default 20)")
    a.add_argument("--max-gap", type=float, default=900.0,
                   help="seconds without a report that split a track (default 900)")
    a.set_defaults(func=run_ais)
    p.set_defaults(func=lambda args: (p.print_help(), 0)[1])


def run_export(args: argparse.Namespace) -> int:
    from harness.cli.common import parse_params
    from harness.integrations.minari import dataset_path, export_dataset

    policy = None
    if args.cell is not None:
        from harness.runner.cell import kept_cell

        policy = kept_cell(args.cell)
    got = export_dataset(args.id, args.agent, map=args.map, env=parse_params(args.env),
                         episodes=args.episodes, seed=args.seed,
                         agent_params=parse_params(args.param), policy=policy)
    print(f"{args.id}: {got['episodes']} plans, {got['steps']:,} steps, {got['success']:.1f} % "
          f"reached their destination -> {dataset_path(args.id)}")
    return 0


def run_ais(args: argparse.Namespace) -> int:
    from harness.integrations.minari import dataset_path, export_ais_dataset

    got = export_ais_dataset(args.id, args.file, time_step=args.time_step, max_gap_s=args.max_gap)
    print(f"{args.id}: {got['tracks']} tracks of {got['vessels']} vessel(s), {got['steps']:,} steps "
          f"-> {dataset_path(args.id)}")
    return 0
