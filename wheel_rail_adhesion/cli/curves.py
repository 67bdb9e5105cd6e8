"""``wheel-rail-adhesion curves --case CASE --out DIR``: the review's case-study creep curves."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "write the review's case-study creep curves (CSV and PNG)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    parser.description = (
        "Polach's model with the review's four fitted friction laws (wet roller "
        "rig, 13 t axle load): writes DIR/curves.csv and DIR/curves.png."
    )
    parser.add_argument(
        "--case", required=True, metavar="CASE", help="case study: review-190 or review-200"
    )
    parser.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output directory (created if missing)",
    )


def run(args: argparse.Namespace) -> int:
    """Write the curves of ``args.case`` into ``args.out`` (replacing only its own)."""
    from wheel_rail_adhesion.output_paths import claim_outputs
    from wheel_rail_adhesion.physics.review_case import write_case_study

    written = write_case_study(args.case, claim_outputs(args.out, ("curves.csv", "curves.png")))
    print(f"wrote {written['csv']} and {written['png']}")
    return 0
