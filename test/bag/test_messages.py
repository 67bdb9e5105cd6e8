"""Tests of ros_messages: inputs to samples and back, outputs to messages and back."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from conftest import BAGS, recording_samples
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.diagnostics import DiagnosticsReporter, diagnostics_message, level_name
from wheel_rail_adhesion.bag.messages import (
    estimate_message,
    estimates_from_message,
    limit_message,
    seconds_to_nanoseconds,
    serialize,
)
from wheel_rail_adhesion.bag.reader import ros2_typestore
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AxleStatus
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
    stamp_to_seconds,
)
from wheel_rail_adhesion.ros.conversion import (
    joint_state_message,
    sample_from_twist,
    samples_from_joint_state,
    seconds_to_stamp,
    twist_message,
)

ESTIMATE = AdhesionEstimate(
    stamp=1765500110.123456789,
    axle="wheelset_1",
    vehicle_speed=33.3,
    creepage=0.0123,
    adhesion=0.31,
    adhesion_limit=0.3812423281140841,
    adhesion_limit_std=0.009968497061739665,
    optimal_creepage=0.007671224919859823,
    optimal_creepage_std=0.00023603599476051872,
    friction_law="polach_exponential",
    law_probability=1.0,
    status="ok",
)


def joint_state(names: list[str], *, velocity=(), effort=(), sec=100, nanosec=5) -> JointState:
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.name = names
    msg.velocity = list(velocity)
    msg.effort = list(effort)
    return msg


# --- time ------------------------------------------------------------------------------


@pytest.mark.parametrize("seconds", [0.0, 1.5, 1765500102.0052278, 1765500131.9999999999])
def test_stamp_round_trip(seconds: float) -> None:
    stamp = seconds_to_stamp(seconds)
    assert 0 <= stamp.nanosec < 1_000_000_000
    assert stamp_to_seconds(stamp) == pytest.approx(seconds, abs=5e-7)  # float epoch: ~0.2 us
    assert seconds_to_stamp(stamp_to_seconds(stamp)).sec == stamp.sec


def test_stamp_carries_into_the_second() -> None:
    stamp = seconds_to_stamp(41.9999999999)
    assert (stamp.sec, stamp.nanosec) == (42, 0)
    assert seconds_to_nanoseconds(2.5) == 2_500_000_000


@pytest.mark.parametrize("bad", [math.nan, math.inf, -1.0])
def test_stamp_refuses_what_a_time_cannot_hold(bad: float) -> None:
    with pytest.raises(ValueError, match="cannot stamp"):
        seconds_to_stamp(bad)


# --- inputs ----------------------------------------------------------------------------


def test_wheel_speed_joint_state_gives_one_sample_per_axle() -> None:
    msg = joint_state(["wheelset_1", "wheelset_2"], velocity=[72.5, 71.0])
    samples = samples_from_joint_state(msg, WHEEL_SPEED)
    stamp = 100 + 5e-9
    assert samples == [
        Sample(stamp, WHEEL_SPEED, "wheelset_1", 72.5),
        Sample(stamp, WHEEL_SPEED, "wheelset_2", 71.0),
    ]


def test_brake_torque_comes_from_effort() -> None:
    msg = joint_state(["wheelset_1"], velocity=[1.0], effort=[5200.0])
    assert samples_from_joint_state(msg, BRAKE_TORQUE) == [
        Sample(100 + 5e-9, BRAKE_TORQUE, "wheelset_1", 5200.0)
    ]


def test_nan_and_negative_values_are_passed_on_for_the_estimator_to_count() -> None:
    msg = joint_state(["wheelset_1", "wheelset_2"], velocity=[math.nan, -3.0])
    values = [s.value for s in samples_from_joint_state(msg, WHEEL_SPEED)]
    assert math.isnan(values[0]) and values[1] == -3.0


@pytest.mark.parametrize(
    ("msg", "channel", "reason"),
    [
        (joint_state([], velocity=[]), WHEEL_SPEED, "no name"),
        (joint_state(["a", "b"], velocity=[1.0]), WHEEL_SPEED, "2 name.* but 1 velocity"),
        (joint_state(["a"], velocity=[1.0]), BRAKE_TORQUE, "1 name.* but 0 effort"),
        (joint_state(["a"], velocity=[1.0, 2.0]), WHEEL_SPEED, "1 name.* but 2 velocity"),
    ],
)
def test_malformed_joint_state_raises_a_one_line_message_error(
    msg: JointState, channel: str, reason: str
) -> None:
    with pytest.raises(MessageError, match=reason) as info:
        samples_from_joint_state(msg, channel)
    assert isinstance(info.value, ValueError)
    assert "\n" not in str(info.value) and str(info.value).startswith(channel)


def test_unset_stamps_are_refused() -> None:
    with pytest.raises(MessageError, match=r"wheel_speed: header\.stamp is zero"):
        samples_from_joint_state(joint_state(["a"], velocity=[1.0], sec=0, nanosec=0), WHEEL_SPEED)
    with pytest.raises(MessageError, match=r"vehicle_speed: header\.stamp is zero"):
        sample_from_twist(TwistStamped())


def test_joint_state_of_the_vehicle_speed_channel_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="not carried by a JointState") as info:
        samples_from_joint_state(joint_state(["a"], velocity=[1.0]), VEHICLE_SPEED)
    assert not isinstance(info.value, MessageError)


def test_twist_gives_the_vehicle_speed() -> None:
    msg = TwistStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 250_000_000
    msg.twist.linear.x = 33.3
    assert sample_from_twist(msg) == Sample(7.25, VEHICLE_SPEED, None, 33.3)


def test_input_builders_invert_the_converters() -> None:
    msg = joint_state_message(12.5, BRAKE_TORQUE, {"wheelset_1": 100.0, "wheelset_2": -4.0})
    assert [(s.axle, s.value, s.stamp) for s in samples_from_joint_state(msg, BRAKE_TORQUE)] == [
        ("wheelset_1", 100.0, 12.5),
        ("wheelset_2", -4.0, 12.5),
    ]
    assert sample_from_twist(twist_message(3.0, 20.0)) == Sample(3.0, VEHICLE_SPEED, None, 20.0)


def test_recorded_messages_give_exactly_the_recording_readers_samples() -> None:
    """The node (rclpy messages, ros_messages) and the replay (rosbags, recording.py) turn
    the same bytes into bit-identical samples: same stamps, values, order."""
    types = {
        "/wheel_speed": JointState,
        "/brake_torque": JointState,
        "/vehicle_speed": TwistStamped,
    }
    live: list[Sample] = []
    with Reader(BAGS / "rig_dry_120kmh") as reader:
        for connection, _, raw in reader.messages():
            msg = deserialize_message(raw, types[connection.topic])
            if connection.topic == "/vehicle_speed":
                live.append(sample_from_twist(msg))
            else:
                live.extend(samples_from_joint_state(msg, connection.topic.lstrip("/")))
    live.sort(key=lambda s: s.stamp)
    assert tuple(live) == recording_samples("rig_dry_120kmh")


# --- outputs ---------------------------------------------------------------------------


def test_limit_message_is_what_a_controller_reads_in_one_line() -> None:
    """A controller subscribes with rclpy: what it receives is the published bytes."""
    msg = deserialize_message(serialize(limit_message(ESTIMATE)), Vector3Stamped)
    mu_max = msg.vector.x
    assert mu_max == ESTIMATE.adhesion_limit
    assert msg.vector.y == ESTIMATE.adhesion_limit_std
    assert msg.vector.z == ESTIMATE.optimal_creepage
    assert msg.header.frame_id == "wheelset_1"
    assert stamp_to_seconds(msg.header.stamp) == pytest.approx(ESTIMATE.stamp, abs=5e-7)


def test_output_bytes_are_the_cdr_rclpy_writes_and_always_the_same() -> None:
    """Same layout as rclpy's serialiser (same length, same message after a round trip
    through rclpy), but deterministic: rclpy leaves the padding bytes uninitialised."""
    raw = serialize(limit_message(ESTIMATE))
    assert raw == serialize(limit_message(ESTIMATE))
    decoded = deserialize_message(raw, Vector3Stamped)
    assert decoded.vector.x == ESTIMATE.adhesion_limit
    assert decoded.header.frame_id == "wheelset_1"
    by_rclpy = serialize_message(decoded)
    assert len(by_rclpy) == len(raw)
    again = ros2_typestore().deserialize_cdr(by_rclpy, "geometry_msgs/msg/Vector3Stamped")
    assert again == limit_message(ESTIMATE)
    full = serialize(estimate_message(ESTIMATE))
    assert len(serialize_message(deserialize_message(full, DiagnosticArray))) == len(full)


@pytest.mark.parametrize("status", ["ok", "not_excited", "low_confidence"])
def test_estimate_message_round_trips_every_field_exactly(status: str) -> None:
    estimate = replace(ESTIMATE, status=status)
    msg = deserialize_message(serialize(estimate_message(estimate)), DiagnosticArray)
    (entry,) = msg.status
    assert entry.name == "wheelset_1"
    assert entry.hardware_id == "polach_exponential"
    assert entry.message == status
    expected = DiagnosticStatus.OK if status == "ok" else DiagnosticStatus.WARN
    assert entry.level == expected
    assert estimates_from_message(msg) == [estimate]


def test_estimate_message_with_a_missing_field_is_refused() -> None:
    msg = estimate_message(ESTIMATE)
    msg.status[0].values = [kv for kv in msg.status[0].values if kv.key != "creepage"]
    with pytest.raises(MessageError, match="creepage"):
        estimates_from_message(msg)


# --- diagnostics -----------------------------------------------------------------------


def statuses(msg: DiagnosticArray) -> dict[str, tuple[str, str, dict[str, str]]]:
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
    msg = deserialize_message(serialize(estimate_message(changed)), DiagnosticArray)
    assert estimates_from_message(msg) == [changed]
    older = estimate_message(ESTIMATE)  # a writer from before the field: still readable
    older.status[0].values = [kv for kv in older.status[0].values if kv.key != "surface_change"]
    assert estimates_from_message(older) == [ESTIMATE]
    garbled = estimate_message(ESTIMATE)
    next(kv for kv in garbled.status[0].values if kv.key == "surface_change").value = "maybe"
    with pytest.raises(MessageError, match="expected True or False"):
        estimates_from_message(garbled)

    reporter = DiagnosticsReporter("adhesion_estimator", ["wheelset_1", "wheelset_2"])
    reporter.observe([changed, replace(ESTIMATE, axle="wheelset_2")])
    got = statuses(reporter.report(1.0, counters={"surface_changes": 1}))
    assert got["wheelset_1"][0] == "WARN" and "surface change detected (1x" in got["wheelset_1"][1]
    assert got["wheelset_1"][2]["surface_changes"] == "1"
    assert got["wheelset_2"][0] == "OK"
    reporter.observe([ESTIMATE])
    assert statuses(reporter.report(2.0, counters={}))["wheelset_1"][0] == "OK"
