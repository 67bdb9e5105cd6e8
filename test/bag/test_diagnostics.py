"""/diagnostics names every reason the estimator can refuse a sample for, and every status."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from conftest import recording_samples, rig_of

from wheel_rail_adhesion.bag.diagnostics import (
    NODE_ERRORS,
    REJECTION_REASONS,
    DiagnosticsReporter,
    level_name,
)
from wheel_rail_adhesion.contract import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    DroppedMessage,
    EstimateStatus,
    NoEstimateReason,
    RejectionReason,
)
from wheel_rail_adhesion.estimation import plausibility
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, AxleStatus
from wheel_rail_adhesion.estimation.samples import Sample

RECORDING = "rig_dry_120kmh"
WARMUP = 3.0
"""Seconds [s] of the recording fed before the faulty samples (the filter is running)."""


def test_the_reported_reasons_are_the_enum() -> None:
    assert tuple(RejectionReason) == REJECTION_REASONS
    assert set(plausibility.REJECTION_REASONS) == set(RejectionReason)
    assert tuple(DroppedMessage) == NODE_ERRORS


def faulty_samples(last: dict[tuple[str, str | None], Sample]) -> dict[str, list[Sample]]:
    """One sample (or the two needed) of each rejection reason, just after the warm-up; the
    stale stamp last."""
    axle = rig_of(RECORDING).axles[0]
    wheel, speed = last[WHEEL_SPEED, axle], last[VEHICLE_SPEED, None]
    t = max(s.stamp for s in last.values())
    return {
        RejectionReason.NON_FINITE: [replace(wheel, stamp=t + 1e-4, value=math.nan)],
        RejectionReason.UNKNOWN_AXLE: [replace(wheel, stamp=t + 2e-4, axle="no_such_axle")],
        RejectionReason.UNKNOWN_CHANNEL: [Sample(t + 3e-4, "temperature", axle, 20.0)],
        RejectionReason.OUT_OF_ORDER: [replace(wheel, stamp=wheel.stamp - 1e-3)],
        RejectionReason.DUPLICATE_STAMP: [replace(speed, stamp=t + 4e-4)] * 2,
        RejectionReason.OUT_OF_RANGE: [replace(speed, stamp=t + 5e-4, value=1e4)],
        RejectionReason.REVERSE_MOTION: [replace(speed, stamp=t + 6e-4, value=-20.0)],
        RejectionReason.IMPLAUSIBLE_RATE: [replace(speed, stamp=t + 7e-4, value=speed.value + 5)],
        RejectionReason.FUTURE_STAMP: [replace(speed, stamp=t + 1000.0)],
        RejectionReason.STALE_STAMP: [replace(wheel, stamp=t - 100.0)],
    }


def test_every_rejection_reason_shows_on_diagnostics() -> None:
    """Each kind of faulty sample is refused under its own reason, and the next report
    names that reason with its count (ERROR level)."""
    rig = rig_of(RECORDING)
    estimator = AdhesionEstimator(rig, EstimatorConfig())
    reporter = DiagnosticsReporter("adhesion_estimator", rig.axles)
    samples = recording_samples(RECORDING)
    t0 = samples[0].stamp
    last: dict[tuple[str, str | None], Sample] = {}
    for s in samples:
        if s.stamp > t0 + WARMUP:
            break
        reporter.observe(estimator.add(s))
        last[s.channel, s.axle] = s
    reporter.report(s.stamp, counters=estimator.counters)  # the warm-up's report
    seen: dict[str, int] = {}
    for reason, faulty in faulty_samples(last).items():
        before = estimator.counters[reason]
        for sample in faulty:
            reporter.observe(estimator.add(sample))
        seen[reason] = estimator.counters[reason] - before
    assert all(seen.values()), {k: n for k, n in seen.items() if not n}

    # a wheel-speed spike: a 10 rad/s jump for one sample, inside the gate's range bound but
    # beyond what the wheelset balance allows in 2 ms (the measurement builder refuses it)
    axle = rig.axles[0]
    wheel, torque = last[WHEEL_SPEED, axle], last[BRAKE_TORQUE, axle]
    spikes = estimator.counters[RejectionReason.SPIKE]
    t = max(s.stamp for s in last.values()) + 1e-3
    for k, jump in enumerate((0.0, 10.0, 0.0)):
        for s in (
            replace(last[VEHICLE_SPEED, None], stamp=t + 0.002 * k),
            replace(torque, stamp=t + 0.002 * k),
            replace(wheel, stamp=t + 0.002 * k + 1e-4, value=wheel.value + jump),
        ):
            reporter.observe(estimator.add(s))
    for s in samples:  # the recording goes on: the aligner emits the spike
        if s.stamp > t + 0.01 and s.stamp < t + 0.2:
            reporter.observe(estimator.add(s))
    seen[RejectionReason.SPIKE] = estimator.counters[RejectionReason.SPIKE] - spikes
    assert set(seen) == set(RejectionReason)
    assert all(n > 0 for n in seen.values()), seen

    report = reporter.report(t + 0.2, counters=estimator.counters)
    (status,) = report.status
    assert level_name(status.level) == "ERROR"
    for reason, count in seen.items():
        assert f"{count} {reason}" in status.message, (reason, status.message)


@pytest.mark.parametrize("status", [s for s in EstimateStatus if s != EstimateStatus.OK])
def test_every_estimate_status_but_ok_warns(status: EstimateStatus) -> None:
    estimate = AdhesionEstimate(
        1.0, "a", 30.0, 0.01, 0.2, 0.3, 0.01, 0.008, 0.001, "rational", 1.0, status
    )
    reporter = DiagnosticsReporter("n", ["a"])
    reporter.observe([estimate])
    (msg,) = reporter.report(1.0, counters={}).status
    assert level_name(msg.level) == "WARN"
    assert msg.message.startswith(status.replace("_", " ") + ":")


@pytest.mark.parametrize("reason", list(NoEstimateReason))
def test_every_no_estimate_reason_is_reported(reason: NoEstimateReason) -> None:
    reporter = DiagnosticsReporter("n", ["a"])
    reporter.observe([AxleStatus(1.0, "a", reason, (WHEEL_SPEED,))])
    (msg,) = reporter.report(1.0, counters={}).status
    expected = "ERROR" if reason == NoEstimateReason.STALE else "WARN"
    assert level_name(msg.level) == expected
    assert reason in msg.message
