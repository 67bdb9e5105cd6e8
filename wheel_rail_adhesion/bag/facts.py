"""What a recording folder's metadata and rosbags' index say, checked against the recording
contract (docs/bag-format.md) before a message is read: the metadata is text, the storage
opens (with rosbags, else record by record for damaged MCAP), every channel's topic is
there, of the right type, not empty.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import NamedTuple

from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag.salvage import STORAGE_ERRORS, SalvageReader, one_line, scans_mcap
from wheel_rail_adhesion.contract import CHANNELS, EXPECTED_TYPES
from wheel_rail_adhesion.errors import RecordingError


def check_metadata_text(path: Path) -> None:
    """Reject a ``metadata.yaml`` that is not UTF-8 text before rosbags parses it."""
    try:
        path.read_bytes().decode("utf-8")
    except OSError as err:
        raise RecordingError(f"{path}: cannot read: {one_line(err)}") from None
    except UnicodeDecodeError as err:
        raise RecordingError(f"{path}: corrupt, not UTF-8 text ({err.reason})") from None


def open_reader(root: Path) -> tuple[Reader, str | None]:
    """An open rosbags reader for ``root``, and why it scans records (None: it does not).

    An intact bag opens with rosbags' own reader. When that fails (the metadata being
    fine), the tolerant MCAP reader retries: it keeps every complete record before the
    damage and notes where it stopped.
    """
    try:
        reader = Reader(root)
        reader.open()
    except OSError as err:
        raise RecordingError(f"{root}: cannot read recording: {one_line(err)}") from None
    except STORAGE_ERRORS as err:
        first_error = one_line(err)
    else:
        return reader, None

    salvage = SalvageReader(root)
    try:
        salvage.open()
    except STORAGE_ERRORS as err:
        detail = first_error if first_error == one_line(err) else f"{first_error} ({err})"
        raise RecordingError(f"{root}: cannot read recording: {detail}") from None
    if not scans_mcap(salvage):
        salvage.close()  # nothing to salvage with: not MCAP storage
        raise RecordingError(f"{root}: cannot read recording: {first_error}")
    return salvage, first_error


class BagFacts(NamedTuple):
    """What the bag's metadata says, checked against the recording contract."""

    topics: dict[str, str]
    topic_message_counts: dict[str, int]
    message_count: int
    duration: float


def check_topics(reader: Reader, *, root: Path, topic_of: Mapping[str, str]) -> BagFacts:
    """The bag's topics and counts; RecordingError when a channel's topic is unusable."""
    topic_infos = reader.topics
    topics = {name: info.msgtype or "<several types>" for name, info in topic_infos.items()}
    found = ", ".join(sorted(topics)) or "none"
    for channel in CHANNELS:
        topic, expected = topic_of[channel], EXPECTED_TYPES[channel]
        if topic not in topic_infos:
            raise RecordingError(
                f"{root}: required topic {topic} ({channel}, {expected}) missing; found: {found}"
            )
        if topics[topic] != expected:
            raise RecordingError(
                f"{root}: topic {topic} ({channel}) has type {topics[topic]}, expected {expected}"
            )
        if topic_infos[topic].msgcount == 0:
            raise RecordingError(f"{root}: required topic {topic} ({channel}) has no messages")
    message_count = reader.message_count
    return BagFacts(
        topics=topics,
        topic_message_counts={name: info.msgcount for name, info in topic_infos.items()},
        message_count=message_count,
        # rosbags reports the receive-time span plus 1 ns
        duration=max(reader.duration - 1, 0) / 1e9 if message_count else 0.0,
    )
