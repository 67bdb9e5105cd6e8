"""Command line: ``wheel-rail-adhesion <command> ...`` (also ``python -m wheel_rail_adhesion``).

Each command is one ``_add_<name>(subparsers)`` function that builds its sub-parser and sets
``run`` (the function doing the work, taking the parsed arguments and returning an exit
code) and, if it needs to, ``user_errors`` (its own exception types to report as user
errors). To add a command (replay, bench, analyze, tune), write its ``_add_`` function and
list it in ``COMMANDS``; heavy imports belong inside its ``run`` function.

User errors - bad arguments, ValueError, OSError, :class:`CommandError` or a command's own
``user_errors`` - print one line ``wheel-rail-adhesion: error: <message>`` to stderr and
exit with status 2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

PROG = "wheel-rail-adhesion"
EXIT_USAGE = 2
"""Exit status of user errors (as argparse's)."""


class CommandError(Exception):
    """A user error a command reports without traceback (message: what and how to fix)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``<prog>: error: <message>`` and exit status 2."""

    def error(self, message: str) -> NoReturn:
        _fail(message)


def _fail(message: str) -> NoReturn:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_USAGE)


# -- commands ---------------------------------------------------------------------------


def _add_curves(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "curves",
        help="write the review's case-study creep curves (CSV and PNG)",
        description="Polach's model with the review's four fitted friction laws (wet roller "
        "rig, 13 t axle load): writes DIR/curves.csv and DIR/curves.png.",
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
    parser.set_defaults(run=_run_curves)


def _run_curves(args: argparse.Namespace) -> int:
    from wheel_rail_adhesion.physics.review_case import write_case_study

    written = write_case_study(args.case, args.out)
    print(f"wrote {written['csv']} and {written['png']}")
    return 0


def _add_analyze(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "analyze",
        help="find the effect the model lacks in a recording and fit it",
        description="Fit the friction law inside Polach's model to a recording, test the "
        "residual against candidate effects (thermal, cleaning, creepage_offset, "
        "sensor_delay, speed_dependence) by blocked cross-validation and BIC, "
        "refit with the chosen one; writes report.json, residuals.csv, "
        "model.yaml, report.md and plots into DIR.",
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
    parser.set_defaults(run=_run_analyze, user_errors=_recording_errors())


def _run_analyze(args: argparse.Namespace) -> int:
    from wheel_rail_adhesion.analysis.report import run_analysis, summary_line

    out = args.out or Path("out") / "analyze" / args.bag.name
    print(summary_line(run_analysis(args.bag, params=args.params, law=args.law, out_dir=out), out))
    return 0


def _add_replay(subparsers: argparse._SubParsersAction) -> None:
    from wheel_rail_adhesion.replay.run import add_replay_parser

    add_replay_parser(subparsers)


def _add_tune(subparsers: argparse._SubParsersAction) -> None:
    from wheel_rail_adhesion.tuning.tune import add_tune_parser

    add_tune_parser(subparsers)


def _add_simulate(subparsers: argparse._SubParsersAction) -> None:
    from wheel_rail_adhesion.sim.simulate import add_simulate_parser

    add_simulate_parser(subparsers)


def _recording_errors() -> tuple[type[Exception], ...]:
    from wheel_rail_adhesion.bag.reader import RecordingError

    return (RecordingError,)


COMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    _add_curves,
    _add_replay,
    _add_simulate,
    _add_analyze,
    _add_tune,
)
"""The ``_add_<name>`` function of every command."""


# -- entry point ------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    """The parser with every command in :data:`COMMANDS` registered."""
    parser = _Parser(
        prog=PROG,
        description="Wheel-rail adhesion: creep-force physics, adhesion estimation, recordings.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in COMMANDS:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); return the exit status."""
    try:
        args = build_parser().parse_args(argv)
        user_errors = (ValueError, OSError, CommandError, *getattr(args, "user_errors", ()))
        try:
            return int(args.run(args))
        except user_errors as exc:
            _fail(str(exc) or type(exc).__name__)
    except SystemExit as exc:  # argparse's --help / errors and _fail
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
