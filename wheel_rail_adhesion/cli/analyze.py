"""``wheel-rail-adhesion analyze BAG``: find the effect the model lacks in a recording and
fit it (:mod:`wheel_rail_adhesion.analysis.report`)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "find the effect the model lacks in a recording and fit it"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    parser.description = (
        "Fit the friction law inside Polach's model to a recording, test the "
        "residual against candidate effects (thermal, cleaning, creepage_offset, "
        "sensor_delay, speed_dependence) by blocked cross-validation and BIC, "
        "refit with the chosen one; writes report.json, residuals.csv, "
        "model.yaml, report.md and plots into DIR."
    )
    parser.add_argument("bag", type=Path, metavar="BAG", help="recording folder")
    parser.add_argument(
        "--params",
        type=Path,
        metavar="YAML",
        help="params file (default: rig.yaml beside the bag's metadata)",
    )
    parser.add_argument(
        "--law",
        metavar="NAME",
        help="friction law (default: the params file's friction_law, else polach_exponential)",
    )
    parser.add_argument(
        "--out", type=Path, metavar="DIR", help="output directory (default: out/analyze/<bag name>)"
    )


def run(args: argparse.Namespace) -> int:
    """Analyse ``args.bag``, print the summary line. The workers' imports start first, so
    that they run beside the analysis' own."""
    from wheel_rail_adhesion.analysis.workers import start_workers

    workers = start_workers()
    try:
        from wheel_rail_adhesion.analysis.report import run_analysis, summary_line

        out = args.out or Path("out") / "analyze" / args.bag.name
        analysis = run_analysis(
            args.bag, params=args.params, law=args.law, out_dir=out, workers=workers
        )
    finally:
        workers.shutdown(cancel_futures=True)
    print(summary_line(analysis, out))
    return 0
