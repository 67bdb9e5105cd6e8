"""Tests of ros_messages: inputs to samples and back, outputs to messages and back."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import BAGS, recording_samples
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

from wheel_rail_adhesion.bag.diagnostics import DiagnosticsReporter, diagnostics_message, level_name
from wheel_rail_adhesion.bag.messages import (
    ESTIMATE_STATUS,
    ESTIMATE_TYPE,
    MSGS_PACKAGE,
    DiagnosticStatus,
    KeyValue,
    estimate_message,
    estimates_from_message,
    interface_definition,
    limit_message,
    output_header,
    output_typestore,
    seconds_to_nanoseconds,
    serialize,
)
from wheel_rail_adhesion.bag.messages import DiagnosticArray as StoreDiagnosticArray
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


# --- the typed estimate ---------------------------------------------------------------


@pytest.mark.parametrize("status", sorted(ESTIMATE_STATUS))
def test_estimate_message_round_trips_every_field_exactly(status: str) -> None:
    """What an rclpy subscriber of adhesion_estimate receives: every field typed."""
    estimate = replace(ESTIMATE, status=status, surface_change=True, creepage_offset=-0.0021)
    msg = deserialize_message(serialize(estimate_message(estimate)), AdhesionEstimateMsg)
    assert msg.axle == msg.header.frame_id == "wheelset_1"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1765500110, 123456717)
    assert msg.adhesion_limit == ESTIMATE.adhesion_limit
    assert msg.optimal_creepage_std == ESTIMATE.optimal_creepage_std
    assert msg.friction_law == "polach_exponential" and msg.law_probability == 1.0
    assert msg.status == getattr(AdhesionEstimateMsg, f"STATUS_{status.upper()}")
    assert msg.creepage_offset == -0.0021 and msg.surface_change is True
    assert (list(msg.effects), list(msg.calibration_names), len(msg.calibration_values)) == (
        [],
        [],
        0,
    )
    assert estimates_from_message(msg) == [estimate]


def test_the_status_constants_are_the_built_packages() -> None:
    assert ESTIMATE_STATUS == {
        "ok": AdhesionEstimateMsg.STATUS_OK,
        "not_excited": AdhesionEstimateMsg.STATUS_NOT_EXCITED,
        "low_confidence": AdhesionEstimateMsg.STATUS_LOW_CONFIDENCE,
        "model_mismatch": AdhesionEstimateMsg.STATUS_MODEL_MISMATCH,
    }
    assert len(set(ESTIMATE_STATUS.values())) == 4


def test_every_field_of_the_estimate_is_a_field_of_the_message() -> None:
    """A field added to AdhesionEstimate must be added to AdhesionEstimate.msg too (stamp
    and axle travel in the header as well)."""
    message_fields = set(AdhesionEstimateMsg.get_fields_and_field_types())
    missing = {f.name for f in fields(AdhesionEstimate)} - {"stamp"} - message_fields
    assert not missing, f"AdhesionEstimate.msg lacks {sorted(missing)}"


def test_the_typestore_definition_hashes_like_the_built_package() -> None:
    """rosbags registers the type from the .msg text; its RIHS01 hash (what the output bag
    stores and DDS matches on) equals the one rosidl generated when the package was built."""
    built = Path(sys.prefix, "share", MSGS_PACKAGE, "msg", "AdhesionEstimate.json")
    type_hashes = json.loads(built.read_text())["type_hashes"]
    expected = next(h["hash_string"] for h in type_hashes if h["type_name"] == ESTIMATE_TYPE)
    assert output_typestore().hash_rihs01(ESTIMATE_TYPE) == expected
    assert interface_definition("AdhesionEstimate").read_text() == (
        built.with_suffix(".msg").read_text()
    )


def test_calibration_arrays_serialise_like_rclpy() -> None:
    """The number array decodes in rclpy, and rclpy's own bytes of it decode in rosbags."""
    msg = estimate_message(ESTIMATE)
    msg.effects, msg.calibration_names = ["thermal"], ["wheel_speed_delay"]
    msg.calibration_values = np.array([0.012])
    decoded = deserialize_message(serialize(msg), AdhesionEstimateMsg)
    assert (list(decoded.effects), list(decoded.calibration_values)) == (["thermal"], [0.012])
    again = output_typestore().deserialize_cdr(serialize_message(decoded), ESTIMATE_TYPE)
    assert list(again.calibration_values) == [0.012] and again.axle == "wheelset_1"


def test_a_status_without_a_constant_is_refused_both_ways() -> None:
    with pytest.raises(ValueError, match="'wobbly' has no"):
        estimate_message(replace(ESTIMATE, status="wobbly"))
    msg = estimate_message(ESTIMATE)
    msg.status = 200
    with pytest.raises(MessageError, match="unknown status 200"):
        estimates_from_message(msg)


def key_value_estimate(estimate: AdhesionEstimate, drop: str = "") -> DiagnosticArray:
    """An estimate in the DiagnosticArray form of bags recorded before the typed message:
    one status, a KeyValue per field (floats with repr), ``drop`` left out."""
    values = [
        KeyValue(key=f.name, value=repr(v) if isinstance(v, float) else str(v))
        for f in fields(AdhesionEstimate)
        if f.name != drop and not isinstance(v := getattr(estimate, f.name), tuple)
    ]
    status = DiagnosticStatus(
        level=DiagnosticStatus.OK, name=estimate.axle, message="", hardware_id="", values=values
    )
    return StoreDiagnosticArray(header=output_header(estimate.stamp), status=[status])


def test_key_value_estimates_of_older_bags_still_read() -> None:
    changed = replace(ESTIMATE, surface_change=True)
    raw = serialize(key_value_estimate(changed))
    assert estimates_from_message(deserialize_message(raw, DiagnosticArray)) == [changed]
    older = key_value_estimate(ESTIMATE, drop="surface_change")  # before the field existed
    assert estimates_from_message(older) == [ESTIMATE]
    with pytest.raises(MessageError, match="creepage"):
        estimates_from_message(key_value_estimate(ESTIMATE, drop="creepage"))
    garbled = key_value_estimate(ESTIMATE)
    next(kv for kv in garbled.status[0].values if kv.key == "surface_change").value = "maybe"
    with pytest.raises(MessageError, match="expected True or False"):
        estimates_from_message(garbled)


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
