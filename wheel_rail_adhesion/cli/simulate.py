"""``wheel-rail-adhesion simulate SCENARIO --out BAG [--seed N] [--set KEY=VALUE ...] [--list]``:
a simulated roller-rig test written as a recording (:mod:`wheel_rail_adhesion.sim.simulate`)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "simulate a roller-rig test and write it as a recording"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's description and arguments."""
    from wheel_rail_adhesion.sim.scenarios import SCENARIOS

    parser.description = (
        "Simulate a named roller-rig test (braked wheelset on a speed-controlled "
        "roller, Polach creep forces, brake slip controller, sensor models) and "
        "write a recording folder: rosbag2 bag, rig.yaml, truth.csv. "
        f"Scenarios: {', '.join(SCENARIOS)}."
    )
    parser.add_argument("scenario", nargs="?", metavar="SCENARIO", help="scenario name")
    parser.add_argument(
        "--out", type=Path, metavar="BAG", help="recording folder to create (must not exist)"
    )
    parser.add_argument(
        "--seed", type=int, metavar="N", help="random seed (default: the scenario's own)"
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="overrides",
        help="override a setting by dotted path, value in YAML "
        "(e.g. duration=10, effects.thermal.enabled=true); repeatable",
    )
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")


def run(args: argparse.Namespace) -> int:
    """List the scenarios or write one recording."""
    from wheel_rail_adhesion.errors import UsageError
    from wheel_rail_adhesion.sim.scenarios import SCENARIOS
    from wheel_rail_adhesion.sim.simulate import parse_overrides, simulate_to_bag

    if args.list:
        width = max(len(name) for name in SCENARIOS)
        for name, scenario in SCENARIOS.items():
            print(f"{name:<{width}}  {scenario.description}")
        return 0
    if not args.scenario:
        raise UsageError(f"simulate: give a SCENARIO (one of {', '.join(SCENARIOS)}) or --list")
    if args.out is None:
        raise UsageError("simulate: --out BAG is required")
    overrides = parse_overrides(args.overrides)
    path = simulate_to_bag(args.scenario, args.out, seed=args.seed, overrides=overrides)
    print(f"wrote {path} ({args.scenario})")
    return 0
