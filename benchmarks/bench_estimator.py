"""Benchmark of the estimator alone on the bundled recordings (issue 3).

Samples are read from the bags first; only ``AdhesionEstimator.add`` is timed, on one core,
after one untimed warm-up run; each figure is the median of REPEATS runs.
Targets: single law >= 100x real time, ``auto`` >= 25x, p99 time per update <= 1 ms
(an update = one ``add`` call that completes an estimate: measurement, filter update(s) and
the unscented limit). Prints a table; exits 1 when a target is missed.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
)

BAGS = Path(__file__).resolve().parent.parent / "bags"
RECORDINGS = ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
TARGET_REAL_TIME = {"polach_exponential": 100.0, "auto": 25.0}
TARGET_P99_UPDATE = 1e-3  # [s]
REPEATS = 3


def run(name: str, law: str) -> tuple[float, np.ndarray]:
    """Real-time factor and the times of updates that produced an estimate [s]."""
    recording = open_recording(BAGS / name)
    samples = list(recording.samples())
    rig = RigParameters.from_file(BAGS / name / "rig.yaml")
    estimator = AdhesionEstimator(rig, EstimatorConfig(friction_law=law))
    update_times = []
    clock = time.perf_counter
    start = clock()
    for sample in samples:
        t0 = clock()
        out = estimator.add(sample)
        if any(isinstance(o, AdhesionEstimate) for o in out):
            update_times.append(clock() - t0)
    elapsed = clock() - start
    duration = samples[-1].stamp - samples[0].stamp
    return duration / elapsed, np.array(update_times)


def measure(name: str, law: str) -> tuple[float, np.ndarray]:
    """Median real-time factor of REPEATS runs, and the update times of the median run."""
    runs = sorted((run(name, law) for _ in range(REPEATS)), key=lambda r: r[0])
    return runs[len(runs) // 2]


def main() -> int:
    run(RECORDINGS[0], "polach_exponential")  # warm-up: imports, caches, allocator
    failed = False
    print(
        f"{'recording':24s} {'law':20s} {'x real time':>12s} {'p50 [ms]':>9s} "
        f"{'p99 [ms]':>9s}  verdict"
    )
    for law, target in TARGET_REAL_TIME.items():
        for name in RECORDINGS:
            factor, times = measure(name, law)
            p50, p99 = np.percentile(times, [50, 99])
            ok = factor >= target and p99 <= TARGET_P99_UPDATE
            failed |= not ok
            print(
                f"{name:24s} {law:20s} {factor:12.0f} {p50 * 1e3:9.3f} {p99 * 1e3:9.3f}  "
                f"{'ok' if ok else 'MISSED'} (target >= {target:.0f}x, p99 <= 1 ms)"
            )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
