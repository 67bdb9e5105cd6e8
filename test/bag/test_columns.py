"""A run of one layout read as arrays gives the numbers the message-by-message reader
gives, bit for bit; a message of another layout is left to that reader."""

from __future__ import annotations

from functools import partial

import pytest
from conftest import BAGS, RECORDINGS
from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag.cdr import (
    joint_state_fields,
    joint_state_layout,
    twist_layout,
    twist_linear_x,
)
from wheel_rail_adhesion.bag.columns import read_run
from wheel_rail_adhesion.bag.writer import (
    joint_state_message,
    ros2_typestore,
)
from wheel_rail_adhesion.contract import JOINT_STATE, JOINT_STATE_FIELD, TWIST_STAMPED
from wheel_rail_adhesion.estimation.samples import seconds_of

STORE = ros2_typestore()


def _topics(name: str) -> dict[str, tuple[str, list[bytes]]]:
    out: dict[str, tuple[str, list[bytes]]] = {}
    with Reader(BAGS / name) as reader:
        for connection, _, raw in reader.messages():
            out.setdefault(connection.topic, (connection.msgtype, []))[1].append(bytes(raw))
    return out


@pytest.mark.parametrize("name", RECORDINGS)
def test_a_run_reads_every_bundled_message_as_the_message_reader_does(name: str) -> None:
    for topic, (msgtype, raws) in _topics(name).items():
        if msgtype == TWIST_STAMPED:
            run = read_run(raws, twist_layout)
            expected = [twist_linear_x(raw) for raw in raws]
            rows = [(sec, nanosec, [x]) for sec, nanosec, x in expected]
        else:
            array = JOINT_STATE_FIELD[topic.strip("/")]
            run = read_run(raws, partial(joint_state_layout, array=array))
            fields = [joint_state_fields(raw, array) for raw in raws]
            rows = [(f.sec, f.nanosec, f.values) for f in fields]
            assert run is not None and list(run.names) == fields[0].names
        assert run is not None
        assert run.indices.tolist() == list(range(len(raws)))  # one layout throughout
        stamps = [seconds_of(sec, nanosec) for sec, nanosec, _ in rows]
        assert run.stamps.tolist() == stamps  # the same float arithmetic, bit for bit
        assert run.values.tolist() == [values for _, _, values in rows]


def _raw(stamp_ns: int, names: list[str], velocity: list[float], frame_id: str = "") -> bytes:
    msg = joint_state_message(stamp_ns=stamp_ns, names=names, velocity=velocity, frame_id=frame_id)
    return bytes(STORE.serialize_cdr(msg, JOINT_STATE))


def test_a_message_of_another_layout_is_left_to_the_message_reader() -> None:
    """Another axle name, another frame_id of the same length, another number of axles,
    padding bytes that differ: not the run's layout, so not in the run."""
    layout_of = partial(joint_state_layout, array="velocity")
    raws = [_raw(10**18 + i, ["wheelset_1"], [70.0 + i]) for i in range(6)]
    raws[1] = _raw(10**18 + 1, ["wheelset_2"], [71.0])
    raws[2] = _raw(10**18 + 2, ["wheelset_1"], [72.0], frame_id="rig")
    raws[3] = _raw(10**18 + 3, ["wheelset_1", "wheelset_2"], [73.0, 74.0])
    padded = bytearray(raws[4])
    padding = len(b"\x00\x01\x00\x00") + 8 + 4 + 1  # the frame_id "" ends on a NUL at 17
    padded[padding] = 0xFF  # a padding byte before the name count
    raws[4] = bytes(padded)
    run = read_run(raws, layout_of)
    assert run is not None
    assert run.indices.tolist() == [0, 5]
    assert run.values.tolist() == [[70.0], [75.0]]
    assert read_run([], layout_of) is None
    big_endian = bytes(
        STORE.serialize_cdr(
            joint_state_message(stamp_ns=1, names=["a"], velocity=[1.0]),
            JOINT_STATE,
            little_endian=False,
        )
    )
    assert read_run([big_endian, *raws], layout_of) is None  # the first is not plain CDR
