"""ros/conversion: rclpy input messages to samples and back, float seconds to stamps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import BAGS, recording_samples
from geometry_msgs.msg import TwistStamped
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.cdr import CdrLayoutError, joint_state_fields
from wheel_rail_adhesion.bag.messages import seconds_to_nanoseconds
from wheel_rail_adhesion.errors import MessageError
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
    samples_from_cdr,
    samples_from_joint_state,
    seconds_to_stamp,
    twist_message,
)


def joint_state(names: list[str], *, velocity=(), effort=(), sec=100, nanosec=5) -> JointState:
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.name = names
    msg.velocity = list(velocity)
    msg.effort = list(effort)
    return msg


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


def test_the_node_reads_the_recorded_bytes_into_exactly_the_readers_samples() -> None:
    """What the node's raw subscriptions hand over (CDR bytes) gives the samples the
    message path and the replay give, bit for bit."""
    channels = {"/wheel_speed": WHEEL_SPEED, "/brake_torque": BRAKE_TORQUE}
    live: list[Sample] = []
    with Reader(BAGS / "rig_wet_200kmh") as reader:
        for connection, _, raw in reader.messages():
            live.extend(samples_from_cdr(raw, channels.get(connection.topic, VEHICLE_SPEED)))
    live.sort(key=lambda s: s.stamp)
    assert tuple(live) == recording_samples("rig_wet_200kmh")


@pytest.mark.parametrize(
    ("msg", "channel", "reason"),
    [
        (joint_state([], velocity=[]), WHEEL_SPEED, "no name"),
        (joint_state(["a", "b"], velocity=[1.0]), WHEEL_SPEED, "2 name.* but 1 velocity"),
        (joint_state(["a"], effort=[]), BRAKE_TORQUE, "1 name.* but 0 effort"),
        (joint_state(["a"], velocity=[1.0], sec=0, nanosec=0), WHEEL_SPEED, "stamp is zero"),
        (TwistStamped(), VEHICLE_SPEED, "stamp is zero"),
    ],
)
def test_bytes_are_refused_for_what_the_message_is_refused(
    msg: JointState | TwistStamped, channel: str, reason: str
) -> None:
    with pytest.raises(MessageError, match=reason):
        samples_from_cdr(serialize_message(msg), channel)


def test_bytes_in_another_layout_go_through_rclpy_and_garbage_is_a_message_error() -> None:
    typestore = get_typestore(Stores.ROS2_JAZZY)
    types = typestore.types
    msg = types["sensor_msgs/msg/JointState"](
        header=types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=100, nanosec=5), frame_id=""
        ),
        name=["wheelset_1"],
        position=np.array([]),
        velocity=np.array([31.5]),
        effort=np.array([]),
    )
    big_endian = bytes(typestore.serialize_cdr(msg, msg.__msgtype__, little_endian=False))
    with pytest.raises(CdrLayoutError):  # not the layout cdr.py reads: rclpy decodes it
        joint_state_fields(big_endian, "velocity")
    assert samples_from_cdr(big_endian, WHEEL_SPEED) == [
        Sample(100 + 5e-9, WHEEL_SPEED, "wheelset_1", 31.5)
    ]
    truncated = serialize_message(joint_state(["wheelset_1"], velocity=[31.5]))[:20]
    for garbage in (b"", b"\x00\x01\x00\x00\x07", truncated):
        with pytest.raises(MessageError, match=r"wheel_speed: \d+ bytes are not a JointState"):
            samples_from_cdr(garbage, WHEEL_SPEED)
