"""Writing rosbag2 recordings with rosbags (MCAP or sqlite3 storage): the recording
contract's input messages for simulated recordings and tests, and raw output bags."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cache
from pathlib import Path
from typing import Any, Literal

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from wheel_rail_adhesion.contract import JOINT_STATE, TWIST_STAMPED


@cache
def ros2_typestore() -> Typestore:
    """The ROS 2 Jazzy message types (rosbags' ``Stores.ROS2_JAZZY``), built once."""
    return get_typestore(Stores.ROS2_JAZZY)


_STORAGE_PLUGINS = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def write_bag(
    path: str | Path,
    messages: Iterable[tuple[str, str, int, object]],
    *,
    storage: Literal["mcap", "sqlite3"] = "mcap",
    typestore: Typestore | None = None,
) -> Path:
    """Write ``(topic, msgtype, stamp_ns, message)`` tuples as a new rosbag2 folder.

    ``stamp_ns`` is the bag's receive time [ns]; the message's own ``header.stamp`` is
    written as it is. One connection is added per topic, on its first message. The bag is
    rosbag2 version 9, as ``ros2 bag record`` on Jazzy writes it.

    Raises:
        ValueError: unknown ``storage``, or a topic given two message types.
        rosbags.rosbag2.WriterError: ``path`` exists already (rosbags never overwrites).
    """
    if storage not in _STORAGE_PLUGINS:
        raise ValueError(f"storage must be one of {sorted(_STORAGE_PLUGINS)}, got {storage!r}")
    store = typestore or ros2_typestore()
    target = Path(path)
    with Writer(target, version=9, storage_plugin=_STORAGE_PLUGINS[storage]) as writer:
        connections: dict[str, Any] = {}
        for topic, msgtype, stamp_ns, message in messages:
            connection = connections.get(topic)
            if connection is None:
                connection = writer.add_connection(topic, msgtype, typestore=store)
                connections[topic] = connection
            elif connection.msgtype != msgtype:
                raise ValueError(
                    f"topic {topic} written as {connection.msgtype}, then given {msgtype}"
                )
            writer.write(connection, int(stamp_ns), store.serialize_cdr(message, msgtype))
    return target


def _header(stamp_ns: int, frame_id: str, store: Typestore) -> Any:
    time_type = store.types["builtin_interfaces/msg/Time"]
    header_type = store.types["std_msgs/msg/Header"]
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return header_type(stamp=time_type(sec=sec, nanosec=nanosec), frame_id=frame_id)


def joint_state_message(
    *,
    stamp_ns: int,
    names: Sequence[str],
    velocity: Sequence[float] = (),
    effort: Sequence[float] = (),
    frame_id: str = "",
    typestore: Typestore | None = None,
) -> Any:
    """A ``sensor_msgs/msg/JointState`` stamped ``stamp_ns`` [ns]: wheel speeds go in
    ``velocity`` [rad/s], brake torques in ``effort`` [N m], one entry per axle name."""
    store = typestore or ros2_typestore()
    return store.types[JOINT_STATE](
        header=_header(stamp_ns, frame_id, store),
        name=list(names),
        position=np.zeros(0, dtype=np.float64),
        velocity=np.asarray(velocity, dtype=np.float64),
        effort=np.asarray(effort, dtype=np.float64),
    )


def twist_stamped_message(
    *,
    stamp_ns: int,
    linear_x: float,
    frame_id: str = "",
    typestore: Typestore | None = None,
) -> Any:
    """A ``geometry_msgs/msg/TwistStamped`` stamped ``stamp_ns`` [ns] carrying the vehicle
    speed ``linear_x`` [m/s] in ``twist.linear.x``."""
    store = typestore or ros2_typestore()
    vector = store.types["geometry_msgs/msg/Vector3"]
    twist = store.types["geometry_msgs/msg/Twist"](
        linear=vector(x=float(linear_x), y=0.0, z=0.0),
        angular=vector(x=0.0, y=0.0, z=0.0),
    )
    return store.types[TWIST_STAMPED](header=_header(stamp_ns, frame_id, store), twist=twist)
