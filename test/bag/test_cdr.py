"""The CDR field readers agree with rosbags' full deserialisation, and refuse what they
do not read (the reader then falls back to rosbags)."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from conftest import BAGS, ESTIMATE, RECORDINGS
from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag.cdr import (
    CdrLayoutError,
    header_fields,
    joint_state_fields,
    twist_linear_x,
)
from wheel_rail_adhesion.bag.messages import limit_message, serialize
from wheel_rail_adhesion.bag.writer import joint_state_message, ros2_typestore
from wheel_rail_adhesion.contract import JOINT_STATE, TWIST_STAMPED

STORE = ros2_typestore()


def _expected_joint(raw: bytes, array: str) -> tuple[int, int, list[str], list[float]]:
    msg = STORE.deserialize_cdr(raw, JOINT_STATE)
    return msg.header.stamp.sec, msg.header.stamp.nanosec, list(msg.name), list(getattr(msg, array))


@pytest.mark.parametrize("name", RECORDINGS)
def test_every_message_of_the_bundled_recordings_reads_as_rosbags_reads_it(name: str) -> None:
    checked = 0
    with Reader(BAGS / name) as reader:
        for connection, _, raw in reader.messages():
            if connection.msgtype == JOINT_STATE:
                for array in ("position", "velocity", "effort"):
                    got = joint_state_fields(raw, array)
                    assert (got.sec, got.nanosec, got.names, got.values) == _expected_joint(
                        raw, array
                    )
            else:
                assert connection.msgtype == TWIST_STAMPED
                msg = STORE.deserialize_cdr(raw, TWIST_STAMPED)
                stamp = msg.header.stamp
                assert twist_linear_x(raw) == (stamp.sec, stamp.nanosec, msg.twist.linear.x)
            checked += 1
    assert checked > 9_000


def test_every_padding_case_of_names_frame_ids_and_arrays() -> None:
    """Names and frame ids of every length mod 4 (and non-ASCII), arrays empty or not:
    each moves the alignment of what follows."""
    names = ["", "a", "ab", "abc", "wheelset_1", "räder_2"]
    for frame_id, count, with_velocity in itertools.product(names, (0, 1, 2, 3), (True, False)):
        axles = [f"{n}x{i}" for i, n in enumerate(names[:count])]
        values = [0.5 + i for i in range(count)]
        msg = joint_state_message(
            stamp_ns=1_700_000_000_123_456_789,
            names=axles,
            velocity=values if with_velocity else (),
            effort=[] if with_velocity else values,
            frame_id=frame_id,
        )
        msg.position = np.arange(count % 2, dtype=np.float64)  # odd counts shift effort
        raw = bytes(STORE.serialize_cdr(msg, JOINT_STATE))
        for array in ("position", "velocity", "effort"):
            got = joint_state_fields(raw, array)
            assert (got.sec, got.nanosec, got.names, got.values) == _expected_joint(raw, array)


def test_what_it_does_not_read_is_refused_not_misread() -> None:
    msg = joint_state_message(stamp_ns=10**18, names=["wheelset_1"], velocity=[72.0])
    raw = bytes(STORE.serialize_cdr(msg, JOINT_STATE))
    big_endian = bytes(STORE.serialize_cdr(msg, JOINT_STATE, little_endian=False))
    assert joint_state_fields(raw, "velocity").values == [72.0]
    with pytest.raises(CdrLayoutError, match="little-endian"):
        joint_state_fields(big_endian, "velocity")
    for cut in (3, 10, len(raw) - 4):  # truncated inside the header, a name, the array
        with pytest.raises(CdrLayoutError):
            joint_state_fields(raw[:cut], "velocity")
    no_nul = raw.replace(b"wheelset_1\x00", b"wheelset_1!")
    with pytest.raises(CdrLayoutError, match="NUL"):
        joint_state_fields(no_nul, "velocity")
    with pytest.raises(CdrLayoutError):
        twist_linear_x(raw[:20])
    with pytest.raises(ValueError, match="no float64 array"):
        joint_state_fields(raw, "name")


def test_the_header_of_an_output_message_is_its_axle_and_stamp() -> None:
    for frame_id in ("", "a", "wheelset_12", "räder"):
        raw = serialize(limit_message(replace(ESTIMATE, axle=frame_id)))
        msg = STORE.deserialize_cdr(raw, "geometry_msgs/msg/Vector3Stamped")
        stamp = msg.header.stamp
        assert header_fields(raw) == (stamp.sec, stamp.nanosec, frame_id)
    with pytest.raises(CdrLayoutError):
        header_fields(raw[:10])
