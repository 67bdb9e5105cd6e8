"""Read roller-rig recordings (rosbag2 folders, docs/bag-format.md) into time-ordered samples.

A recording is a rosbag2 folder (``mcap`` or ``sqlite3`` storage) holding three topics:
``/wheel_speed`` and ``/brake_torque`` (``sensor_msgs/msg/JointState``, one entry per axle) and
``/vehicle_speed`` (``geometry_msgs/msg/TwistStamped``). This module turns it into
:class:`~wheel_rail_adhesion.estimation.samples.Sample` objects on the sensor clock
(``header.stamp``), sorted by stamp, because the bag's receive order is jittered and the
topics interleave. It uses rosbags only, never rclpy, so it runs without a ROS installation.
Messages of the contract's types in plain little-endian CDR are read from their bytes, a
topic's run of one layout as arrays (:mod:`~wheel_rail_adhesion.bag.decoding`); any other
bytes go through rosbags' typestore, which decodes them or says they are broken.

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

from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag.decoding import ChannelDecoder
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
    METADATA_FILE_NAME,
    RIG_FILE_NAME,
    VEHICLE_SPEED,
    WHEEL_SPEED,
)
from wheel_rail_adhesion.errors import IncompleteRecordingError, RecordingError
from wheel_rail_adhesion.estimation.samples import Sample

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
        samples=best.samples,  # sorted by stamp; equal stamps keep the bag's order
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
    """Turn the messages of the open ``reader`` into samples, sorted by stamp (ties in the
    bag's order: :class:`~wheel_rail_adhesion.bag.decoding.ChannelDecoder`)."""
    channel_of = {topic: channel for channel, topic in topic_of.items()}
    connections = [c for c in reader.connections if c.topic in channel_of]
    result = _Pass()
    decoder = ChannelDecoder(channel_of, result.skipped)
    messages = reader.messages(connections=connections)
    while True:
        try:
            connection, _, rawdata = next(messages)
        except StopIteration:
            break
        except STORAGE_ERRORS as err:
            result.error = one_line(err)
            break
        result.read_per_topic[connection.topic] += 1
        decoder.add(connection, rawdata)
    result.samples = decoder.samples()
    result.damage = [
        note
        for storage in getattr(reader.storage, "storages", ())
        if (note := getattr(storage, "damage", None)) is not None
    ]
    return result
