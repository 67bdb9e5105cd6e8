"""The analysis' worker processes: forked from a server that has imported the analysis
before the first task, so no worker imports it again; and :func:`submit`, the one call for
work on a pool or here."""

from __future__ import annotations

import os
import sys

from wheel_rail_adhesion.analysis.workers import PRELOAD, start_workers, submit


def _imported() -> tuple[int, bool]:
    """(this process' id, everything the server preloads imported)."""
    return os.getpid(), all(name in sys.modules for name in PRELOAD[1:])


def test_workers_are_forked_with_the_analysis_already_imported() -> None:
    # this test module imports only the light workers module: the analysis in a worker's
    # sys.modules was imported by the server before the worker was forked
    pool = start_workers(2)
    try:
        seen = [pool.submit(_imported).result(timeout=120) for _ in range(4)]
    finally:
        pool.shutdown()
    assert all(pid != os.getpid() and report for pid, report in seen)


def test_submit_runs_on_the_executor_or_here_and_now() -> None:
    here = submit(None, os.getpid)
    assert here.done() and here.result() == os.getpid()
    pool = start_workers(1)
    try:
        there = submit(pool, os.getpid).result(timeout=120)
    finally:
        pool.shutdown()
    assert there != os.getpid()
