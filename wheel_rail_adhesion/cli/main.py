"""Command line: ``wheel-rail-adhesion <command> ...`` (also ``python -m wheel_rail_adhesion``).

This module is the parser and the dispatch; each command is a module of this package
(:data:`COMMANDS`) with

- ``HELP``: its one line in ``wheel-rail-adhesion --help``;
- ``add_arguments(parser)``: its description and arguments;
- ``run(args)``: the work, returning the exit status.

The command modules import only the standard library when loaded; the package's modules
(and numpy, matplotlib, dask, the compiled kernels) are imported by ``add_arguments`` and
``run`` of the command given, so ``wheel-rail-adhesion --help`` loads none of them. Only
the chosen command's arguments are built.

User errors - bad arguments, an :class:`~wheel_rail_adhesion.errors.AdhesionError`, or an
``OSError`` on one of the user's own paths (a path argument of the command or a file below
one, or below the working directory, where the default outputs go) - print one line
``wheel-rail-adhesion: error: <message>`` to stderr and exit with status 2. Anything else
is a bug and keeps its traceback (status 1).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import NoReturn

PROG = "wheel-rail-adhesion"
EXIT_USAGE = 2
"""Exit status of user errors (as argparse's)."""

COMMANDS: tuple[str, ...] = (
    "curves",
    "replay",
    "simulate",
    "analyze",
    "tune",
    "evaluate",
    "wsp-demo",
)
"""Every command: ``wheel_rail_adhesion.cli.<name>`` implements ``<name>``."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``<prog>: error: <message>`` and exit status 2."""

    def error(self, message: str) -> NoReturn:
        _fail(message)


def _fail(message: str) -> NoReturn:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_USAGE)


def command_module(name: str) -> ModuleType:
    """The module implementing command ``name`` (one of :data:`COMMANDS`; a dash in the
    name is an underscore in the module's)."""
    return importlib.import_module(f"wheel_rail_adhesion.cli.{name.replace('-', '_')}")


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
    # one BLAS thread per process, set before numpy loads (a user's own setting wins): the
    # matrices here are small (a filter's few states, a fit's Jacobian of <= 15 columns),
    # where BLAS threads cost more than they give, and the commands that can use both cores
    # run worker processes of their own (which inherit the setting)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from wheel_rail_adhesion.errors import AdhesionError

    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser(_command_of(argv)).parse_args(argv)
        try:
            return int(args.run(args))
        except AdhesionError as exc:
            _fail(str(exc) or type(exc).__name__)
        except OSError as exc:
            if not _on_user_path(exc, _user_paths(args)):
                raise
            _fail(str(exc) or type(exc).__name__)
    except SystemExit as exc:  # argparse's --help / errors and _fail
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE


def console_script() -> int:
    """The ``wheel-rail-adhesion`` executable (and ``python -m wheel_rail_adhesion``):
    :func:`main`, and the process then exits without the garbage collections of the
    interpreter's shutdown (:func:`gc.freeze`). With numpy, scipy, numba and matplotlib
    loaded those take ~0.3 s of every command, to free memory the exit frees anyway; what
    must happen at exit (files closed, atexit handlers, worker pools shut down) still does.
    Not for a caller that goes on, such as a test calling :func:`main`."""
    status = main()
    gc.freeze()
    return status


def _user_paths(args: argparse.Namespace) -> list[Path]:
    """The paths the user gave the command (its Path arguments) and the working directory."""
    given: list[Path] = [Path.cwd()]
    for value in vars(args).values():
        for item in value if isinstance(value, list | tuple) else (value,):
            if isinstance(item, Path):
                given.append(item)
    return [p.resolve() for p in given]


def _on_user_path(exc: OSError, paths: Sequence[Path]) -> bool:
    """True when ``exc`` names a file that is one of ``paths`` or lies below one."""
    for name in (exc.filename, exc.filename2):
        if name is None:
            continue
        try:
            path = Path(os.fsdecode(name)).resolve()
        except (TypeError, ValueError, OSError):
            continue
        if any(path == p or p in path.parents for p in paths):
            return True
    return False


if __name__ == "__main__":
    sys.exit(main())
