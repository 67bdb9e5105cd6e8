"""What the benchmarks print about the machine beside their figures: its load, and the CPU
time of two fixed reference workloads measured in the same run — a pure-Python loop, and
the small-array numpy calls the estimator's hot path is made of.

A figure read beside the references tells a slower machine from slower code: this VM's
speed drifts by more than its load shows (the README's benchmark table has the figures).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable

import numpy as np

LOOP_STEPS = 1_000_000
"""Iterations of the Python reference loop (an integer multiply-add each) [-]."""
NUMPY_CALLS = 20_000
"""Calls of the numpy reference (a 5x5 matrix-vector product and a 6-element exp) [-]."""


def _best(workload: Callable[[], None], repeats: int) -> float:
    """Best CPU time of this thread over ``repeats`` runs of ``workload`` [s]."""
    best = math.inf
    for _ in range(repeats):
        started = time.thread_time()
        workload()
        best = min(best, time.thread_time() - started)
    return best


def _loop() -> None:
    total = 0
    for i in range(LOOP_STEPS):
        total += i * i


def _numpy() -> None:
    matrix, vector, row = np.eye(5), np.ones(5), np.linspace(0.0, 1.0, 6)
    for _ in range(NUMPY_CALLS):
        matrix @ vector
        np.exp(row)


def machine_line(note: str = "") -> str:
    """``machine: load average ...; references ...`` (``note`` appended): the best CPU
    time of this thread over 3 runs of each reference."""
    loop = _best(_loop, 3)
    per_call = _best(_numpy, 3) / (2 * NUMPY_CALLS)
    return (
        f"machine: load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; "
        f"references: Python loop ({LOOP_STEPS:,} steps) {loop:.3f} s, "
        f"numpy small-array call {per_call * 1e6:.2f} us (CPU time){note}"
    )
