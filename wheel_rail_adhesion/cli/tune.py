"""``wheel-rail-adhesion tune BAG...``: tune the filter's noise levels against recordings,
locally or on Dask (:mod:`wheel_rail_adhesion.tuning.tune`)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "tune the filter noise levels against recordings (local or Dask)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    from wheel_rail_adhesion.tuning.search import DEFAULT_KEYS, SELECTION_TOLERANCE
    from wheel_rail_adhesion.tuning.tune import CACHE_NAME, DEFAULT_OUT

    parser.description = (
        "Replay the recordings with candidate noise levels, score each by the "
        "truth-free innovation likelihood, optimise, and write DIR/tuned.yaml, "
        "DIR/tune_report.json and DIR/tune_report.md. Resumable: finished evaluations are "
        f"kept in DIR/{CACHE_NAME}."
    )
    parser.add_argument(
        "bags", nargs="+", type=Path, metavar="BAG", help="recording folders to tune on"
    )
    parser.add_argument(
        "--params", type=Path, metavar="YAML", help="params file (default: each BAG's rig.yaml)"
    )
    parser.add_argument(
        "--law",
        metavar="NAME",
        help="friction law: a registry name or 'auto' (default: the params')",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output directory (default: {DEFAULT_OUT})",
    )
    parser.add_argument(
        "--holdout",
        nargs="+",
        type=Path,
        default=[],
        metavar="BAG",
        help="recordings to score before/after but not tune on",
    )
    parser.add_argument(
        "--keys",
        default=",".join(DEFAULT_KEYS),
        metavar="K,K",
        help=f"keys to tune, comma-separated (default: {','.join(DEFAULT_KEYS)})",
    )
    parser.add_argument(
        "--candidates", type=int, default=16, metavar="N", help="candidates per round (default: 16)"
    )
    parser.add_argument(
        "--rounds",
        type=int,
        default=2,
        metavar="N",
        help="refinement rounds after the first batch (default: 2)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="N",
        help="seed of the candidate sequence (default: 0)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=SELECTION_TOLERANCE,
        metavar="NATS",
        help="take the widest noise within NATS of the best score "
        f"(default: {SELECTION_TOLERANCE:g}; 0: the best)",
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: the CPU count)"
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (default: Dask's scheduler-address config key, else local)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def run(args: argparse.Namespace) -> int:
    """Tune, print the summary."""
    from wheel_rail_adhesion.tuning.report import format_summary
    from wheel_rail_adhesion.tuning.tune import tune

    keys = [k.strip() for k in args.keys.split(",") if k.strip()]
    result = tune(
        args.bags,
        params=args.params,
        law=args.law,
        out_dir=args.out,
        holdout=args.holdout,
        keys=keys,
        candidates=args.candidates,
        rounds=args.rounds,
        seed=args.seed,
        tolerance=args.tolerance,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.no_progress,
    )
    print(format_summary(result))
    return 0
