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
_STAMP_BYTES = (_BASE, _BASE + _STAMP.size)
"""Byte range of ``header.stamp``: the header is the first field of every input message."""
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
    data = _little_endian(raw)
    sec, nanosec, names, (pos, count), _ = _joint_state(data, array)
    return JointStateFields(sec, nanosec, names, list(struct.unpack_from(f"<{count}d", data, pos)))


def joint_state_layout(raw: bytes | memoryview, array: str) -> Layout:
    """The :class:`Layout` of a serialised ``sensor_msgs/msg/JointState``, the float64
    array ``array`` as its values."""
    data = _little_endian(raw)
    _, _, names, values, arrays = _joint_state(data, array)
    return Layout(len(data), _BASE, *values, (_STAMP_BYTES, *arrays), tuple(names))


def _joint_state(
    data: bytes, array: str
) -> tuple[int, int, list[str], tuple[int, int], list[tuple[int, int]]]:
    """(stamp sec, nanosec, name[], (offset, count) of ``array``'s float64s, the byte
    ranges of all three arrays) of a JointState's little-endian CDR ``data``."""
    if array not in _JOINT_ARRAYS:
        raise ValueError(f"JointState has no float64 array {array!r}; it has {_JOINT_ARRAYS}")
    try:
        sec, nanosec, _, pos = _header(data)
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
    return sec, nanosec, names, values, arrays


def twist_linear_x(raw: bytes | memoryview) -> tuple[int, int, float]:
    """(``header.stamp.sec``, ``.nanosec``, ``twist.linear.x`` [m/s]) of a serialised
    ``geometry_msgs/msg/TwistStamped``."""
    sec, nanosec, _, x = _twist(_little_endian(raw))
    return sec, nanosec, x


def twist_layout(raw: bytes | memoryview) -> Layout:
    """The :class:`Layout` of a serialised ``geometry_msgs/msg/TwistStamped``, its value
    ``twist.linear.x``."""
    data = _little_endian(raw)
    pos = _twist(data)[2]
    return Layout(len(data), _BASE, pos, 1, (_STAMP_BYTES, (pos, pos + _TWIST.size)), ())


def _twist(data: bytes) -> tuple[int, int, int, float]:
    """(stamp sec, nanosec, offset of the twist, ``twist.linear.x``) of a TwistStamped's
    little-endian CDR ``data``."""
    try:
        sec, nanosec, _, pos = _header(data)
        pos = _aligned(pos, 8)
        twist = _TWIST.unpack_from(data, pos)  # linear, angular: all six
    except (struct.error, UnicodeDecodeError) as err:
        raise CdrLayoutError(f"not a TwistStamped's CDR layout: {err}") from None
    return sec, nanosec, pos, twist[0]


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
