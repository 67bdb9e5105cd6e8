"""Tests of replay_writer: the replay's files written by a child process, and its failures."""

from __future__ import annotations

import csv
import signal
import time
from pathlib import Path

import pytest
from conftest import clean_run
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag import messages as ros_messages
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.replay import writer as replay_writer
from wheel_rail_adhesion.replay.plot import ReplayFigure, draw_replay
from wheel_rail_adhesion.replay.writer import (
    BAG_NAME,
    BATCH,
    CSV_COLUMNS,
    CSV_NAME,
    BackgroundWriter,
    ReplayFiles,
    WriterError,
)

ESTIMATES = [
    o for o in clean_run("rig_dry_120kmh", "polach_exponential") if isinstance(o, AdhesionEstimate)
][:300]
DIAGNOSTIC = (ros_messages.DIAGNOSTICS_TOPIC, 1_765_500_000_000_000_000, b"\x00\x01\x00\x00")


def rows(out_dir: Path) -> list[list[str]]:
    with (out_dir / CSV_NAME).open(newline="") as f:
        return list(csv.reader(f))


def bag_content(out_dir: Path) -> list[tuple[str, int, bytes]]:
    with Reader(out_dir / BAG_NAME) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


def write_in_process(out_dir: Path) -> None:
    files = ReplayFiles(out_dir)
    files.write([*ESTIMATES[:100], DIAGNOSTIC])
    files.write(ESTIMATES[100:])
    files.close()


def test_files_hold_a_row_and_two_messages_per_estimate(tmp_path: Path) -> None:
    write_in_process(tmp_path)
    table = rows(tmp_path)
    assert table[0] == list(CSV_COLUMNS) and len(table) == 1 + len(ESTIMATES)
    assert [float(x) for x in table[1][2:8]] == [getattr(ESTIMATES[0], c) for c in CSV_COLUMNS[2:8]]
    content = bag_content(tmp_path)
    limits = [raw for topic, _, raw in content if topic == "/adhesion_limit"]
    assert limits[7] == ros_messages.serialize(ros_messages.limit_message(ESTIMATES[7]))
    assert len(limits) == len(ESTIMATES)
    assert sum(topic == "/diagnostics" for topic, _, _ in content) == 1


def test_the_bag_alone_defines_the_typed_estimates(tmp_path: Path) -> None:
    """Any MCAP tool reads the fields: AnyReader without a typestore of its own decodes
    /adhesion_estimate from the definitions stored in the bag."""
    write_in_process(tmp_path)
    with AnyReader([tmp_path / BAG_NAME]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types == {
            "/adhesion_limit": "geometry_msgs/msg/Vector3Stamped",
            "/adhesion_estimate": "wheel_rail_adhesion_msgs/msg/AdhesionEstimate",
            "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
        }
        estimate_connection = next(c for c in reader.connections if c.topic == "/adhesion_estimate")
        assert "float64 adhesion_limit_std" in estimate_connection.msgdef.data
        typed = [
            reader.deserialize(raw, c.msgtype)
            for c, _, raw in reader.messages(connections=[estimate_connection])
        ]
    assert len(typed) == len(ESTIMATES)
    assert typed[5].adhesion_limit == ESTIMATES[5].adhesion_limit
    assert typed[5].status == ros_messages.ESTIMATE_STATUS[ESTIMATES[5].status]
    assert [ros_messages.estimates_from_message(m)[0] for m in typed] == ESTIMATES


def test_background_writer_writes_the_same_files(tmp_path: Path) -> None:
    write_in_process(tmp_path / "here")
    writer = BackgroundWriter()
    writer.open(tmp_path / "child")
    for e in ESTIMATES[:100]:
        writer.add(e)
    writer.message(*DIAGNOSTIC)
    writer.flush()
    for e in ESTIMATES[100:]:
        writer.add(e)
    writer.close()
    writer.close()  # a second close does nothing
    assert (tmp_path / "child" / CSV_NAME).read_bytes() == (
        tmp_path / "here" / CSV_NAME
    ).read_bytes()
    assert bag_content(tmp_path / "child") == bag_content(tmp_path / "here")


def test_the_child_draws_the_figure_after_the_estimates_and_reports_a_failed_one(
    tmp_path: Path,
) -> None:
    """The figure drawn by the child is the figure drawn here; a figure that cannot be
    written (its folder missing) is one WriterError, and the files are complete anyway."""
    figure = ReplayFigure("test", 0.0, ())
    draw_replay(tmp_path / "here.png", figure)
    writer = BackgroundWriter()
    writer.open(tmp_path / "child")
    for e in ESTIMATES:
        writer.add(e)
    writer.draw(tmp_path / "child" / "replay.png", figure)
    writer.close()
    assert (tmp_path / "child" / "replay.png").read_bytes() == (tmp_path / "here.png").read_bytes()
    assert len(rows(tmp_path / "child")) == 1 + len(ESTIMATES)
    failing = BackgroundWriter()
    failing.open(tmp_path / "failing")
    for e in ESTIMATES:
        failing.add(e)
    failing.draw(tmp_path / "missing" / "replay.png", figure)
    with pytest.raises(WriterError, match=r"writing the replay outputs failed: .*missing"):
        failing.close()
    assert len(rows(tmp_path / "failing")) == 1 + len(ESTIMATES)


def test_unwritable_output_directory_is_one_clear_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    writer = BackgroundWriter()
    with pytest.raises(WriterError, match=r"writing the replay outputs failed: .*file"):
        writer.open(blocker / "out")
    with pytest.raises(WriterError):
        writer.close()
    assert writer._process.poll() is not None  # the child is gone


def test_a_killed_writer_is_reported_and_keeps_its_flushed_batches(tmp_path: Path) -> None:
    writer = BackgroundWriter()
    writer.open(tmp_path)
    for e in ESTIMATES[: 2 * BATCH]:
        writer.add(e)
    writer.flush()
    deadline = time.monotonic() + 30.0
    while len(rows(tmp_path)) < 1 + 2 * BATCH and time.monotonic() < deadline:
        time.sleep(0.01)  # the child flushes the CSV after every batch
    writer._process.send_signal(signal.SIGKILL)
    writer._process.wait()
    with pytest.raises(WriterError, match="stopped"):
        for e in ESTIMATES:
            writer.add(e)
        writer.close()
    assert len(rows(tmp_path)) == 1 + 2 * BATCH


def test_the_child_closes_the_bag_when_the_replay_vanishes(tmp_path: Path) -> None:
    writer = BackgroundWriter()
    writer.open(tmp_path)
    for e in ESTIMATES[:BATCH]:
        writer.add(e)
    writer._process.stdin.close()  # as if the replay's process had died
    assert writer._process.wait(timeout=30) == 0
    assert len(rows(tmp_path)) == 1 + BATCH
    assert sum(t == "/adhesion_limit" for t, _, _ in bag_content(tmp_path)) == BATCH


def test_the_child_runs_this_package_even_beside_another_checkout(
    tmp_path: Path, monkeypatch
) -> None:
    decoy = tmp_path / "checkout" / "wheel_rail_adhesion"
    decoy.mkdir(parents=True)
    (decoy / "__init__.py").write_text("raise ImportError('the decoy was imported')\n")
    monkeypatch.chdir(decoy.parent)
    writer = BackgroundWriter()
    writer.open(tmp_path / "out")
    for e in ESTIMATES[:10]:
        writer.add(e)
    writer.close()
    assert len(rows(tmp_path / "out")) == 11


def test_a_child_that_cannot_start_is_one_line_without_traceback(
    tmp_path: Path, monkeypatch, capfd
) -> None:
    monkeypatch.setattr(replay_writer, "_CHILD", "raise ImportError('no numpy here')")
    writer = BackgroundWriter()
    with pytest.raises(WriterError, match=r"stopped \(exit code 1\): ImportError: no numpy"):
        writer.open(tmp_path / "out")
    with pytest.raises(WriterError):
        writer.close()
    assert "Traceback" not in capfd.readouterr().err


def test_a_writer_never_opened_writes_nothing(tmp_path: Path) -> None:
    writer = BackgroundWriter()
    writer.close()
    assert writer._process.returncode == 0 and not any(tmp_path.iterdir())
