"""/diagnostics names every reason the estimator can refuse a sample for, and every status."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import pytest
from conftest import ESTIMATE, recording_samples, rig_of
from rclpy.serialization import deserialize_message
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

from wheel_rail_adhesion.bag.diagnostics import (
    NODE_ERRORS,
    REJECTION_REASONS,
    DiagnosticsReporter,
    diagnostics_message,
    level_name,
)
from wheel_rail_adhesion.bag.messages import (
    estimate_message,
    estimates_from_message,
    serialize,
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
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimator,
    EstimatorConfig,
)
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


# --- diagnostics_message and the reporter ---------------------------------------------


def statuses(msg: Any) -> dict[str, tuple[str, str, dict[str, str]]]:
    return {
        s.hardware_id: (level_name(s.level), s.message, {kv.key: kv.value for kv in s.values})
        for s in msg.status
    }


def test_diagnostics_levels_say_what_is_wrong_per_axle() -> None:
    latest = {
        "a": ESTIMATE,
        "b": replace(ESTIMATE, axle="b", status="not_excited"),
        "c": AxleStatus(1.0, "c", "standstill"),
        "d": AxleStatus(1.0, "d", "stale", (BRAKE_TORQUE,)),
        "e": None,
    }
    msg = diagnostics_message(
        5.0,
        node_name="adhesion_estimator",
        latest=latest,
        counters={"estimates": 10},
        rejected={},
        stale=[AxleStatus(5.0, "e", "stale", (WHEEL_SPEED,))],
    )
    got = statuses(msg)
    assert got["a"][0] == "OK" and got["a"][1].startswith("ok: mu_max 0.381")
    assert got["b"][0] == "WARN" and "not excited" in got["b"][1]
    assert got["c"][0] == "WARN" and "standstill" in got["c"][1]
    assert got["d"][0] == "ERROR" and "stale input: brake_torque" in got["d"][1]
    assert got["e"][0] == "ERROR" and "wheel_speed" in got["e"][1]
    assert got["a"][2]["estimates"] == "10"
    assert msg.status[0].name == "adhesion_estimator: a"


def test_reporter_reports_rejections_once_since_the_last_report() -> None:
    reporter = DiagnosticsReporter("adhesion_estimator", ["wheelset_1"])
    reporter.observe([ESTIMATE])
    counters = {"estimates": 5, "non_finite": 2, "malformed_message": 1}
    first = statuses(
        reporter.report(
            1.0,
            counters=counters,
            last_rejection="non_finite: wheel_speed wheelset_1",
            last_error="malformed_message: wheel_speed: JointState has 2 name[] but 1 velocity[]",
        )
    )["wheelset_1"]
    assert first[0] == "ERROR"
    assert "rejected 3 input(s) since last report (1 malformed_message, 2 non_finite)" in first[1]
    assert "last: non_finite: wheel_speed wheelset_1" in first[1]
    assert "2 name[] but 1 velocity[]" in first[1]
    assert first[2]["non_finite"] == "2" and first[2]["rejected_since_last_report"] == "3"
    second = statuses(reporter.report(2.0, counters=counters))["wheelset_1"]
    assert second[0] == "OK"
    third = statuses(reporter.report(3.0, counters=counters | {"resets": 1}))["wheelset_1"]
    assert third[0] == "WARN" and "reset 1 time" in third[1]


def test_input_errors_apply_to_every_axle() -> None:
    reporter = DiagnosticsReporter("n", ["a", "b"])
    msg = reporter.report(1.0, counters={}, input_errors=["no wheel_speed input for 2.0 s"])
    assert {v[0] for v in statuses(msg).values()} == {"ERROR"}


def test_a_change_of_surface_is_in_the_estimate_and_warned_once() -> None:
    changed = replace(ESTIMATE, surface_change=True)
    msg = deserialize_message(serialize(estimate_message(changed)), AdhesionEstimateMsg)
    assert msg.surface_change is True
    assert estimates_from_message(msg) == [changed]

    reporter = DiagnosticsReporter("adhesion_estimator", ["wheelset_1", "wheelset_2"])
    reporter.observe([changed, replace(ESTIMATE, axle="wheelset_2")])
    got = statuses(reporter.report(1.0, counters={"surface_changes": 1}))
    assert got["wheelset_1"][0] == "WARN" and "surface change detected (1x" in got["wheelset_1"][1]
    assert got["wheelset_1"][2]["surface_changes"] == "1"
    assert got["wheelset_2"][0] == "OK"
    reporter.observe([ESTIMATE])
    assert statuses(reporter.report(2.0, counters={}))["wheelset_1"][0] == "OK"
