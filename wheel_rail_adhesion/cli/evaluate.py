"""``wheel-rail-adhesion evaluate --out DIR [--part tune|accept|all] [--subset small|full]
[--workers N] [--scheduler ADDRESS] [--filter SUBSTRING] [--cache DIR] [--twins]
[--no-progress]``:
the scenario matrix of simulated rig tests through the default estimator
(:mod:`wheel_rail_adhesion.evaluation`)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

HELP = "run the scenario matrix (simulated rig tests) through the default estimator"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    parser.description = (
        "Simulate the designed scenario matrix (speeds 80-300 km/h; dry, wet, dry->wet, "
        "wet->dry; braking and traction; k_S/k_A 1 and 0.4; the rig's effects alone and in "
        "pairs; sweep, slip control, WSP cycling; noise x1 and x3), run the default "
        "estimator (no model.yaml) on each and score the limit against the truth. Writes "
        "DIR/matrix.csv, DIR/matrix.md, DIR/summary.md and DIR/matrix.png; keeps the "
        "simulations in DIR/simulations for the next run. Exit status 0 whether or not "
        "the scenarios pass (the table says which)."
    )
    parser.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output directory (created)"
    )
    parser.add_argument(
        "--part",
        choices=("tune", "accept", "all"),
        default="all",
        help="the tuning part, the acceptance part or both (default: all)",
    )
    parser.add_argument(
        "--subset",
        choices=("small", "full"),
        default="full",
        help="small: 9 runs per part; full: 55 per part (default: full)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=min(os.cpu_count() or 1, 4),
        metavar="N",
        help="local worker processes (default: CPU count, at most 4; 1 runs in this process)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (default: Dask's scheduler-address config, else local)",
    )
    parser.add_argument(
        "--filter",
        metavar="SUBSTRING",
        dest="contains",
        help="only the scenarios whose name contains SUBSTRING (e.g. traction, T03, radius)",
    )
    parser.add_argument(
        "--cache",
        type=Path,
        metavar="DIR",
        help="simulation cache (default: DIR/simulations of --out)",
    )
    parser.add_argument(
        "--twins",
        action="store_true",
        help="also each run's information floor: the error no estimator can avoid on the run "
        "or a twin surface its readings cannot tell from it (runs without effects; slow)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run the matrix and print the pass count and the files written."""
    from wheel_rail_adhesion.evaluation.campaign import evaluate, format_summary

    result = evaluate(
        args.out,
        part=args.part,
        subset=args.subset,
        contains=args.contains,
        workers=args.workers,
        scheduler=args.scheduler,
        cache_dir=args.cache,
        progress=not args.no_progress,
        twins=args.twins,
    )
    print(format_summary(result))
    return 0
