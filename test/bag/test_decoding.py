"""The channel topics' messages to samples: a recording read through runs of one layout
gives the samples that a message-by-message read sorted by stamp gives, and counts what it
skips as that read does."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.writer import (
    joint_state_message,
    ros2_typestore,
    twist_stamped_message,
    write_bag,
)
from wheel_rail_adhesion.contract import JOINT_STATE, JOINT_STATE_FIELD, TWIST_STAMPED
from wheel_rail_adhesion.estimation.samples import Sample, seconds_of

STORE = ros2_typestore()


def test_a_recording_of_mixed_layouts_reads_as_message_by_message_sorted_by_stamp(
    tmp_path: Path,
) -> None:
    """Jittered stamps, equal stamps on two topics, a second layout halfway, a NaN entry
    and a frame_id: the samples equal those of a message-by-message read of every message
    in the bag's order, stably sorted by stamp, and the NaN entry is counted as skipped."""
    rng = np.random.default_rng(7)
    messages = []
    for i in range(400):
        stamp = 10**18 + int(5e6 * i + rng.integers(-4e6, 4e6))
        names = ["wheelset_1"] if i < 200 else ["wheelset_1", "wheelset_2"]
        wheel = [70.0 - 0.01 * i + k for k in range(len(names))]
        torque = [100.0 * i + k for k in range(len(names))]
        if i == 123:
            wheel[0] = math.nan
        msg = joint_state_message(stamp_ns=stamp, names=names, velocity=wheel)
        messages.append(("/wheel_speed", JOINT_STATE, stamp + 10**6, msg))
        tq = joint_state_message(stamp_ns=stamp, names=names, effort=torque, frame_id="rig")
        messages.append(("/brake_torque", JOINT_STATE, stamp + 2 * 10**6, tq))
        if i % 2 == 0:
            twist = twist_stamped_message(stamp_ns=stamp, linear_x=33.0 - 0.001 * i)
            messages.append(("/vehicle_speed", TWIST_STAMPED, stamp + 3 * 10**6, twist))
    bag = write_bag(tmp_path / "mixed", messages)
    recording = open_recording(bag)
    assert list(recording.samples()) == _read_one_by_one(bag)
    assert recording.skipped == {"/wheel_speed: non-finite velocity": 1}


def test_messages_of_another_encoding_go_through_the_typestore(tmp_path: Path) -> None:
    """Every seventh message in big-endian CDR (not the plain layout: rosbags' typestore
    decodes it), the others little-endian (a run): the same samples as one by one."""
    target = tmp_path / "endian"
    topics = [("/wheel_speed", JOINT_STATE), ("/brake_torque", JOINT_STATE)]
    topics.append(("/vehicle_speed", TWIST_STAMPED))
    with Writer(target, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {t: writer.add_connection(t, m, typestore=STORE) for t, m in topics}
        for i in range(60):
            stamp = 10**18 + 5 * 10**6 * i
            big = i % 7 == 3
            messages = [
                (
                    "/wheel_speed",
                    joint_state_message(stamp_ns=stamp, names=["w1"], velocity=[70.0 - i]),
                ),
                (
                    "/brake_torque",
                    joint_state_message(stamp_ns=stamp, names=["w1"], effort=[10.0 * i]),
                ),
                ("/vehicle_speed", twist_stamped_message(stamp_ns=stamp, linear_x=33.0)),
            ]
            for k, (topic, msg) in enumerate(messages):
                raw = STORE.serialize_cdr(msg, connections[topic].msgtype, little_endian=not big)
                writer.write(connections[topic], stamp + k, bytes(raw))
    recording = open_recording(target)
    assert recording.skipped == {}
    assert list(recording.samples()) == _read_one_by_one(target)
    assert len(list(recording.samples())) == 180


def _read_one_by_one(bag: Path) -> list[Sample]:
    """Every message decoded by the typestore in the bag's order, its finite entries as
    samples, stably sorted by stamp."""
    expected: list[Sample] = []
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            msg = STORE.deserialize_cdr(raw, connection.msgtype)
            stamp = seconds_of(msg.header.stamp.sec, msg.header.stamp.nanosec)
            if connection.msgtype == TWIST_STAMPED:
                expected.append(Sample(stamp, "vehicle_speed", None, msg.twist.linear.x))
                continue
            channel = connection.topic.strip("/")
            values = getattr(msg, JOINT_STATE_FIELD[channel])
            for axle, value in zip(msg.name, values, strict=True):
                if math.isfinite(value):
                    expected.append(Sample(stamp, channel, axle, float(value)))
    expected.sort(key=lambda sample: sample.stamp)
    return expected
