"""The worker processes of an analysis, their start begun before the analysis is imported.

An analysis scores a round's candidate effects side by side and draws its plots on worker
processes. Each worker needs the fits, the estimator and their libraries (~1 s of
imports). Spawned one by one, every worker would import them anew while the main process
imports them too, on a machine of two cores. So the workers are forked from a forkserver
that imports them once (:func:`multiprocessing.set_forkserver_preload`), started the
moment the command starts, while the main process imports the same modules side by side.

Forked from the server, not from the main process: the main process runs threads (the
pool's own, numba's), and a fork of a process whose threads hold a lock can deadlock; the
server runs none.

Imports nothing heavy itself, so that a command can call it first.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import TypeVar

T = TypeVar("T")

WORKERS = 2
"""Worker processes of an analysis (this machine's cores; the main process mostly waits)."""

PRELOAD = ("__main__", "wheel_rail_adhesion.analysis.report", "matplotlib.figure")
"""What the forkserver imports before it forks a worker: the command's main module (a
worker runs it again, guarded, as ``__mp_main__``), the analysis with all it imports, and
matplotlib's figures, so that the plots the workers draw last need not import them then
(the server still finishes before the main process, which imports more)."""


def start_workers(count: int = WORKERS) -> ProcessPoolExecutor:
    """A pool of ``count`` worker processes whose server is importing :data:`PRELOAD`
    while the caller goes on.

    The pool forks a worker from the server when a task finds none idle; the first waits
    until the server has imported everything, the others take milliseconds. A server that
    already runs (a second analysis in one process) is used as it is.
    """
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(PRELOAD))
    multiprocessing.forkserver.ensure_running()
    return ProcessPoolExecutor(count, mp_context=context)


def submit(
    executor: Executor | None, fn: Callable[..., T], *args: object, **kwargs: object
) -> Future[T]:
    """``fn(*args, **kwargs)`` on ``executor``, or here and now when there is none."""
    if executor is not None:
        return executor.submit(fn, *args, **kwargs)
    done: Future[T] = Future()
    done.set_result(fn(*args, **kwargs))
    return done
