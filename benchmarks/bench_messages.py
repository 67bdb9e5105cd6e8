"""Benchmark of the output serialiser: both messages of an estimate built and serialised
the project's way (rosbags typestore, ``bag.messages.output_messages``) against the same
two messages built as rclpy messages and serialised by rclpy.

The two are timed side by side, in alternating rounds in one run, so the VM's drift
moves both alike; the figure judged is the ratio of the medians (target: the project's
way no slower than rclpy's, the README's "~33 us against ~46 us"), the absolute times are
reported.

    .venv/bin/python benchmarks/bench_messages.py [--rounds 30]

Prints a table; exits 1 when the target is missed.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path

import numpy as np
from machine import machine_line

from wheel_rail_adhesion.bag.messages import output_messages
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
import claims  # the README's figures (test/claims.py)

TARGET_RATIO = 1.0
"""The project's serialiser time over rclpy's, at most."""
PER_ROUND = 200
"""Estimates serialised per timed round."""

ESTIMATE = AdhesionEstimate(
    1765500102.25, "wheelset_1", 33.3, 0.0081, 0.231, 0.2543, 0.0061, 0.0094, 0.0012,
    "polach_exponential", 1.0, "ok",
)  # fmt: skip


def rclpy_messages(estimate: AdhesionEstimate) -> tuple[bytes, bytes]:
    """The same two messages as rclpy messages, serialised by rclpy."""
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.serialization import serialize_message

    sec = int(estimate.stamp)
    stamp = Time(sec=sec, nanosec=round((estimate.stamp - sec) * 1e9))
    limit = Vector3Stamped()
    limit.header.stamp = stamp
    limit.header.frame_id = estimate.axle
    limit.vector.x = float(estimate.adhesion_limit)
    limit.vector.y = float(estimate.adhesion_limit_std)
    limit.vector.z = float(estimate.optimal_creepage)
    status = DiagnosticStatus(
        level=DiagnosticStatus.OK,
        name=estimate.axle,
        message=estimate.status,
        hardware_id=estimate.friction_law,
        values=[KeyValue(key=f.name, value=repr(getattr(estimate, f.name))) for f in FIELDS],
    )
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp
    return serialize_message(limit), serialize_message(array)


FIELDS = fields(AdhesionEstimate)


def round_time(build: Callable[[AdhesionEstimate], object]) -> float:
    """Seconds per estimate of ``build`` over PER_ROUND calls."""
    clock = time.perf_counter
    t0 = clock()
    for _ in range(PER_ROUND):
        build(ESTIMATE)
    return (clock() - t0) / PER_ROUND


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30, help="alternating rounds (30)")
    args = parser.parse_args(argv)
    for build in (output_messages, rclpy_messages):  # warm-up: imports, type support
        round_time(build)
    ours, theirs = [], []
    for _ in range(args.rounds):
        ours.append(round_time(output_messages))
        theirs.append(round_time(rclpy_messages))
    t_ours, t_rclpy = float(np.median(ours)), float(np.median(theirs))
    ratio = t_ours / t_rclpy
    ok = ratio <= TARGET_RATIO
    print(machine_line())
    print(f"{'benchmark':52s} {'measured':>12s}  {'target':12s} verdict")
    rows = [
        ("serialiser: both messages, rosbags typestore [us]", f"{t_ours * 1e6:.1f}", ""),
        ("serialiser: both messages, rclpy [us]", f"{t_rclpy * 1e6:.1f}", ""),
        (
            "serialiser: README figures, typestore / rclpy [us]",
            f"{claims.SERIALISER_US:.0f} / {claims.SERIALISER_RCLPY_US:.0f}",
            "",
        ),
    ]
    for name, measured, target in rows:
        print(f"{name:52s} {measured:>12s}  {target:12s}")
    verdict = "ok" if ok else "MISSED"
    print(
        f"{'serialiser: typestore / rclpy, side by side':52s} {ratio:12.2f}  "
        f"{'<= ' + format(TARGET_RATIO, '.2f'):12s} {verdict}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
