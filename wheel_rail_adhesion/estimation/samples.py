"""The estimator's input: one sensor reading on the sensor clock.

The node (live topics) and the replay (a recorded bag) both turn messages into these
samples and feed the same :class:`~wheel_rail_adhesion.estimation.alignment.InputAligner`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

WHEEL_SPEED = "wheel_speed"
"""Channel of the wheel angular speed omega [rad/s], positive forward, per axle."""
VEHICLE_SPEED = "vehicle_speed"
"""Channel of the vehicle (roller surface) speed V [m/s], positive forward, shared."""
BRAKE_TORQUE = "brake_torque"
"""Channel of the brake torque T_b [N m] on the wheelset, positive retards the wheel."""

CHANNELS = (WHEEL_SPEED, VEHICLE_SPEED, BRAKE_TORQUE)

JOINT_STATE_FIELD: Mapping[str, str] = {WHEEL_SPEED: "velocity", BRAKE_TORQUE: "effort"}
"""JointState array carrying each per-axle channel (bag-format.md)."""


class Stamp(Protocol):
    """A ``builtin_interfaces/Time``: rclpy's, or the rosbags typestore's."""

    sec: int
    nanosec: int


def stamp_to_seconds(stamp: Stamp) -> float:
    """``builtin_interfaces/Time`` as float seconds: the one expression the node (rclpy
    messages) and the recording reader (rosbags messages) share, so live and recorded
    messages give bit-identical sample stamps."""
    return stamp.sec + stamp.nanosec * 1e-9


@dataclass(frozen=True, slots=True)
class Sample:
    """A reading ``value`` of ``channel`` taken at ``stamp`` (header.stamp) [s].

    ``axle`` names the wheelset (JointState ``name[i]``); it is None for the vehicle speed.
    """

    stamp: float
    channel: str
    axle: str | None
    value: float
