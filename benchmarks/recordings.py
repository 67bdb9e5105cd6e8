"""Recordings the benchmarks feed: the bundled dry recording as rclpy messages for a
live node, and a long recording generated from it for the whole replay command."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path
from typing import Any

import numpy as np

BAG = Path(__file__).resolve().parents[1] / "bags" / "rig_dry_120kmh"
"""The recording every benchmark of the node and the replay starts from."""


def input_messages(seconds: float, axles: list[str]) -> list[tuple[float, str, Any]]:
    """The first ``seconds`` of the recording as (stamp [s], channel, rclpy message), the
    joint states widened to ``axles`` (the same readings for each), in stamp order."""
    from geometry_msgs.msg import TwistStamped
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    from sensor_msgs.msg import JointState

    from wheel_rail_adhesion.estimation.samples import stamp_to_seconds

    types = {"wheel_speed": JointState, "vehicle_speed": TwistStamped, "brake_torque": JointState}
    messages = []
    with Reader(BAG) as reader:
        for connection, _, raw in reader.messages():
            channel = connection.topic.lstrip("/")
            msg = deserialize_message(raw, types[channel])
            if channel != "vehicle_speed":
                msg.name = axles
                msg.velocity = list(msg.velocity) * len(axles) if msg.velocity else []
                msg.effort = list(msg.effort) * len(axles) if msg.effort else []
            messages.append((stamp_to_seconds(msg.header.stamp), channel, msg))
    messages.sort(key=lambda m: m[0])
    t0 = messages[0][0]
    return [m for m in messages if m[0] < t0 + seconds]


def long_recording(out: Path, seconds: float) -> tuple[Path, float]:
    """Write the dry recording repeated end to end (header stamps and receive times shifted
    by its span each time) until it lasts ``seconds``, with its rig sheet; the folder and
    its duration [s]."""
    from rosbags.rosbag2 import Reader

    from wheel_rail_adhesion.bag.writer import ros2_typestore, write_bag

    store = ros2_typestore()
    with Reader(BAG) as reader:
        rows = [
            (c.topic, c.msgtype, t, store.deserialize_cdr(raw, c.msgtype))
            for c, t, raw in reader.messages()
        ]
    stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for *_, m in rows]
    span = max(stamps) - min(stamps) + 5_000_000  # one 200 Hz period after the last stamp
    repeats = int(np.ceil(seconds * 1e9 / span))

    def shifted(msg: Any, stamp: int) -> Any:
        sec, nanosec = divmod(stamp, 1_000_000_000)
        time_type = type(msg.header.stamp)
        header = dataclasses.replace(msg.header, stamp=time_type(sec=sec, nanosec=nanosec))
        return dataclasses.replace(msg, header=header)

    messages = [
        (topic, msgtype, t + k * span, shifted(msg, stamp + k * span))
        for k in range(repeats)
        for (topic, msgtype, t, msg), stamp in zip(rows, stamps, strict=True)
    ]
    write_bag(out, messages)
    shutil.copy(BAG / "rig.yaml", out / "rig.yaml")
    return out, (max(stamps) - min(stamps) + (repeats - 1) * span) / 1e9
