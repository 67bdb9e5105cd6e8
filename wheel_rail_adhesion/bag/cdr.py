"""The two input layouts of the contract read straight from their CDR bytes.

A recording holds ``sensor_msgs/msg/JointState`` (wheel speed, brake torque) and
``geometry_msgs/msg/TwistStamped`` (vehicle speed) messages; the reader needs the stamp and
one array or one number of each. Decoding a whole message object per message through the
typestore costs more than everything else the reader does, so these functions read the
needed fields with :mod:`struct` at the offsets the layout fixes (OMG CDR, XCDR1, as ROS 2
serialises: a 4-byte encapsulation header, then every primitive aligned to its size
relative to the end of that header; a string is a uint32 length counting its NUL, the
bytes and the NUL; a sequence a uint32 count and its elements).

Only little-endian plain CDR (what ROS 2 writes on every supported platform) is read
here; anything else — big-endian, a truncated or inconsistent buffer, bytes that are not
UTF-8 — raises :class:`CdrLayoutError`, and the caller decodes that message with rosbags'
typestore instead, which reports a message that is really broken.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

_LITTLE_ENDIAN_CDR = b"\x00\x01"
"""Representation identifier of little-endian plain CDR (the encapsulation header's first
two bytes; the other two are options)."""
_BASE = 4
"""Bytes of the encapsulation header; alignment counts from its end."""
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_TWIST = struct.Struct("<6d")
_JOINT_ARRAYS = ("position", "velocity", "effort")
"""The float64 sequences of a JointState after name[], in declaration order."""


class CdrLayoutError(ValueError):
    """The bytes are not the little-endian CDR layout this module reads."""


@dataclass(frozen=True, slots=True)
class JointStateFields:
    """What the reader takes from one JointState: ``header.stamp`` (sec, nanosec), name[]
    and one of its float64 arrays."""

    sec: int
    nanosec: int
    names: list[str]
    values: list[float]


@dataclass(frozen=True, slots=True)
class Layout:
    """Where one message's fields lie in its bytes: every message of the same length whose
    other bytes equal this one's has its fields at the same offsets (:mod:`.columns` reads
    such runs as arrays).

    length: bytes of the message; stamp: offset of ``header.stamp`` (int32 sec, uint32
    nanosec); values: offset of the first float64 the reader takes, ``count`` of them;
    variable: the byte ranges [start, end) that differ from message to message (the stamp
    and every float64 array); names: JointState ``name[]`` (empty for a TwistStamped).
    """

    length: int
    stamp: int
    values: int
    count: int
    variable: tuple[tuple[int, int], ...]
    names: tuple[str, ...]


def joint_state_fields(raw: bytes | memoryview, array: str) -> JointStateFields:
    """``header.stamp``, ``name[]`` and the float64 array ``array`` (``position``,
    ``velocity`` or ``effort``) of a serialised ``sensor_msgs/msg/JointState``."""
    data, layout = _joint_state(raw, array)
    sec, nanosec = _STAMP.unpack_from(data, layout.stamp)
    values = list(struct.unpack_from(f"<{layout.count}d", data, layout.values))
    return JointStateFields(sec, nanosec, list(layout.names), values)


def joint_state_layout(raw: bytes | memoryview, array: str) -> Layout:
    """The :class:`Layout` of a serialised ``sensor_msgs/msg/JointState``, the float64
    array ``array`` as its values."""
    return _joint_state(raw, array)[1]


def _joint_state(raw: bytes | memoryview, array: str) -> tuple[bytes, Layout]:
    if array not in _JOINT_ARRAYS:
        raise ValueError(f"JointState has no float64 array {array!r}; it has {_JOINT_ARRAYS}")
    data = _little_endian(raw)
    try:
        _, _, _, pos = _header(data)
        (count,) = _U32.unpack_from(data, _aligned(pos, 4))
        pos = _aligned(pos, 4) + 4
        names = []
        for _ in range(count):
            name, pos = _string(data, pos)
            names.append(name)
        values = (0, 0)
        arrays = []
        for name in _JOINT_ARRAYS:  # all three: the message must hold what it declares
            pos = _aligned(pos, 4)
            (count,) = _U32.unpack_from(data, pos)
            pos = _aligned(pos + 4, 8) if count else pos + 4
            if name == array:
                values = (pos, count)
            arrays.append((pos, pos + 8 * count))
            pos += 8 * count
    except (struct.error, UnicodeDecodeError) as err:
        raise CdrLayoutError(f"not a JointState's CDR layout: {err}") from None
    if pos > len(data):
        raise CdrLayoutError(f"JointState's arrays overrun its {len(data)} CDR bytes")
    stamp = (_BASE, _BASE + _STAMP.size)
    layout = Layout(len(data), _BASE, *values, (stamp, *arrays), tuple(names))
    return data, layout


def twist_linear_x(raw: bytes | memoryview) -> tuple[int, int, float]:
    """(``header.stamp.sec``, ``.nanosec``, ``twist.linear.x`` [m/s]) of a serialised
    ``geometry_msgs/msg/TwistStamped``."""
    data = _little_endian(raw)
    layout = twist_layout(data)
    sec, nanosec = _STAMP.unpack_from(data, layout.stamp)
    return sec, nanosec, _TWIST.unpack_from(data, layout.values)[0]


def twist_layout(raw: bytes | memoryview) -> Layout:
    """The :class:`Layout` of a serialised ``geometry_msgs/msg/TwistStamped``, its value
    ``twist.linear.x``."""
    data = _little_endian(raw)
    try:
        _, _, _, pos = _header(data)
        pos = _aligned(pos, 8)
        _TWIST.unpack_from(data, pos)  # linear, angular: all six
    except (struct.error, UnicodeDecodeError) as err:
        raise CdrLayoutError(f"not a TwistStamped's CDR layout: {err}") from None
    stamp = (_BASE, _BASE + _STAMP.size)
    return Layout(len(data), _BASE, pos, 1, (stamp, (pos, pos + _TWIST.size)), ())


def header_fields(raw: bytes | memoryview) -> tuple[int, int, str]:
    """(``header.stamp.sec``, ``.nanosec``, ``header.frame_id``) of any serialised message
    that begins with a ``std_msgs/Header`` (JointState, TwistStamped, Vector3Stamped: the
    key of an ``adhesion_limit`` message, its axle and stamp)."""
    data = _little_endian(raw)
    try:
        sec, nanosec, frame_id, _ = _header(data)
    except (struct.error, UnicodeDecodeError) as err:
        raise CdrLayoutError(f"no std_msgs/Header at the start: {err}") from None
    return sec, nanosec, frame_id


def _little_endian(raw: bytes | memoryview) -> bytes:
    data = bytes(raw)
    if data[:2] != _LITTLE_ENDIAN_CDR:
        raise CdrLayoutError(f"not little-endian plain CDR (header {data[:4].hex()})")
    return data


def _aligned(pos: int, size: int) -> int:
    """``pos`` (an offset into the buffer) moved on to the next multiple of ``size``
    counted from the end of the encapsulation header."""
    return pos + (-(pos - _BASE)) % size


def _header(data: bytes) -> tuple[int, int, str, int]:
    """std_msgs/Header at the start: (stamp sec, nanosec, frame_id, offset after it)."""
    sec, nanosec = _STAMP.unpack_from(data, _BASE)
    frame_id, pos = _string(data, _BASE + _STAMP.size)
    return sec, nanosec, frame_id, pos


def _string(data: bytes, pos: int) -> tuple[str, int]:
    """The CDR string at ``pos`` (aligned to 4 first) and the offset after it."""
    pos = _aligned(pos, 4)
    (length,) = _U32.unpack_from(data, pos)
    end = pos + 4 + length
    if length == 0 or end > len(data) or data[end - 1] != 0:
        raise CdrLayoutError("CDR string overruns the buffer or lacks its terminating NUL")
    return data[pos + 4 : end - 1].decode(), end
