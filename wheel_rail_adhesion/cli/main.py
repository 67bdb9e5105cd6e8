"""Command line: ``wheel-rail-adhesion <command> ...`` (also ``python -m wheel_rail_adhesion``).

This module is the parser and the dispatch; each command is a module of this package
(:data:`COMMANDS`) with

- ``HELP``: its one line in ``wheel-rail-adhesion --help``;
- ``add_arguments(parser)``: its description and arguments;
- ``run(args)``: the work, returning the exit status;
- optionally ``user_errors()``: its own exception types reported as user errors.

The command modules import only the standard library when loaded; the package's modules
(and numpy, matplotlib, dask, the compiled kernels) are imported by ``add_arguments`` and
``run`` of the command given, so ``wheel-rail-adhesion --help`` loads none of them. Only
the chosen command's arguments are built.

User errors - bad arguments, ValueError, OSError or a command's own ``user_errors`` -
print one line ``wheel-rail-adhesion: error: <message>`` to stderr and exit with status
2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

PROG = "wheel-rail-adhesion"
EXIT_USAGE = 2
"""Exit status of user errors (as argparse's)."""

COMMANDS: tuple[str, ...] = ("curves", "replay", "simulate", "analyze", "tune", "evaluate")
"""Every command: ``wheel_rail_adhesion.cli.<name>`` implements ``<name>``."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``<prog>: error: <message>`` and exit status 2."""

    def error(self, message: str) -> NoReturn:
        _fail(message)


def _fail(message: str) -> NoReturn:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_USAGE)


def command_module(name: str) -> ModuleType:
    """The module implementing command ``name`` (one of :data:`COMMANDS`)."""
    return importlib.import_module(f"wheel_rail_adhesion.cli.{name}")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser listing every command of :data:`COMMANDS`, with the arguments of
    ``command`` (the one to run; None: only the list, as ``--help`` shows it)."""
    parser = _Parser(
        prog=PROG,
        description="Wheel-rail adhesion: creep-force physics, adhesion estimation, recordings.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        module = command_module(name)
        sub = subparsers.add_parser(name, help=module.HELP, description=module.HELP)
        if name == command:
            module.add_arguments(sub)
            sub.set_defaults(run=module.run)
    return parser


def _command_of(argv: Sequence[str]) -> str | None:
    """The command named in ``argv``: its first word that is not an option (the top-level
    parser has no option taking a value)."""
    return next((a for a in argv if not a.startswith("-")), None)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); return the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command_of(argv)
    try:
        args = build_parser(command).parse_args(argv)
        module = command_module(args.command)
        user_errors = (ValueError, OSError, *getattr(module, "user_errors", tuple)())
        try:
            return int(args.run(args))
        except user_errors as exc:
            _fail(str(exc) or type(exc).__name__)
    except SystemExit as exc:  # argparse's --help / errors and _fail
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
