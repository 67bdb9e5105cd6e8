"""The command line, one module per command (see :mod:`.main`).

Modules:
    main: the parser and the dispatch (``wheel-rail-adhesion``'s entry point).
    curves, replay, simulate, analyze, tune, evaluate, wsp_demo: one command each.

May import: the standard library when loaded; any subpackage inside a command's
``add_arguments`` and ``run`` (so ``--help`` loads none of them).
"""

__all__ = [
    "analyze",
    "curves",
    "evaluate",
    "main",
    "replay",
    "simulate",
    "tune",
    "wsp_demo",
]
