"""``wheel-rail-adhesion replay BAG``: a recording through the node's estimator, outputs to
files (:mod:`wheel_rail_adhesion.replay.run`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "replay a recording through the estimator (CSV, output bag, PNG)"
DEFAULT_OUT = Path("out") / "replay"
"""Parent of the default output directory ``out/replay/<bag name>``."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    from wheel_rail_adhesion.replay.run import PLOT_NAME
    from wheel_rail_adhesion.replay.writer import BAG_NAME, CSV_NAME

    parser.description = (
        "Run the node's estimator over a rosbag2 recording in header-stamp order "
        f"and write DIR/{CSV_NAME}, DIR/{BAG_NAME}/ (the node's output topics) and "
        f"DIR/{PLOT_NAME}."
    )
    parser.add_argument("bag", type=Path, metavar="BAG", help="rosbag2 recording folder")
    parser.add_argument(
        "--params",
        type=Path,
        metavar="YAML",
        help="ROS 2 params file (default: BAG/rig.yaml); without rig keys (e.g. tune's "
        "tuned.yaml) the rig keys come from BAG/rig.yaml",
    )
    parser.add_argument(
        "--law",
        metavar="NAME",
        help="friction law: a registry name or 'auto' (default: the params file's)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help=f"output directory (default: {DEFAULT_OUT}/<bag name>)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--auto-effects",
        action="store_true",
        help="analyse a rolling window in a worker process and adopt the effects it finds",
    )


def run(args: argparse.Namespace) -> int:
    """Replay ``args.bag``, print the warnings and the summary."""
    from wheel_rail_adhesion.replay.run import format_summary, replay

    bag = Path(args.bag)
    out_dir = args.out if args.out is not None else DEFAULT_OUT / (bag.resolve().name)
    summary = replay(
        bag,
        params=args.params,
        law=args.law,
        out_dir=out_dir,
        progress=not args.no_progress,
        auto_effects=args.auto_effects,
    )
    for warning in summary.warnings:
        print(f"wheel-rail-adhesion: warning: {warning}", file=sys.stderr)
    print(format_summary(summary))
    return 0
