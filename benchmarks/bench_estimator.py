"""Benchmark of the estimator alone on the bundled recordings (issue 3).

Samples are read from the bags first; only ``AdhesionEstimator.add`` is timed, in CPU
time of this thread (the time the code ran, not the time other processes held the CPU),
after one untimed warm-up run; each figure is the median of REPEATS runs, the laws
alternating run by run. Targets (regression guards at about half this project's VM's
speed in its slow minutes, which its 10-30 % drift cannot cross): single law >=
TARGET_REAL_TIME x real time, ``auto`` >= 25x, p99 time per update <= 1 ms (an update =
one ``add`` call that completes an estimate: measurement, filter update(s) and the
unscented limit); and, side by side in the same run, ``auto`` (two filters and the
mixture) at most TARGET_AUTO_COST times the single law's time. ``--check``: one run of the
dry recording per law, the ratio judged alone (``make bench-check``). Prints a table;
exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from machine import machine_line

from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
)

BAGS = Path(__file__).resolve().parent.parent / "bags"
RECORDINGS = ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
TARGET_REAL_TIME = {"polach_exponential": 50.0, "auto": 25.0}  # measured 106-155x, 74-85x
TARGET_P99_UPDATE = 1e-3  # [s], measured 0.18-0.28 ms
TARGET_AUTO_COST = 3.0  # auto's time over the single law's, measured 1.4-1.9
REPEATS = 3


def run(name: str, law: str) -> tuple[float, np.ndarray]:
    """Real-time factor and the times of updates that produced an estimate [s]."""
    recording = open_recording(BAGS / name)
    samples = list(recording.samples())
    rig = RigParameters.from_file(BAGS / name / "rig.yaml")
    estimator = AdhesionEstimator(rig, EstimatorConfig(friction_law=law))
    update_times = []
    clock = time.thread_time
    start = clock()
    for sample in samples:
        t0 = clock()
        out = estimator.add(sample)
        if any(isinstance(o, AdhesionEstimate) for o in out):
            update_times.append(clock() - t0)
    elapsed = clock() - start
    duration = samples[-1].stamp - samples[0].stamp
    return duration / elapsed, np.array(update_times)


def measure(name: str, repeats: int) -> dict[str, tuple[float, np.ndarray]]:
    """Per law: the median real-time factor of ``repeats`` runs (laws alternating), and
    the update times of the median run."""
    runs: dict[str, list[tuple[float, np.ndarray]]] = {law: [] for law in TARGET_REAL_TIME}
    for _ in range(repeats):
        for law in TARGET_REAL_TIME:
            runs[law].append(run(name, law))
    return {law: sorted(r, key=lambda x: x[0])[len(r) // 2] for law, r in runs.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="the quick ratio check only")
    args = parser.parse_args(argv)
    names, repeats = (RECORDINGS[:1], 1) if args.check else (RECORDINGS, REPEATS)
    run(RECORDINGS[0], "polach_exponential")  # warm-up: imports, caches, allocator
    failed = False
    print(machine_line())
    print(
        f"{'recording':24s} {'law':20s} {'x real time':>12s} {'p50 [ms]':>9s} "
        f"{'p99 [ms]':>9s}  verdict"
    )
    for name in names:
        figures = measure(name, repeats)
        for law, (factor, times) in figures.items():
            p50, p99 = np.percentile(times, [50, 99])
            target = TARGET_REAL_TIME[law]
            if args.check:
                verdict = "(reported)"
            else:
                ok = factor >= target and p99 <= TARGET_P99_UPDATE
                failed |= not ok
                verdict = f"{'ok' if ok else 'MISSED'} (target >= {target:.0f}x, p99 <= 1 ms)"
            print(
                f"{name:24s} {law:20s} {factor:12.0f} {p50 * 1e3:9.3f} {p99 * 1e3:9.3f}  {verdict}"
            )
        cost = figures["polach_exponential"][0] / figures["auto"][0]
        ok = cost <= TARGET_AUTO_COST
        failed |= not ok
        print(
            f"{name:24s} {'auto / single, time':20s} {cost:12.2f} {'':9s} {'':9s}  "
            f"{'ok' if ok else 'MISSED'} (target <= {TARGET_AUTO_COST})"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
