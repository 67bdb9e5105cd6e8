"""Tests of reading recordings (docs/bag-format.md) with the real rosbags library on real files."""

from __future__ import annotations

import itertools
import math
import random
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

from wheel_rail_adhesion.bag.reader import (
    DEFAULT_TOPICS,
    IncompleteRecordingError,
    Recording,
    RecordingError,
    Sample,
    joint_state_message,
    open_recording,
    twist_stamped_message,
    write_bag,
)
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED

REPO = Path(__file__).resolve().parents[2]
BUNDLED = sorted(p.parent for p in (REPO / "bags").glob("*/metadata.yaml"))
DRY_120 = REPO / "bags" / "rig_dry_120kmh"

JOINT_STATE = "sensor_msgs/msg/JointState"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
T0_NS = 1_765_500_000_000_000_000  # an epoch stamp like the bundled recordings' [ns]
STEP_NS = 5_000_000  # 200 Hz


# --- helpers --------------------------------------------------------------------------


def rig_messages(
    *,
    count: int = 20,
    axles: Sequence[str] = ("wheelset_1",),
    topics: Iterable[str] = ("/wheel_speed", "/vehicle_speed", "/brake_torque"),
    vehicle_type: str = TWIST_STAMPED,
) -> list[tuple[str, str, int, object]]:
    """``count`` messages per topic with a 1 ms receive delay: omega = 72 + i/100 rad/s per
    axle (+k for axle k), V = 33 m/s, T_b = 1000 + i N m."""
    wanted = set(topics)
    messages: list[tuple[str, str, int, object]] = []
    for i in range(count):
        stamp = T0_NS + i * STEP_NS
        received = stamp + 1_000_000
        if "/wheel_speed" in wanted:
            omega = [72.0 + i / 100 + k for k in range(len(axles))]
            msg = joint_state_message(stamp_ns=stamp, names=axles, velocity=omega)
            messages.append(("/wheel_speed", JOINT_STATE, received, msg))
        if "/vehicle_speed" in wanted:
            if vehicle_type == TWIST_STAMPED:
                msg = twist_stamped_message(stamp_ns=stamp, linear_x=33.0)
            else:
                msg = joint_state_message(stamp_ns=stamp, names=axles, velocity=[33.0])
            messages.append(("/vehicle_speed", vehicle_type, received + 1, msg))
        if "/brake_torque" in wanted:
            torque = [1000.0 + i] * len(axles)
            msg = joint_state_message(stamp_ns=stamp, names=axles, effort=torque)
            messages.append(("/brake_torque", JOINT_STATE, received + 2, msg))
    return messages


def copy_bundled(tmp_path: Path, source: Path = DRY_120) -> Path:
    target = tmp_path / source.name
    shutil.copytree(source, target)
    return target


def storage_file(bag: Path) -> Path:
    (path,) = [p for p in bag.iterdir() if p.suffix in {".mcap", ".db3"}]
    return path


def stamps(recording: Recording) -> list[float]:
    return [s.stamp for s in recording.samples()]


def by_channel(recording: Recording, channel: str) -> list[Sample]:
    return [s for s in recording.samples() if s.channel == channel]


@pytest.fixture(scope="module")
def dry_120() -> Recording:
    return open_recording(DRY_120)


# --- the bundled recordings -----------------------------------------------------------


def test_three_recordings_are_bundled() -> None:
    assert [p.name for p in BUNDLED] == [
        "rig_dry_120kmh",
        "rig_dry_to_wet_160kmh",
        "rig_wet_200kmh",
    ]


@pytest.mark.parametrize("bag", BUNDLED, ids=lambda p: p.name)
def test_bundled_counts_match_metadata(bag: Path) -> None:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    listed = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    recording = open_recording(bag)
    assert recording.complete and recording.stopped is None
    assert recording.warnings == ()
    assert recording.topic_message_counts == listed
    assert recording.topic_messages_read == listed
    assert recording.message_count == info["message_count"] == recording.messages_read
    assert recording.skipped == {}
    assert recording.sample_count == info["message_count"]  # one axle: one sample a message
    per_channel = {ch: len(by_channel(recording, ch)) for ch in DEFAULT_TOPICS}
    assert per_channel == {ch: listed[topic] for ch, topic in DEFAULT_TOPICS.items()}


def test_taken_samples_leave_the_counts_and_the_recording_without_them() -> None:
    recording = open_recording(BUNDLED[0])
    listed = list(recording.samples())
    taken = recording.take_samples()
    assert list(taken) == listed and len(taken) == recording.sample_count > 0
    assert list(recording.samples()) == []  # the caller holds them now, and frees them
    assert recording.take_samples() == ()
    assert recording.complete and recording.messages_read == recording.message_count


@pytest.mark.parametrize("bag", BUNDLED, ids=lambda p: p.name)
def test_bundled_facts(bag: Path) -> None:
    recording = open_recording(bag)
    assert recording.path == bag
    assert recording.rig_file == bag / "rig.yaml"
    assert recording.topics == {
        "/wheel_speed": JOINT_STATE,
        "/vehicle_speed": TWIST_STAMPED,
        "/brake_torque": JOINT_STATE,
    }
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert recording.duration == pytest.approx(info["duration"]["nanoseconds"] / 1e9)
    assert {s.axle for s in by_channel(recording, WHEEL_SPEED)} == {"wheelset_1"}
    assert {s.axle for s in by_channel(recording, VEHICLE_SPEED)} == {None}


@pytest.mark.parametrize("bag", BUNDLED, ids=lambda p: p.name)
def test_bundled_samples_in_stamp_order(bag: Path) -> None:
    times = stamps(open_recording(bag))
    assert all(a <= b for a, b in itertools.pairwise(times))


def test_header_stamp_not_receive_time(dry_120: Recording) -> None:
    # The first message received is a brake torque stamped 1765500102.000052637 s; the
    # vehicle speed stamped exactly ...102.000000000 s arrives third but sorts first.
    first = next(dry_120.samples())
    assert first.channel == VEHICLE_SPEED
    assert first.stamp == pytest.approx(1765500102.0, abs=1e-6)


# Noise of the simulated sensors (one standard deviation): omega 0.01 rad/s, V 0.003 m/s,
# T_b 100 N m (config/adhesion_estimator.yaml); five of them bound every sample.
TRUTH_COLUMNS = {
    WHEEL_SPEED: ("omega", 0.05),
    VEHICLE_SPEED: ("V", 0.015),
    BRAKE_TORQUE: ("Tb", 500.0),
}


@pytest.mark.parametrize("bag", BUNDLED, ids=lambda p: p.name)
def test_bundled_values_match_truth(bag: Path) -> None:
    truth = np.genfromtxt(bag / "truth.csv", delimiter=",", names=True)
    recording = open_recording(bag)
    for channel, (column, tolerance) in TRUTH_COLUMNS.items():
        samples = by_channel(recording, channel)
        t = np.array([s.stamp for s in samples])
        value = np.array([s.value for s in samples])
        error = value - np.interp(t, truth["t"], truth[column])
        assert np.max(np.abs(error)) < tolerance, channel
        assert abs(np.mean(error)) < tolerance / 10, channel


def test_a_few_truth_rows(dry_120: Recording) -> None:
    truth = np.genfromtxt(DRY_120 / "truth.csv", delimiter=",", names=True)
    wheel = by_channel(dry_120, WHEEL_SPEED)
    t = np.array([s.stamp for s in wheel])
    for row in truth[:: len(truth) // 7]:
        nearest = wheel[int(np.argmin(np.abs(t - row["t"])))]
        assert abs(nearest.stamp - row["t"]) < 2.5e-3  # 200 Hz
        assert nearest.value == pytest.approx(row["omega"], abs=0.05)


def test_sample_is_frozen_with_slots(dry_120: Recording) -> None:
    sample = next(dry_120.samples())
    assert not hasattr(sample, "__dict__")
    with pytest.raises(AttributeError):
        sample.value = 0.0  # type: ignore[misc]


def test_samples_can_be_iterated_again(dry_120: Recording) -> None:
    assert list(dry_120.samples()) == list(dry_120.samples())


# --- crafted bags ---------------------------------------------------------------------


def test_write_and_read_round_trip(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=10))
    assert sorted(p.name for p in bag.iterdir()) == ["bag.mcap", "metadata.yaml"]
    recording = open_recording(bag)
    assert recording.complete
    assert recording.rig_file is None
    assert recording.topic_messages_read == {t: 10 for t in DEFAULT_TOPICS.values()}
    wheel = by_channel(recording, WHEEL_SPEED)
    assert [s.value for s in wheel] == pytest.approx([72.0 + i / 100 for i in range(10)])
    assert wheel[3].stamp == pytest.approx((T0_NS + 3 * STEP_NS) / 1e9)
    torque = by_channel(recording, BRAKE_TORQUE)
    assert [s.value for s in torque] == pytest.approx([1000.0 + i for i in range(10)])
    assert {s.value for s in by_channel(recording, VEHICLE_SPEED)} == {33.0}


def test_sqlite3_storage(tmp_path: Path) -> None:
    messages = rig_messages(count=10)
    mcap = open_recording(write_bag(tmp_path / "m", messages))
    db3 = open_recording(write_bag(tmp_path / "s", messages, storage="sqlite3"))
    assert storage_file(tmp_path / "s").suffix == ".db3"
    assert list(db3.samples()) == list(mcap.samples())


def test_rig_file_beside_metadata_is_found(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=2))
    shutil.copy(DRY_120 / "rig.yaml", bag / "rig.yaml")
    assert open_recording(bag).rig_file == bag / "rig.yaml"


def test_jittered_receive_order_is_sorted_by_header_stamp(tmp_path: Path) -> None:
    messages = rig_messages(count=50)
    rng = random.Random(7)
    jittered = [
        (topic, msgtype, received + rng.randrange(0, 30_000_000), msg)
        for topic, msgtype, received, msg in messages
    ]
    recording = open_recording(write_bag(tmp_path / "bag", jittered))
    times = stamps(recording)
    assert times == sorted(times)
    wheel = [s.value for s in by_channel(recording, WHEEL_SPEED)]
    assert wheel == pytest.approx([72.0 + i / 100 for i in range(50)])


def test_multi_axle_joint_state_gives_a_sample_per_axle(tmp_path: Path) -> None:
    axles = ("wheelset_1", "wheelset_2", "wheelset_3")
    recording = open_recording(write_bag(tmp_path / "bag", rig_messages(count=4, axles=axles)))
    wheel = by_channel(recording, WHEEL_SPEED)
    assert len(wheel) == 4 * 3
    assert [s.axle for s in wheel[:3]] == list(axles)
    assert [s.value for s in wheel[:3]] == pytest.approx([72.0, 73.0, 74.0])
    assert len({s.stamp for s in wheel[:3]}) == 1
    torque = by_channel(recording, BRAKE_TORQUE)
    assert {s.axle for s in torque} == set(axles)
    assert len(by_channel(recording, VEHICLE_SPEED)) == 4
    assert recording.sample_count == 4 * 3 * 2 + 4


def test_non_finite_values_are_skipped_and_counted(tmp_path: Path) -> None:
    messages = rig_messages(count=10, axles=("a1", "a2"))
    bad_stamp = T0_NS + 10 * STEP_NS
    messages += [
        (
            "/wheel_speed",
            JOINT_STATE,
            bad_stamp,
            joint_state_message(stamp_ns=bad_stamp, names=["a1", "a2"], velocity=[math.nan, 1.0]),
        ),
        (
            "/brake_torque",
            JOINT_STATE,
            bad_stamp,
            joint_state_message(
                stamp_ns=bad_stamp, names=["a1", "a2"], effort=[math.inf, -math.inf]
            ),
        ),
        (
            "/vehicle_speed",
            TWIST_STAMPED,
            bad_stamp,
            twist_stamped_message(stamp_ns=bad_stamp, linear_x=math.nan),
        ),
    ]
    recording = open_recording(write_bag(tmp_path / "bag", messages))
    assert recording.complete
    assert recording.skipped == {
        "/wheel_speed: non-finite velocity": 1,
        "/brake_torque: non-finite effort": 2,
        "/vehicle_speed: non-finite twist.linear.x": 1,
    }
    assert recording.skipped_total == 4
    assert all(math.isfinite(s.value) for s in recording.samples())
    last_wheel = by_channel(recording, WHEEL_SPEED)[-1]
    assert (last_wheel.axle, last_wheel.value) == ("a2", 1.0)  # the finite entry is kept


def test_empty_and_mismatched_arrays_are_skipped_and_counted(tmp_path: Path) -> None:
    stamp = T0_NS + 100 * STEP_NS
    bad = [
        joint_state_message(stamp_ns=stamp, names=[], velocity=[]),
        joint_state_message(stamp_ns=stamp, names=["wheelset_1"], velocity=[]),
        joint_state_message(stamp_ns=stamp, names=["a1", "a2"], velocity=[1.0]),
        joint_state_message(stamp_ns=stamp, names=[""], velocity=[1.0]),
        # a wheel speed sent in effort instead of velocity
        joint_state_message(stamp_ns=stamp, names=["wheelset_1"], effort=[72.0]),
    ]
    messages = rig_messages(count=3) + [("/wheel_speed", JOINT_STATE, stamp, m) for m in bad]
    recording = open_recording(write_bag(tmp_path / "bag", messages))
    assert recording.skipped == {
        "/wheel_speed: empty name": 1,
        "/wheel_speed: empty velocity": 2,
        "/wheel_speed: 2 names but 1 velocity values": 1,
        "/wheel_speed: empty axle name": 1,
    }
    assert len(by_channel(recording, WHEEL_SPEED)) == 3
    assert recording.topic_messages_read["/wheel_speed"] == 8


def test_undecodable_message_is_skipped_and_counted(tmp_path: Path) -> None:
    # Write with rosbags directly: one /wheel_speed record whose bytes hold no JointState.
    store = get_typestore(Stores.ROS2_JAZZY)
    target = tmp_path / "garbled"
    with Writer(target, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {
            topic: writer.add_connection(topic, msgtype, typestore=store)
            for topic, msgtype in [
                ("/wheel_speed", JOINT_STATE),
                ("/vehicle_speed", TWIST_STAMPED),
                ("/brake_torque", JOINT_STATE),
            ]
        }
        for topic, msgtype, received, msg in rig_messages(count=5):
            writer.write(connections[topic], received, store.serialize_cdr(msg, msgtype))
        writer.write(connections["/wheel_speed"], T0_NS + 10**9, b"\x00\x01\x00\x00garbage")
    recording = open_recording(target)
    assert recording.complete
    assert recording.skipped == {"/wheel_speed: undecodable message": 1}
    assert recording.topic_messages_read["/wheel_speed"] == 6
    assert len(by_channel(recording, WHEEL_SPEED)) == 5


def test_custom_topic_names(tmp_path: Path) -> None:
    renamed = {"/wheel_speed": "/rig/omega", "/vehicle_speed": "/rig/v", "/brake_torque": "/rig/tb"}
    messages = [(renamed[t], ty, r, m) for t, ty, r, m in rig_messages(count=5)]
    bag = write_bag(tmp_path / "bag", messages)
    with pytest.raises(RecordingError, match="/wheel_speed"):
        open_recording(bag)
    recording = open_recording(
        bag,
        wheel_speed_topic="/rig/omega",
        vehicle_speed_topic="/rig/v",
        brake_torque_topic="/rig/tb",
    )
    assert recording.sample_count == 15
    assert recording.topic_messages_read == {"/rig/omega": 5, "/rig/v": 5, "/rig/tb": 5}


def test_same_topic_for_two_channels_is_rejected(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=2))
    with pytest.raises(RecordingError, match="three different topics"):
        open_recording(bag, brake_torque_topic="/wheel_speed")


def test_extra_topics_are_listed_and_ignored(tmp_path: Path) -> None:
    extra = ("/clock_like", JOINT_STATE, T0_NS, joint_state_message(stamp_ns=T0_NS, names=["x"]))
    recording = open_recording(write_bag(tmp_path / "bag", [*rig_messages(count=3), extra]))
    assert recording.topics["/clock_like"] == JOINT_STATE
    assert recording.sample_count == 9
    assert recording.message_count == 10


# --- bad input: whole-recording problems ----------------------------------------------


def test_missing_topic(tmp_path: Path) -> None:
    messages = rig_messages(count=5, topics=["/wheel_speed", "/vehicle_speed"])
    bag = write_bag(tmp_path / "bag", messages)
    with pytest.raises(RecordingError, match=r"required topic /brake_torque .* missing") as info:
        open_recording(bag)
    assert str(bag) in str(info.value)
    assert "/wheel_speed" in str(info.value)  # lists what was found


def test_wrong_message_type(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=5, vehicle_type=JOINT_STATE))
    with pytest.raises(
        RecordingError,
        match=r"/vehicle_speed .* has type sensor_msgs/msg/JointState, "
        r"expected geometry_msgs/msg/TwistStamped",
    ):
        open_recording(bag)


def test_no_such_folder(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="no such recording"):
        open_recording(tmp_path / "missing")


def test_not_a_directory(tmp_path: Path) -> None:
    path = tmp_path / "random.mcap"
    path.write_bytes(random.Random(1).randbytes(4096))
    with pytest.raises(RecordingError, match="not a directory"):
        open_recording(path)


def test_folder_without_metadata(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    (bag / "metadata.yaml").unlink()
    with pytest.raises(RecordingError, match=r"no metadata\.yaml"):
        open_recording(bag)


@pytest.mark.parametrize(
    "content",
    [
        random.Random(2).randbytes(2000),
        b"rosbag2_bagfile_information: [unclosed\n",
        b"",
        b"- just\n- a list\n",
        b"rosbag2_bagfile_information:\n  version: 9\n",
    ],
    ids=["random-bytes", "bad-yaml", "empty", "list", "keys-missing"],
)
def test_corrupt_metadata(tmp_path: Path, content: bytes) -> None:
    bag = copy_bundled(tmp_path)
    (bag / "metadata.yaml").write_bytes(content)
    with pytest.raises(RecordingError) as info:
        open_recording(bag)
    assert not isinstance(info.value, IncompleteRecordingError)
    assert str(bag) in str(info.value)
    assert "\n" not in str(info.value)


def test_storage_file_missing(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    storage_file(bag).unlink()
    with pytest.raises(RecordingError, match="missing"):
        open_recording(bag)


def test_storage_file_of_random_bytes(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    storage_file(bag).write_bytes(random.Random(3).randbytes(100_000))
    with pytest.raises(RecordingError, match="magic") as info:
        open_recording(bag)
    assert not isinstance(info.value, IncompleteRecordingError)
    assert str(bag) in str(info.value)


def test_empty_storage_file(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    storage_file(bag).write_bytes(b"")
    with pytest.raises(RecordingError, match="empty"):
        open_recording(bag)


def test_random_bytes_sqlite3(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=5), storage="sqlite3")
    storage_file(bag).write_bytes(random.Random(4).randbytes(8192))
    with pytest.raises(RecordingError, match="database"):
        open_recording(bag)


# --- bad input: damaged storage keeps what it can --------------------------------------


def truncate(path: Path, size: int) -> None:
    with path.open("r+b") as stream:
        stream.truncate(size)


@pytest.mark.parametrize("fraction", [0.3, 0.5, 0.8])
def test_truncated_mcap_keeps_the_samples_before_the_cut(
    tmp_path: Path, dry_120: Recording, fraction: float
) -> None:
    bag = copy_bundled(tmp_path)
    mcap = storage_file(bag)
    size = mcap.stat().st_size
    truncate(mcap, int(size * fraction))

    with pytest.raises(IncompleteRecordingError, match="truncated") as info:
        open_recording(bag)
    message = str(info.value)
    assert str(bag) in message and "\n" not in message
    assert f"truncated at byte {int(size * fraction)}" in message
    partial = info.value.recording
    assert not partial.complete
    assert 0 < partial.messages_read < dry_120.messages_read
    # roughly the share of the file that is left, and every sample is a real one
    assert partial.messages_read > 0.9 * fraction * dry_120.messages_read
    assert set(partial.samples()) <= set(dry_120.samples())
    times = stamps(partial)
    assert times == sorted(times)

    again = open_recording(bag, allow_partial=True)
    assert again.stopped == partial.stopped
    assert list(again.samples()) == list(partial.samples())


def test_mcap_cut_in_the_last_record_loses_no_message(tmp_path: Path, dry_120: Recording) -> None:
    bag = copy_bundled(tmp_path)
    mcap = storage_file(bag)
    truncate(mcap, mcap.stat().st_size - 10)  # the footer is gone, the data section intact
    recording = open_recording(bag)
    assert recording.complete
    assert list(recording.samples()) == list(dry_120.samples())
    assert recording.warnings and "records scanned" in recording.warnings[0]


def test_mcap_cut_inside_the_header(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    truncate(storage_file(bag), 30)
    with pytest.raises(RecordingError, match="cannot read recording") as info:
        open_recording(bag)
    assert not isinstance(info.value, IncompleteRecordingError)


def test_mcap_cut_before_any_message(tmp_path: Path) -> None:
    bag = copy_bundled(tmp_path)
    truncate(storage_file(bag), 400)
    with pytest.raises(IncompleteRecordingError, match="read 0 of 14938") as info:
        open_recording(bag)
    assert info.value.recording.sample_count == 0


def test_corrupt_chunk_in_an_intact_file(tmp_path: Path, dry_120: Recording) -> None:
    bag = copy_bundled(tmp_path)
    mcap = storage_file(bag)
    with mcap.open("r+b") as stream:  # footer and index intact, a chunk garbled mid-way
        stream.seek(500_000)
        stream.write(random.Random(5).randbytes(1000))
    with pytest.raises(IncompleteRecordingError) as info:
        open_recording(bag)
    partial = info.value.recording
    assert 0 < partial.messages_read < dry_120.messages_read
    assert "corrupt" in str(info.value)
    assert set(partial.samples()) <= set(dry_120.samples())


def test_truncated_sqlite3_reports_where_it_stopped(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=2000), storage="sqlite3")
    db3 = storage_file(bag)
    truncate(db3, db3.stat().st_size - 2000)  # sqlite still opens it, then fails mid-way
    with pytest.raises(IncompleteRecordingError, match="malformed") as info:
        open_recording(bag)
    assert str(bag) in str(info.value)
    partial = info.value.recording
    assert 0 < partial.messages_read < 6000
    assert partial.sample_count == partial.messages_read


# --- write_bag ------------------------------------------------------------------------


def test_write_bag_refuses_to_overwrite(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=1))
    with pytest.raises(WriterError, match="exists"):
        write_bag(bag, rig_messages(count=1))


def test_write_bag_unknown_storage(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="storage"):
        write_bag(tmp_path / "bag", [], storage="csv")  # type: ignore[arg-type]


def test_write_bag_rejects_two_types_on_one_topic(tmp_path: Path) -> None:
    js = joint_state_message(stamp_ns=T0_NS, names=["a"], velocity=[1.0])
    tw = twist_stamped_message(stamp_ns=T0_NS, linear_x=1.0)
    with pytest.raises(ValueError, match="/x written as"):
        write_bag(
            tmp_path / "bag", [("/x", JOINT_STATE, T0_NS, js), ("/x", TWIST_STAMPED, T0_NS, tw)]
        )


def test_write_bag_metadata_is_version_9_mcap(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", rig_messages(count=3))
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    assert counts == {"/wheel_speed": 3, "/vehicle_speed": 3, "/brake_torque": 3}
