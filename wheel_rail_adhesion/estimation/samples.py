"""The estimator's input: one sensor reading on the sensor clock.

The node (live topics) and the replay (a recorded bag) both turn messages into these
samples and feed the same :class:`~wheel_rail_adhesion.estimation.alignment.InputAligner`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

# the channels (the recording contract), re-exported for the estimator's users
from wheel_rail_adhesion.contract import (
    BRAKE_TORQUE,
    CHANNELS,
    JOINT_STATE_FIELD,
    VEHICLE_SPEED,
    WHEEL_SPEED,
)

__all__ = [
    "BRAKE_TORQUE",
    "CHANNELS",
    "JOINT_STATE_FIELD",
    "VEHICLE_SPEED",
    "WHEEL_SPEED",
    "Sample",
    "Stamp",
    "seconds_of",
    "stamp_to_seconds",
]


class Stamp(Protocol):
    """A ``builtin_interfaces/Time``: rclpy's, or the rosbags typestore's."""

    sec: int
    nanosec: int


def stamp_to_seconds(stamp: Stamp) -> float:
    """``builtin_interfaces/Time`` as float seconds: the one expression the node (rclpy
    messages) and the recording reader (rosbags messages) share, so live and recorded
    messages give bit-identical sample stamps."""
    return seconds_of(stamp.sec, stamp.nanosec)


def seconds_of(sec: int, nanosec: int) -> float:
    """A stamp's (sec, nanosec) as float seconds: :func:`stamp_to_seconds` of the fields,
    for stamps read from CDR bytes without a message object."""
    return sec + nanosec * 1e-9


@dataclass(frozen=True, slots=True)
class Sample:
    """A reading ``value`` of ``channel`` taken at ``stamp`` (header.stamp) [s].

    ``axle`` names the wheelset (JointState ``name[i]``); it is None for the vehicle speed.
    """

    stamp: float
    channel: str
    axle: str | None
    value: float
