"""``wheel-rail-adhesion wsp-demo --out DIR``: the reference slip controller, closed loop."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "run the closed-loop wheel-slide-protection demo (controllers.json, controllers.png)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    parser.description = (
        "Braking from 200 and 120 km/h and motoring 0 -> 80 km/h over dry -> wet -> dry "
        "with undeclared effects (cleaning, a worn wheel, a late torque channel), each with "
        "the estimator-guided, a dry-tuned fixed-creepage and an oracle controller: writes "
        "DIR/controllers.json and DIR/controllers.png and prints the table and the "
        "acceptance check of issue #16."
    )
    parser.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output directory (created)"
    )


def run(args: argparse.Namespace) -> int:
    """Run the demo into ``args.out``; exit status 1 when the acceptance is not met."""
    from wheel_rail_adhesion.sim.closed_loop import LoopRun
    from wheel_rail_adhesion.sim.closed_loop_report import (
        acceptance,
        report,
        run_demo,
        table,
        write_report,
    )

    def progress(r: LoopRun) -> None:
        print(f"{r.scenario} {r.controller}: utilisation {r.metrics.adhesion_utilisation:.3f}")

    runs = run_demo(progress=progress)
    written = write_report(runs, args.out)
    document = report(runs)
    print(table(document))
    failures = acceptance(document)
    for failure in failures:
        print(f"not met: {failure}")
    print(f"wrote {written['json']} and {written['figure']}")
    return 1 if failures else 0
