"""Read roller-rig recordings (rosbag2 folders, docs/bag-format.md) into time-ordered samples.

A recording is a rosbag2 folder (``mcap`` or ``sqlite3`` storage) holding three topics:
``/wheel_speed`` and ``/brake_torque`` (``sensor_msgs/msg/JointState``, one entry per axle) and
``/vehicle_speed`` (``geometry_msgs/msg/TwistStamped``). This module turns it into
:class:`~wheel_rail_adhesion.estimation.samples.Sample` objects on the sensor clock
(``header.stamp``),
sorted once by stamp, because the bag's receive order is jittered and the topics interleave.
It uses rosbags only, never rclpy, so it runs without a ROS installation. Messages of the
contract's types in plain little-endian CDR are read field by field from their bytes
(:mod:`~wheel_rail_adhesion.bag.cdr`, a fraction of the cost of a message object each);
any other bytes go through rosbags' typestore, which decodes them or says they are broken.

Failures are reported as :class:`RecordingError` with a one-line message naming the path and
the problem. A damaged recording (truncated or corrupt storage file) is not thrown away: the
messages before the damage are kept, the reader says where it stopped, and
:class:`IncompleteRecordingError` carries the partial :class:`Recording` (or
``open_recording(..., allow_partial=True)`` returns it). Problems of single messages
(non-finite values, empty or mismatched arrays, undecodable bytes) skip that message or entry
and are counted in :attr:`Recording.skipped`.

:func:`write_bag` writes messages the other way, for tests and for output bags.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import Reader
from rosbags.serde import SerdeError

from wheel_rail_adhesion.bag.cdr import CdrLayoutError, joint_state_fields, twist_linear_x
from wheel_rail_adhesion.bag.facts import check_metadata_text, check_topics, open_reader
from wheel_rail_adhesion.bag.salvage import STORAGE_ERRORS, SalvageReader, one_line, scans_mcap
from wheel_rail_adhesion.bag.writer import (
    joint_state_message,
    ros2_typestore,
    twist_stamped_message,
    write_bag,
)
from wheel_rail_adhesion.contract import (
    BRAKE_TORQUE,
    DEFAULT_TOPICS,
    EXPECTED_TYPES,
    JOINT_STATE_FIELD,
    METADATA_FILE_NAME,
    RIG_FILE_NAME,
    VEHICLE_SPEED,
    WHEEL_SPEED,
)
from wheel_rail_adhesion.errors import IncompleteRecordingError, RecordingError
from wheel_rail_adhesion.estimation.samples import Sample, seconds_of, stamp_to_seconds

__all__ = [
    "DEFAULT_TOPICS",
    "EXPECTED_TYPES",
    "RIG_FILE_NAME",
    "IncompleteRecordingError",
    "Recording",
    "RecordingError",
    "Sample",
    "joint_state_message",
    "open_recording",
    "ros2_typestore",
    "twist_stamped_message",
    "write_bag",
]


class Recording:
    """One recording read into memory: bag facts, the samples in stamp order, what was lost.

    Attributes:
        path: the recording folder.
        rig_file: ``rig.yaml`` beside ``metadata.yaml``, or None when the folder has none.
        topics: every topic of the bag, name to message type.
        duration: span of the bag's receive times per its metadata [s].
        message_count: messages in the bag per its metadata (all topics).
        topic_message_counts: messages per topic per the bag's metadata.
        messages_read: messages of the three channel topics actually read.
        topic_messages_read: messages read per channel topic.
        skipped: ``"<topic>: <reason>"`` to the number of messages (or JointState entries)
            skipped for that reason.
        stopped: None when the whole recording was read; otherwise where and why reading
            stopped (the samples before that point are kept).
        warnings: storage trouble that cost no message (e.g. a damaged MCAP summary, read
            around by scanning the records).
    """

    __slots__ = (
        "_samples",
        "duration",
        "message_count",
        "messages_read",
        "path",
        "rig_file",
        "sample_count",
        "skipped",
        "stopped",
        "topic_message_counts",
        "topic_messages_read",
        "topics",
        "warnings",
    )

    def __init__(
        self,
        *,
        path: Path,
        rig_file: Path | None,
        topics: Mapping[str, str],
        duration: float,
        message_count: int,
        topic_message_counts: Mapping[str, int],
        messages_read: int,
        topic_messages_read: Mapping[str, int],
        skipped: Mapping[str, int],
        stopped: str | None,
        warnings: Sequence[str] = (),
        samples: Sequence[Sample],
    ) -> None:
        self.path = path
        self.rig_file = rig_file
        self.topics = dict(topics)
        self.duration = duration
        self.message_count = message_count
        self.topic_message_counts = dict(topic_message_counts)
        self.messages_read = messages_read
        self.topic_messages_read = dict(topic_messages_read)
        self.skipped = dict(skipped)
        self.stopped = stopped
        self.warnings = tuple(warnings)
        self._samples = tuple(samples)
        self.sample_count = len(self._samples)
        """Number of samples (a multi-axle JointState gives one sample per axle)."""

    @property
    def complete(self) -> bool:
        """True when every message of the storage file was read."""
        return self.stopped is None

    @property
    def skipped_total(self) -> int:
        """Number of skipped messages and JointState entries, all reasons together."""
        return sum(self.skipped.values())

    def samples(self) -> Iterator[Sample]:
        """The samples in non-decreasing ``header.stamp`` order (ties keep the bag order)."""
        return iter(self._samples)

    def take_samples(self) -> tuple[Sample, ...]:
        """The samples as :meth:`samples` gives them, handed over: the recording keeps its
        counts and warnings but no longer the samples, so that the caller frees them when
        done (a long replay, before it draws its figure)."""
        samples, self._samples = self._samples, ()
        return samples

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"incomplete ({self.stopped})"
        return (
            f"Recording({str(self.path)!r}, {self.sample_count} samples from "
            f"{self.messages_read} messages, {self.skipped_total} skipped, {state})"
        )


def open_recording(
    path: str | Path,
    *,
    wheel_speed_topic: str = DEFAULT_TOPICS[WHEEL_SPEED],
    vehicle_speed_topic: str = DEFAULT_TOPICS[VEHICLE_SPEED],
    brake_torque_topic: str = DEFAULT_TOPICS[BRAKE_TORQUE],
    allow_partial: bool = False,
) -> Recording:
    """Read the recording folder at ``path`` into a :class:`Recording`.

    The whole recording is read and sorted by ``header.stamp`` once (O(n log n)); roller-rig
    recordings are small (~15k messages for 30 s).

    Args:
        path: rosbag2 folder with ``metadata.yaml`` (and usually ``rig.yaml``).
        wheel_speed_topic: JointState topic of the wheel speeds omega [rad/s].
        vehicle_speed_topic: TwistStamped topic of the vehicle speed V [m/s].
        brake_torque_topic: JointState topic of the brake torques T_b [N m].
        allow_partial: return a damaged recording's readable part instead of raising
            :class:`IncompleteRecordingError`; check :attr:`Recording.stopped`.

    Raises:
        RecordingError: not a folder, no or corrupt ``metadata.yaml``, unreadable storage,
            a required topic missing, empty or of the wrong message type.
        IncompleteRecordingError: the storage file is truncated or corrupt and
            ``allow_partial`` is False; its ``recording`` holds the samples read before.
    """
    root = Path(path)
    if not root.exists():
        raise RecordingError(f"{root}: no such recording folder")
    if not root.is_dir():
        raise RecordingError(
            f"{root}: not a directory; a recording is a rosbag2 folder with metadata.yaml"
        )
    if not (root / METADATA_FILE_NAME).is_file():
        raise RecordingError(f"{root}: no metadata.yaml; not a rosbag2 recording folder")

    topic_of = {
        WHEEL_SPEED: wheel_speed_topic,
        VEHICLE_SPEED: vehicle_speed_topic,
        BRAKE_TORQUE: brake_torque_topic,
    }
    if len(set(topic_of.values())) != len(topic_of):
        raise RecordingError(f"{root}: the channels need three different topics, got {topic_of}")
    check_metadata_text(root / METADATA_FILE_NAME)

    reader, scan_reason = open_reader(root)
    try:
        facts = check_topics(reader, root=root, topic_of=topic_of)
        best = _read_pass(reader, topic_of=topic_of)
    finally:
        reader.close()
    expected = {topic: facts.topic_message_counts[topic] for topic in topic_of.values()}

    warnings: list[str] = []
    if scan_reason is not None:
        warnings.append(f"rosbags could not open the storage ({scan_reason}); records scanned")
    elif best.error or best.shortfall(expected):
        # rosbags read the index but lost messages: a damaged chunk inside an intact file.
        # A record-by-record scan keeps everything before the damage; use it if it got more.
        scan = SalvageReader(root)
        try:
            scan.open()
        except STORAGE_ERRORS:
            retry = None
        else:
            try:  # only MCAP storage can be scanned record by record
                retry = _read_pass(scan, topic_of=topic_of) if scans_mcap(scan) else None
            finally:
                scan.close()
            if retry is not None and retry.messages_read > best.messages_read:
                warnings.append(
                    f"rosbags lost messages reading the index ({best.messages_read} read); "
                    f"records scanned ({retry.messages_read} read)"
                )
                best = retry
    notes = list(best.damage)
    if best.error:
        notes.append(f"storage error after {best.messages_read} messages: {best.error}")
    notes.extend(best.shortfall(expected))
    stopped = "; ".join(notes) if notes else None

    recording = Recording(
        path=root,
        rig_file=rig if (rig := root / RIG_FILE_NAME).is_file() else None,
        topics=facts.topics,
        duration=facts.duration,
        message_count=facts.message_count,
        topic_message_counts=facts.topic_message_counts,
        messages_read=best.messages_read,
        topic_messages_read={topic: best.read_per_topic[topic] for topic in topic_of.values()},
        skipped=dict(best.skipped),
        stopped=stopped,
        warnings=warnings,
        samples=sorted(best.samples, key=_stamp_of),  # stable: equal stamps keep bag order
    )
    if stopped is not None and not allow_partial:
        raise IncompleteRecordingError(
            f"{root}: recording is damaged: {stopped}; read {recording.messages_read} of "
            f"{sum(expected.values())} messages (open with allow_partial=True to use them)",
            recording=recording,
        )
    return recording


@dataclass
class _Pass:
    """The outcome of reading the channel topics once."""

    samples: list[Sample] = field(default_factory=list)
    skipped: Counter[str] = field(default_factory=Counter)
    read_per_topic: Counter[str] = field(default_factory=Counter)
    error: str | None = None
    damage: list[str] = field(default_factory=list)

    @property
    def messages_read(self) -> int:
        return sum(self.read_per_topic.values())

    def shortfall(self, expected: Mapping[str, int]) -> list[str]:
        """A note naming the topics with fewer messages read than metadata.yaml lists."""
        short = [
            f"{topic} {self.read_per_topic[topic]} of {count}"
            for topic, count in expected.items()
            if self.read_per_topic[topic] < count
        ]
        return [f"messages missing against metadata.yaml ({', '.join(short)})"] if short else []


def _read_pass(reader: Reader, *, topic_of: Mapping[str, str]) -> _Pass:
    """Turn the messages of the open ``reader`` into samples, in the bag's order."""
    channel_of = {topic: channel for channel, topic in topic_of.items()}
    connections = [c for c in reader.connections if c.topic in channel_of]
    contract_type = {c.id: c.msgtype == EXPECTED_TYPES[channel_of[c.topic]] for c in connections}
    typestore = ros2_typestore()
    result = _Pass()
    messages = reader.messages(connections=connections)
    while True:
        try:
            connection, _, rawdata = next(messages)
        except StopIteration:
            break
        except STORAGE_ERRORS as err:
            result.error = one_line(err)
            break
        topic = connection.topic
        channel = channel_of[topic]
        result.read_per_topic[topic] += 1
        try:
            fields = _decoded(rawdata, channel, contract_type[connection.id])
        except CdrLayoutError:  # not the plain layout: the typestore decodes it
            try:
                message = typestore.deserialize_cdr(rawdata, connection.msgtype)
            except SerdeError:
                result.skipped[f"{topic}: undecodable message"] += 1
                continue
            fields = _fields_of(message, channel)
        _extract(*fields, channel=channel, topic=topic, out=result.samples, skipped=result.skipped)
    result.damage = [
        note
        for storage in getattr(reader.storage, "storages", ())
        if (note := getattr(storage, "damage", None)) is not None
    ]
    return result


def _stamp_of(sample: Sample) -> float:
    return sample.stamp


_Fields = tuple[float, Sequence[str], Sequence[float]]
"""What the reader takes from a message: header.stamp [s], the axle names (none for the
vehicle speed) and the channel's values."""


def _decoded(rawdata: bytes, channel: str, contract_type: bool) -> _Fields:
    """The fields of one message read from its CDR bytes (:mod:`.cdr`); CdrLayoutError
    when it is not the contract's type or not its plain layout."""
    if not contract_type:
        raise CdrLayoutError("not the contract's message type")
    if channel == VEHICLE_SPEED:
        sec, nanosec, x = twist_linear_x(rawdata)
        return seconds_of(sec, nanosec), (), (x,)
    joint = joint_state_fields(rawdata, JOINT_STATE_FIELD[channel])
    return seconds_of(joint.sec, joint.nanosec), joint.names, joint.values


def _fields_of(message: Any, channel: str) -> _Fields:
    """The fields of one message decoded by the typestore."""
    stamp = stamp_to_seconds(message.header.stamp)
    if channel == VEHICLE_SPEED:
        return stamp, (), (message.twist.linear.x,)
    return stamp, list(message.name), getattr(message, JOINT_STATE_FIELD[channel])


def _extract(
    stamp: float,
    names: Sequence[str],
    values: Sequence[float],
    *,
    channel: str,
    topic: str,
    out: list[Sample],
    skipped: Counter[str],
) -> None:
    """Append the samples of one message (header.stamp [s], axle names, values) to
    ``out``; count what is skipped and why."""
    if channel == VEHICLE_SPEED:
        value = float(values[0])
        if math.isfinite(value):
            out.append(Sample(stamp=stamp, channel=channel, axle=None, value=value))
        else:
            skipped[f"{topic}: non-finite twist.linear.x"] += 1
        return

    array = JOINT_STATE_FIELD[channel]
    if len(names) == 0:
        skipped[f"{topic}: empty name"] += 1
        return
    if len(values) == 0:
        skipped[f"{topic}: empty {array}"] += 1
        return
    if len(values) != len(names):
        skipped[f"{topic}: {len(names)} names but {len(values)} {array} values"] += 1
        return
    for name, raw in zip(names, values, strict=True):
        value = float(raw)
        if not name:
            skipped[f"{topic}: empty axle name"] += 1
        elif not math.isfinite(value):
            skipped[f"{topic}: non-finite {array}"] += 1
        else:
            out.append(Sample(stamp=stamp, channel=channel, axle=name, value=value))
