"""rclpy input messages to the estimator's samples, and back (the node's inputs; for tests
and benchmarks the inverse builders). The only place the input message packages are
imported: the offline replay reads the same fields from rosbags messages
(:mod:`wheel_rail_adhesion.bag.reader`) without ROS.

Inputs (docs/bag-format.md): ``wheel_speed`` and ``brake_torque`` are ``sensor_msgs/JointState``
(``velocity[i]`` [rad/s] and ``effort[i]`` [N m] for axle ``name[i]``), ``vehicle_speed``
is ``geometry_msgs/TwistStamped`` (``twist.linear.x`` [m/s]). Time is always
``header.stamp``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.cdr import CdrLayoutError, joint_state_fields, twist_linear_x
from wheel_rail_adhesion.bag.messages import stamp_parts
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    JOINT_STATE_FIELD,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
    seconds_of,
)

__all__ = [
    "INPUT_TYPES",
    "MessageError",
    "joint_state_message",
    "sample_from_twist",
    "samples_from_cdr",
    "samples_from_joint_state",
    "seconds_to_stamp",
    "twist_message",
]


INPUT_TYPES: dict[str, type[JointState] | type[TwistStamped]] = {
    WHEEL_SPEED: JointState,
    VEHICLE_SPEED: TwistStamped,
    BRAKE_TORQUE: JointState,
}
"""The rclpy message class of each input channel (docs/bag-format.md)."""


def seconds_to_stamp(seconds: float) -> Time:
    """Float seconds as ``builtin_interfaces/Time`` (nearest nanosecond).

    A float holds an epoch time to about 0.2 us, so ``seconds -> Time -> seconds`` agrees to
    that, not to the nanosecond.
    """
    sec, nanosec = stamp_parts(seconds)
    return Time(sec=sec, nanosec=nanosec)


def samples_from_joint_state(msg: JointState, channel: str) -> list[Sample]:
    """The per-axle samples of a ``wheel_speed`` or ``brake_torque`` JointState.

    One sample per ``name[i]``, valued ``velocity[i]`` (wheel speed) or ``effort[i]`` (brake
    torque), stamped ``header.stamp``. Values are passed on as they are — NaN, negative
    speeds and unknown axle names are the estimator's to refuse and count — but a message
    whose arrays cannot be paired, or whose stamp was never set, raises
    :class:`MessageError`.
    """
    array = _joint_state_array(channel)
    stamp = msg.header.stamp
    return _joint_samples(stamp.sec, stamp.nanosec, msg.name, getattr(msg, array), channel)


def sample_from_twist(msg: TwistStamped) -> Sample:
    """The vehicle-speed sample V = ``twist.linear.x`` [m/s] of a TwistStamped (MessageError
    when its stamp was never set)."""
    stamp = msg.header.stamp
    return _twist_sample(stamp.sec, stamp.nanosec, msg.twist.linear.x)


def samples_from_cdr(raw: bytes, channel: str) -> list[Sample]:
    """The samples of one serialised input message of ``channel`` (what a raw subscription
    hands over): the same samples and the same MessageErrors as
    :func:`samples_from_joint_state` or :func:`sample_from_twist` of the message.

    The contract's fields are read straight from the CDR bytes (:mod:`~wheel_rail_adhesion.
    bag.cdr`, as the recording reader does), without a Python message object; bytes in any
    other layout are deserialised by rclpy, and bytes that are no such message at all raise
    :class:`MessageError`.
    """
    try:
        if channel == VEHICLE_SPEED:
            return [_twist_sample(*twist_linear_x(raw))]
        fields = joint_state_fields(raw, _joint_state_array(channel))
    except CdrLayoutError:
        message = _deserialized(raw, channel)
        if channel == VEHICLE_SPEED:
            return [sample_from_twist(message)]
        return samples_from_joint_state(message, channel)
    return _joint_samples(fields.sec, fields.nanosec, fields.names, fields.values, channel)


def _joint_state_array(channel: str) -> str:
    try:
        return JOINT_STATE_FIELD[channel]
    except KeyError:
        raise ValueError(
            f"channel {channel!r} is not carried by a JointState; "
            f"expected one of {', '.join(JOINT_STATE_FIELD)}"
        ) from None


def _deserialized(raw: bytes, channel: str) -> Any:
    message_type = INPUT_TYPES[channel]
    try:
        return deserialize_message(raw, message_type)
    except Exception as err:  # rclpy raises its own error types for bytes it cannot read
        raise MessageError(
            f"{channel}: {len(raw)} bytes are not a {message_type.__name__} ({err})"
        ) from None


def _joint_samples(
    sec: int, nanosec: int, names: Sequence[str], values: Sequence[float], channel: str
) -> list[Sample]:
    if len(names) == 0:
        raise MessageError(f"{channel}: JointState has no name[] entries")
    if len(values) != len(names):
        raise MessageError(
            f"{channel}: JointState has {len(names)} name[] but {len(values)} "
            f"{JOINT_STATE_FIELD[channel]}[] values"
        )
    stamp = _measurement_time(sec, nanosec, channel)
    return [
        Sample(stamp=stamp, channel=channel, axle=name, value=float(value))
        for name, value in zip(names, values, strict=True)
    ]


def _twist_sample(sec: int, nanosec: int, vehicle_speed: float) -> Sample:
    return Sample(
        stamp=_measurement_time(sec, nanosec, VEHICLE_SPEED),
        channel=VEHICLE_SPEED,
        axle=None,
        value=float(vehicle_speed),
    )


def _measurement_time(sec: int, nanosec: int, channel: str) -> float:
    """``header.stamp`` [s]; a zero stamp is a publisher that never set it, and would read
    as a backward jump of the data clock (which resets the estimator), so it is refused."""
    if sec == 0 and nanosec == 0:
        raise MessageError(f"{channel}: header.stamp is zero (not set by the publisher)")
    return seconds_of(sec, nanosec)


def joint_state_message(
    stamp: float, channel: str, values: Mapping[str, float], *, frame_id: str = ""
) -> JointState:
    """A JointState carrying ``values`` (axle name -> value) for ``channel`` at ``stamp``
    [s]; the inverse of :func:`samples_from_joint_state` (for tests and benchmarks)."""
    msg = JointState()
    msg.header.stamp = seconds_to_stamp(stamp)
    msg.header.frame_id = frame_id
    msg.name = list(values)
    setattr(msg, JOINT_STATE_FIELD[channel], [float(v) for v in values.values()])
    return msg


def twist_message(stamp: float, vehicle_speed: float, *, frame_id: str = "") -> TwistStamped:
    """A TwistStamped with ``twist.linear.x`` = V [m/s] at ``stamp`` [s]."""
    msg = TwistStamped()
    msg.header.stamp = seconds_to_stamp(stamp)
    msg.header.frame_id = frame_id
    msg.twist.linear.x = float(vehicle_speed)
    return msg
