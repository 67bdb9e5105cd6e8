"""The estimator's outputs as ROS messages: built once, serialised once, the same bytes for
the live node (:mod:`wheel_rail_adhesion.ros.node`) and the offline replay
(:mod:`wheel_rail_adhesion.replay.run`).

Outputs are built as message objects of rosbags' ROS 2 Jazzy typestore (plain dataclasses
with the ROS field names) and turned into CDR bytes once, by :func:`serialize`: the node
publishes those bytes (rclpy's ``Publisher.publish`` takes a serialised message) and the
replay writes them into its bag. Building and serialising both messages of an estimate
this way takes ~33 us against ~46 us with rclpy messages, and the serialiser zeroes the
CDR padding, which rclpy's leaves uninitialised — so the same estimate always gives the
same bytes. No rclpy import: the replay runs without a ROS installation (the rclpy input
conversion is :mod:`wheel_rail_adhesion.ros.conversion`).

- ``adhesion_limit`` (``geometry_msgs/Vector3Stamped``), what a controller consumes in one
  line, ``mu_max = msg.vector.x``: x = adhesion limit mu_max [-], y = its standard deviation
  [-], z = the optimal creepage s_opt [-]; ``header.frame_id`` names the axle.
- ``adhesion_estimate`` (``diagnostic_msgs/DiagnosticArray``): every field of the estimate
  as key/value pairs, one status per estimate.
- ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``): one status per axle saying exactly
  what is wrong (:mod:`wheel_rail_adhesion.bag.diagnostics`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import MISSING, fields
from typing import Any

from wheel_rail_adhesion.bag.writer import ros2_typestore
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED

LIMIT_TOPIC = "adhesion_limit"
"""Topic of the :func:`limit_message` outputs (relative: remappable, namespaced)."""
ESTIMATE_TOPIC = "adhesion_estimate"
"""Topic of the :func:`estimate_message` outputs (relative)."""
DIAGNOSTICS_TOPIC = "/diagnostics"
"""The ROS-wide diagnostics topic (absolute, as diagnostic_aggregator expects)."""
INPUT_TOPICS: Mapping[str, str] = {c: c for c in (WHEEL_SPEED, VEHICLE_SPEED, BRAKE_TORQUE)}
"""Input topic of each channel: relative names equal to the channel, so they are remappable."""

LIMIT_TYPE = "geometry_msgs/msg/Vector3Stamped"
DIAGNOSTIC_ARRAY_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
OUTPUT_TYPES: Mapping[str, str] = {
    LIMIT_TOPIC: LIMIT_TYPE,
    ESTIMATE_TOPIC: DIAGNOSTIC_ARRAY_TYPE,
    DIAGNOSTICS_TOPIC: DIAGNOSTIC_ARRAY_TYPE,
}
"""Message type (rosbag2 spelling) of each output topic."""

_NANO = 1_000_000_000

_STORE = ros2_typestore()
_TYPES = _STORE.types
_Time = _TYPES["builtin_interfaces/msg/Time"]
_Header = _TYPES["std_msgs/msg/Header"]
_Vector3 = _TYPES["geometry_msgs/msg/Vector3"]
Vector3Stamped = _TYPES[LIMIT_TYPE]
"""Output message classes (rosbags typestore dataclasses, see the module docstring)."""
DiagnosticArray = _TYPES[DIAGNOSTIC_ARRAY_TYPE]
DiagnosticStatus = _TYPES["diagnostic_msgs/msg/DiagnosticStatus"]
KeyValue = _TYPES["diagnostic_msgs/msg/KeyValue"]


# --- time ------------------------------------------------------------------------------


def seconds_to_nanoseconds(seconds: float) -> int:
    """Float seconds as integer nanoseconds (a bag's receive time)."""
    sec, nanosec = stamp_parts(seconds)
    return sec * _NANO + nanosec


def stamp_parts(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of float seconds, nearest nanosecond; ValueError below 0 or NaN."""
    if not math.isfinite(seconds) or seconds < 0.0:
        raise ValueError(f"cannot stamp a message with time {seconds!r} s")
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * _NANO)  # seconds - sec is exact (Sterbenz)
    if nanosec >= _NANO:
        sec, nanosec = sec + 1, nanosec - _NANO
    return int(sec), int(nanosec)


def output_header(seconds: float, frame_id: str = "") -> Any:
    """An output message's std_msgs/Header at ``seconds`` [s]."""
    sec, nanosec = stamp_parts(seconds)
    return _Header(stamp=_Time(sec=sec, nanosec=nanosec), frame_id=frame_id)


# --- outputs ---------------------------------------------------------------------------


def serialize(message: Any) -> bytes:
    """CDR bytes (little endian, as ROS 2 sends them) of an output message of this module:
    what the node publishes and the replay writes."""
    return bytes(_STORE.serialize_cdr(message, message.__msgtype__))


def limit_message(estimate: AdhesionEstimate) -> Vector3Stamped:
    """The adhesion limit in one :data:`Vector3Stamped`: ``vector.x`` = mu_max [-],
    ``vector.y`` = its std [-], ``vector.z`` = optimal creepage s_opt [-];
    ``header.stamp`` = the estimate's stamp on the sensor clock, ``header.frame_id`` = the
    axle."""
    return Vector3Stamped(
        header=output_header(estimate.stamp, estimate.axle),
        vector=_Vector3(
            x=float(estimate.adhesion_limit),
            y=float(estimate.adhesion_limit_std),
            z=float(estimate.optimal_creepage),
        ),
    )


_ESTIMATE_FIELDS = tuple(fields(AdhesionEstimate))
_ESTIMATE_STATUS_LEVEL = {"ok": DiagnosticStatus.OK}


def estimate_message(estimate: AdhesionEstimate) -> DiagnosticArray:
    """The full estimate in one :data:`DiagnosticArray`: one DiagnosticStatus with
    ``name`` = axle, ``hardware_id`` = friction law, ``message`` = estimate status and a
    KeyValue for every field of :class:`AdhesionEstimate` (floats written with ``repr``, so
    they read back exactly). The level is OK for status 'ok', WARN otherwise."""
    values = [
        KeyValue(key=f.name, value=_format(getattr(estimate, f.name))) for f in _ESTIMATE_FIELDS
    ]
    status = DiagnosticStatus(
        level=_ESTIMATE_STATUS_LEVEL.get(estimate.status, DiagnosticStatus.WARN),
        name=estimate.axle,
        message=estimate.status,
        hardware_id=estimate.friction_law,
        values=values,
    )
    return DiagnosticArray(header=output_header(estimate.stamp), status=[status])


def output_messages(estimate: AdhesionEstimate) -> tuple[tuple[str, bytes], ...]:
    """(topic, CDR bytes) of both messages one estimate is published as: what the node
    publishes and the replay writes, in that order."""
    return (
        (LIMIT_TOPIC, serialize(limit_message(estimate))),
        (ESTIMATE_TOPIC, serialize(estimate_message(estimate))),
    )


def estimates_from_message(msg: Any) -> list[AdhesionEstimate]:
    """The estimates of an ``adhesion_estimate`` message — :func:`estimate_message`'s, or
    the rclpy message a subscriber receives (same fields); MessageError when a field is
    missing."""
    out = []
    for status in msg.status:
        values = {kv.key: kv.value for kv in status.values}
        try:
            kwargs = {
                f.name: _parse(f.type, values[f.name])
                for f in _ESTIMATE_FIELDS
                if f.name in values or f.default is MISSING  # newer fields may be absent
            }
        except KeyError as err:
            raise MessageError(f"adhesion_estimate status {status.name!r}: no {err}") from None
        except ValueError as err:
            raise MessageError(f"adhesion_estimate status {status.name!r}: {err}") from None
        out.append(AdhesionEstimate(**kwargs))
    return out


def _format(value: object) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _parse(kind: str, text: str) -> object:
    """A field's value from its KeyValue text (the inverse of :func:`_format`)."""
    if kind == "float":
        return float(text)
    if kind == "bool":
        if text not in ("True", "False"):
            raise ValueError(f"expected True or False, got {text!r}")
        return text == "True"
    return text
