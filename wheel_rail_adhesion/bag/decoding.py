"""The channel topics' messages to samples, sorted by stamp.

:class:`ChannelDecoder` takes the messages in the bag's order and holds each topic's bytes
until :data:`DECODE_CHUNK` have come: the run of one layout among them is read as arrays
(:mod:`~wheel_rail_adhesion.bag.columns`), the rest message by message — field by field from
the plain CDR bytes (:mod:`~wheel_rail_adhesion.bag.cdr`), or through rosbags' typestore
when the bytes are not that layout, which decodes them or says they are broken. What a
message cannot give (an empty or mismatched array, a non-finite value, undecodable bytes)
is skipped and counted by reason, the same way on both paths. The samples come out sorted
by ``header.stamp``, equal stamps in the bag's order: the bag's receive order is
jittered, and the topics interleave.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from functools import partial
from typing import Any

import numpy as np
from rosbags.serde import SerdeError

from wheel_rail_adhesion.bag.cdr import (
    CdrLayoutError,
    Layout,
    joint_state_fields,
    joint_state_layout,
    twist_layout,
    twist_linear_x,
)
from wheel_rail_adhesion.bag.columns import Run, read_run
from wheel_rail_adhesion.bag.writer import ros2_typestore
from wheel_rail_adhesion.contract import (
    BRAKE_TORQUE,
    EXPECTED_TYPES,
    JOINT_STATE_FIELD,
    VEHICLE_SPEED,
    WHEEL_SPEED,
)
from wheel_rail_adhesion.estimation.samples import Sample, seconds_of, stamp_to_seconds

DECODE_CHUNK = 4096
"""Messages of one topic held as bytes before they are decoded together [-]: the run's
arrays are read at once, and the bytes of a long recording are not all held."""
SAMPLE_CHUNK = 16384
"""Samples made from the sorted columns at a time [-] (their lists are not all held)."""


class ChannelDecoder:
    """Samples from the messages of the channel topics (module docstring).

    ``channel_of``: topic to channel; ``skipped``: where what is skipped is counted, as
    ``"<topic>: <reason>"``.
    """

    def __init__(self, channel_of: Mapping[str, str], skipped: Counter[str]) -> None:
        self._channel_of = dict(channel_of)
        self.skipped = skipped
        self._table = _SampleTable()
        self._held: dict[int, tuple[Any, list[int], list[bytes]]] = {}
        self._ordinal = 0

    def add(self, connection: Any, rawdata: bytes) -> None:
        """One message of ``connection`` (a rosbags connection of a channel topic)."""
        held = self._held.get(connection.id)
        if held is None:
            held = self._held[connection.id] = (connection, [], [])
        held[1].append(self._ordinal)
        held[2].append(rawdata)
        self._ordinal += 1
        if len(held[2]) == DECODE_CHUNK:
            self._decode(held)

    def samples(self) -> list[Sample]:
        """Every sample of the messages added, by stamp; equal stamps in the bag's order."""
        for held in self._held.values():
            self._decode(held)
        return self._table.sorted_samples()

    def _decode(self, held: tuple[Any, list[int], list[bytes]]) -> None:
        connection, ordinals, raws = held
        channel = self._channel_of[connection.topic]
        contract = connection.msgtype == EXPECTED_TYPES[channel]
        _decode_topic(connection, channel, contract, ordinals, raws, self._table, self.skipped)
        ordinals.clear()
        raws.clear()


class _SampleTable:
    """Samples as columns — stamp [s], the message's place in the bag, the entry's in the
    message, the source (channel and axle, by number) and the value — until they are
    sorted by stamp."""

    def __init__(self) -> None:
        self._columns: list[tuple[np.ndarray, ...]] = []
        self._sources: dict[tuple[str, str | None], int] = {}
        self._one_by_one: list[tuple[float, int, int, int, float]] = []

    def _source(self, channel: str, axle: str | None) -> int:
        return self._sources.setdefault((channel, axle), len(self._sources))

    def add_run(
        self,
        stamps: np.ndarray,
        ordinals: np.ndarray,
        entry: int,
        channel: str,
        axle: str | None,
        values: np.ndarray,
    ) -> None:
        """Samples of one entry of a run of messages (stamps [s], bag places, values)."""
        n = len(stamps)
        source = self._source(channel, axle)
        self._columns.append((stamps, ordinals, np.full(n, entry), np.full(n, source), values))

    def add(self, sample: Sample, ordinal: int, entry: int) -> None:
        """One sample decoded message by message."""
        source = self._source(sample.channel, sample.axle)
        self._one_by_one.append((sample.stamp, ordinal, entry, source, sample.value))

    def sorted_samples(self) -> list[Sample]:
        """Every sample, by stamp; equal stamps in the bag's order (Python's stable sort of
        the samples in bag order gives the same). The table is emptied."""
        columns, self._columns = self._columns, []
        if self._one_by_one:
            rows = zip(*self._one_by_one, strict=True)  # floats, ints, ints, ints, floats
            columns.append(tuple(np.array(column) for column in rows))
            self._one_by_one = []
        if not columns:
            return []
        stamps, ordinals, entries, sources, values = (
            np.concatenate([c[i] for c in columns]) for i in range(5)
        )
        del columns
        order = np.lexsort((entries, ordinals, stamps))
        names = list(self._sources)  # by number: (channel, axle)
        samples: list[Sample] = []
        for start in range(0, len(order), SAMPLE_CHUNK):  # a chunk's lists at a time
            part = order[start : start + SAMPLE_CHUNK]
            samples.extend(
                Sample(stamp=t, channel=names[k][0], axle=names[k][1], value=v)
                for t, k, v in zip(
                    stamps[part].tolist(),
                    sources[part].tolist(),
                    values[part].tolist(),
                    strict=True,
                )
            )
        return samples


def _decode_topic(
    connection: Any,
    channel: str,
    contract: bool,
    ordinals: list[int],
    raws: list[bytes],
    table: _SampleTable,
    skipped: Counter[str],
) -> None:
    """The samples of one topic's messages into ``table``: its run of one layout as
    arrays, the others one by one (the typestore decodes what is not the plain layout)."""
    topic = connection.topic
    run = read_run(raws, _LAYOUT_OF[channel]) if contract else None
    rest: Sequence[int] = range(len(raws))
    if run is not None:
        places = np.asarray(ordinals, dtype=np.int64)[run.indices]
        _add_run(run, places, channel, topic, table, skipped)
        left = np.ones(len(raws), dtype=bool)
        left[run.indices] = False
        rest = np.flatnonzero(left).tolist()
    for i in rest:
        rawdata = raws[i]
        try:
            fields = _decoded(rawdata, channel, contract)
        except CdrLayoutError:  # not the plain layout: the typestore decodes it
            try:
                message = ros2_typestore().deserialize_cdr(rawdata, connection.msgtype)
            except SerdeError:
                skipped[f"{topic}: undecodable message"] += 1
                continue
            fields = _fields_of(message, channel)
        out: list[Sample] = []
        _extract(*fields, channel=channel, topic=topic, out=out, skipped=skipped)
        for entry, sample in enumerate(out):
            table.add(sample, ordinals[i], entry)


def _add_run(
    run: Run,
    ordinals: np.ndarray,
    channel: str,
    topic: str,
    table: _SampleTable,
    skipped: Counter[str],
) -> None:
    """The samples of a run of one layout, with what :func:`_extract` would skip in each
    of its messages counted as it counts it."""
    messages = len(run.stamps)
    if not messages:
        return
    if channel == VEHICLE_SPEED:
        value = run.values[:, 0]
        finite = np.isfinite(value)
        _count(skipped, f"{topic}: non-finite twist.linear.x", messages - int(finite.sum()))
        table.add_run(run.stamps[finite], ordinals[finite], 0, channel, None, value[finite])
        return
    array = JOINT_STATE_FIELD[channel]
    count = run.values.shape[1]
    if not run.names:
        skipped[f"{topic}: empty name"] += messages
        return
    if count == 0:
        skipped[f"{topic}: empty {array}"] += messages
        return
    if count != len(run.names):
        skipped[f"{topic}: {len(run.names)} names but {count} {array} values"] += messages
        return
    entry = 0
    for name, value in zip(run.names, run.values.T, strict=True):
        if not name:
            skipped[f"{topic}: empty axle name"] += messages
            continue
        finite = np.isfinite(value)
        _count(skipped, f"{topic}: non-finite {array}", messages - int(finite.sum()))
        table.add_run(run.stamps[finite], ordinals[finite], entry, channel, name, value[finite])
        entry += 1


def _count(skipped: Counter[str], reason: str, n: int) -> None:
    """Count ``n`` skipped entries for ``reason`` (a reason with none is not listed)."""
    if n:
        skipped[reason] += n


_LAYOUT_OF: dict[str, Callable[[bytes], Layout]] = {
    VEHICLE_SPEED: twist_layout,
    WHEEL_SPEED: partial(joint_state_layout, array=JOINT_STATE_FIELD[WHEEL_SPEED]),
    BRAKE_TORQUE: partial(joint_state_layout, array=JOINT_STATE_FIELD[BRAKE_TORQUE]),
}
"""The layout of each channel's contract message, its values the channel's."""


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
