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

from collections.abc import Mapping

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.messages import stamp_parts
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.samples import (
    JOINT_STATE_FIELD,
    VEHICLE_SPEED,
    Sample,
    stamp_to_seconds,
)

__all__ = [
    "MessageError",
    "joint_state_message",
    "sample_from_twist",
    "samples_from_joint_state",
    "seconds_to_stamp",
    "twist_message",
]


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
    try:
        array = JOINT_STATE_FIELD[channel]
    except KeyError:
        raise ValueError(
            f"channel {channel!r} is not carried by a JointState; "
            f"expected one of {', '.join(JOINT_STATE_FIELD)}"
        ) from None
    names = msg.name
    values = getattr(msg, array)
    if len(names) == 0:
        raise MessageError(f"{channel}: JointState has no name[] entries")
    if len(values) != len(names):
        raise MessageError(
            f"{channel}: JointState has {len(names)} name[] but {len(values)} {array}[] values"
        )
    stamp = _measurement_time(msg, channel)
    return [
        Sample(stamp=stamp, channel=channel, axle=name, value=float(value))
        for name, value in zip(names, values, strict=True)
    ]


def sample_from_twist(msg: TwistStamped) -> Sample:
    """The vehicle-speed sample V = ``twist.linear.x`` [m/s] of a TwistStamped (MessageError
    when its stamp was never set)."""
    return Sample(
        stamp=_measurement_time(msg, VEHICLE_SPEED),
        channel=VEHICLE_SPEED,
        axle=None,
        value=float(msg.twist.linear.x),
    )


def _measurement_time(msg: JointState | TwistStamped, channel: str) -> float:
    """``header.stamp`` [s]; a zero stamp is a publisher that never set it, and would read
    as a backward jump of the data clock (which resets the estimator), so it is refused."""
    stamp = msg.header.stamp
    if stamp.sec == 0 and stamp.nanosec == 0:
        raise MessageError(f"{channel}: header.stamp is zero (not set by the publisher)")
    return stamp_to_seconds(stamp)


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
