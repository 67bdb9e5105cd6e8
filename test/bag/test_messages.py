"""bag/messages: the output messages, built and serialised once, and read back."""

from __future__ import annotations

import json
import sys
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ESTIMATE
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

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
    serialize,
)
from wheel_rail_adhesion.bag.messages import DiagnosticArray as StoreDiagnosticArray
from wheel_rail_adhesion.bag.reader import ros2_typestore
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import (
    stamp_to_seconds,
)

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
    estimate = replace(
        ESTIMATE,
        status=status,
        surface_change=True,
        creepage_offset=-0.0021,
        effects=("thermal", "cleaning"),
        calibration_names=("thermal_time_constant", "brake_torque_delay"),
        calibration_values=(2.5, 0.043),
    )
    msg = deserialize_message(serialize(estimate_message(estimate)), AdhesionEstimateMsg)
    assert msg.axle == msg.header.frame_id == "wheelset_1"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1765500110, 123456717)
    assert msg.adhesion_limit == ESTIMATE.adhesion_limit
    assert msg.optimal_creepage_std == ESTIMATE.optimal_creepage_std
    assert msg.friction_law == "polach_exponential" and msg.law_probability == 1.0
    assert msg.status == getattr(AdhesionEstimateMsg, f"STATUS_{status.upper()}")
    assert msg.creepage_offset == -0.0021 and msg.surface_change is True
    assert list(msg.effects) == ["thermal", "cleaning"]
    assert list(msg.calibration_names) == ["thermal_time_constant", "brake_torque_delay"]
    assert list(msg.calibration_values) == [2.5, 0.043]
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
