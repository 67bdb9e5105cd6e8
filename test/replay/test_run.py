"""The offline replay: real recordings in, estimates.csv / output bag / replay.png out, and the
command line run as a subprocess on damaged and wrong recordings."""

from __future__ import annotations

import csv
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import claims
import pytest
import yaml
from conftest import BAGS, recording_samples
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

from wheel_rail_adhesion.bag.diagnostics import level_name
from wheel_rail_adhesion.bag.messages import estimates_from_message
from wheel_rail_adhesion.bag.reader import (
    joint_state_message,
    open_recording,
    ros2_typestore,
    write_bag,
)
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.estimation import estimator as estimator_module
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AdhesionEstimator
from wheel_rail_adhesion.replay.run import (
    CSV_COLUMNS,
    ReplayError,
    ReplaySummary,
    replay,
)

REPO = Path(__file__).resolve().parents[2]
RECORDING = "rig_dry_120kmh"
OUTPUT_TOPICS = {
    "/adhesion_limit": "geometry_msgs/msg/Vector3Stamped",
    "/adhesion_estimate": "wheel_rail_adhesion_msgs/msg/AdhesionEstimate",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def run_cli(*args: str | Path, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    env = os.environ | {"PYTHONPATH": str(REPO)}
    return subprocess.run(
        [sys.executable, "-m", "wheel_rail_adhesion", "replay", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
    )


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def bag_messages(path: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {}
    with Reader(path) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == OUTPUT_TOPICS
        for connection, _, raw in reader.messages():
            out.setdefault(connection.topic, []).append(raw)
    return out


def estimates_of(outputs) -> list[AdhesionEstimate]:
    return [o for o in outputs if isinstance(o, AdhesionEstimate)]


def estimator_outputs(samples, bag: Path = BAGS / RECORDING) -> list[AdhesionEstimate]:
    """The estimates of a fresh estimator, configured from ``bag``'s rig.yaml as the replay
    (and the node) configure it, over ``samples`` in order, flushed at the end."""
    estimator = AdhesionEstimator(*load_configuration(bag, None, None))
    outputs = [o for s in samples for o in estimator.add(s)] + estimator.flush()
    return estimates_of(outputs)


@pytest.fixture(scope="module")
def expected() -> list[AdhesionEstimate]:
    return estimator_outputs(recording_samples(RECORDING))


TEXT_COLUMNS = ("axle", "friction_law", "status", "surface_change")
"""The columns of estimates.csv that hold the estimate's field as its text."""


def assert_rows_equal(rows: list[list[str]], estimates: list[AdhesionEstimate]) -> None:
    """Rows equal the estimates: stamps and names exactly, values to 1e-9 (in another
    process numpy's SIMD sums may round the last bit differently)."""
    assert len(rows) == len(estimates)
    numbers = [c for c in CSV_COLUMNS[2:] if c not in TEXT_COLUMNS]
    at = {c: CSV_COLUMNS.index(c) for c in CSV_COLUMNS}
    for row, e in zip(rows, estimates, strict=True):
        assert float(row[0]) == e.stamp
        assert [row[at[c]] for c in TEXT_COLUMNS] == [str(getattr(e, c)) for c in TEXT_COLUMNS]
        assert [float(row[at[c]]) for c in numbers] == pytest.approx(
            [getattr(e, c) for c in numbers], rel=1e-9, abs=1e-12
        )


# --- the replay of a bundled recording ----------------------------------------------------


@pytest.fixture(scope="module")
def replayed(tmp_path_factory: pytest.TempPathFactory) -> ReplaySummary:
    out = tmp_path_factory.mktemp("replay") / RECORDING
    return replay(BAGS / RECORDING, params=None, law=None, out_dir=out, progress=False)


def test_csv_has_exactly_the_columns_and_the_estimators_outputs(
    replayed: ReplaySummary, expected: list[AdhesionEstimate]
) -> None:
    header, rows = read_csv(replayed.estimates_csv)
    assert header == list(CSV_COLUMNS)
    assert ",".join(header) == (
        "t,axle,vehicle_speed,creepage,adhesion,adhesion_limit,"
        "adhesion_limit_std,optimal_creepage,friction_law,"
        "optimal_creepage_std,law_probability,status,surface_change,creepage_offset"
    )
    assert_rows_equal(rows, expected)


def test_csv_says_the_status_and_where_the_surface_changed(tmp_path: Path) -> None:
    """On the dry-to-wet recording the CSV's surface_change column is True on the one
    estimate the estimator flagged (the replay's surface_changes counter), as soon after
    the water (truth.csv's layer h leaving 0) as the README says, and the status column
    holds the estimator's statuses."""
    bag = BAGS / "rig_dry_to_wet_160kmh"
    summary = replay(bag, params=None, law=None, out_dir=tmp_path / "out", progress=False)
    header, rows = read_csv(summary.estimates_csv)
    flagged = [
        float(r[header.index("t")]) for r in rows if r[header.index("surface_change")] == "True"
    ]
    assert len(flagged) == summary.counters["surface_changes"] == 1
    truth = list(csv.DictReader((bag / "truth.csv").open()))
    water = next(float(r["t"]) for r in truth if float(r["h"]) > 0.0)
    assert 0.0 <= flagged[0] - water <= claims.error_bound(claims.SURFACE_FLAG_DELAY)
    statuses = {r[header.index("status")] for r in rows}
    assert statuses <= {"ok", "not_excited", "low_confidence", "model_mismatch"}
    assert "ok" in statuses and "not_excited" in statuses


def test_output_bag_holds_the_nodes_topics(
    replayed: ReplaySummary, expected: list[AdhesionEstimate]
) -> None:
    messages = bag_messages(replayed.estimates_bag)
    assert len(messages["/adhesion_limit"]) == len(expected)
    assert len(messages["/adhesion_estimate"]) == len(expected)
    assert 25 <= len(messages["/diagnostics"]) <= 35  # one per second of a 30 s recording
    typestore = ros2_typestore()
    first = typestore.deserialize_cdr(
        messages["/adhesion_limit"][0], OUTPUT_TOPICS["/adhesion_limit"]
    )
    assert first.vector.x == expected[0].adhesion_limit and first.header.frame_id == "wheelset_1"
    last = deserialize_message(messages["/adhesion_limit"][-1], Vector3Stamped)
    assert (last.vector.x, last.vector.y) == (
        expected[-1].adhesion_limit,
        expected[-1].adhesion_limit_std,
    )
    full = deserialize_message(messages["/adhesion_estimate"][10], AdhesionEstimateMsg)
    assert estimates_from_message(full) == [expected[10]]
    report = deserialize_message(messages["/diagnostics"][-1], DiagnosticArray)
    assert [s.hardware_id for s in report.status] == ["wheelset_1"]
    assert level_name(report.status[0].level) in {"OK", "WARN"}
    info = yaml.safe_load((replayed.estimates_bag / "metadata.yaml").read_text())
    info = info["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"


def test_plot_and_summary(replayed: ReplaySummary, expected: list[AdhesionEstimate]) -> None:
    assert replayed.plot is not None
    assert replayed.plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert replayed.plot.stat().st_size > 20_000
    axle = replayed.axles["wheelset_1"]
    assert axle.adhesion_limit == expected[-1].adhesion_limit
    assert axle.adhesion_limit_std == expected[-1].adhesion_limit_std
    assert axle.friction_law == "polach_exponential" and axle.estimates == len(expected)
    assert replayed.damage is None and replayed.counters["estimates"] == len(expected)
    assert replayed.duration == pytest.approx(30.0, abs=0.1)


def test_interrupted_replay_keeps_a_readable_bag(tmp_path: Path, monkeypatch) -> None:
    original = estimator_module.AdhesionEstimator.add
    calls = {"n": 0}

    def add(self, sample):
        calls["n"] += 1
        if calls["n"] == 3000:
            raise KeyboardInterrupt
        return original(self, sample)

    monkeypatch.setattr(estimator_module.AdhesionEstimator, "add", add)
    with pytest.raises(ReplayError, match="interrupted"):
        replay(BAGS / RECORDING, params=None, law=None, out_dir=tmp_path, progress=False)
    _, rows = read_csv(tmp_path / "estimates.csv")
    assert len(rows) > 50
    assert len(bag_messages(tmp_path / "estimates_bag")["/adhesion_limit"]) == len(rows)


# --- damaged and wrong recordings through the command line ---------------------------------


def short_copy(
    tmp_path: Path,
    name: str,
    seconds: float = 3.0,
    *,
    drop: str | None = None,
    retype: str | None = None,
) -> Path:
    """The first ``seconds`` of the recording as a new bag: a topic dropped, or written as
    sensor_msgs/JointState instead of its own type."""
    store = ros2_typestore()
    messages = []
    with Reader(BAGS / RECORDING) as reader:
        start = reader.start_time
        for connection, stamp_ns, raw in reader.messages():
            if stamp_ns > start + seconds * 1e9 or connection.topic == drop:
                continue
            msg = store.deserialize_cdr(raw, connection.msgtype)
            msgtype = connection.msgtype
            if connection.topic == retype:
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                msg = joint_state_message(stamp_ns=stamp, names=["wheelset_1"], velocity=[1.0])
                msgtype = "sensor_msgs/msg/JointState"
            messages.append((connection.topic, msgtype, stamp_ns, msg))
    path = write_bag(tmp_path / name, messages)
    shutil.copy(BAGS / RECORDING / "rig.yaml", path / "rig.yaml")
    return path


def full_copy(tmp_path: Path) -> tuple[Path, Path]:
    bag = tmp_path / RECORDING
    shutil.copytree(BAGS / RECORDING, bag)
    return bag, bag / f"{RECORDING}.mcap"


def assert_one_line_error(result: subprocess.CompletedProcess[str], *needles: str) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr)  # the README's status
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("wheel-rail-adhesion: error: ")
    for needle in needles:
        assert needle in lines[0]
    assert "Traceback" not in result.stderr
    return lines[0]


def test_cli_replays_into_the_default_out_dir(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "short_run")
    result = run_cli(bag, "--no-progress", "--law", "rational", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    out = tmp_path / "out" / "replay" / "short_run"
    assert "wheelset_1: mu_max" in result.stdout and str(out.relative_to(tmp_path)) in result.stdout
    _, rows = read_csv(out / "estimates.csv")
    assert rows and {r[8] for r in rows} == {"rational"}
    assert (out / "replay.png").is_file() and (out / "estimates_bag" / "metadata.yaml").is_file()


def test_cli_corrupt_storage_file(tmp_path: Path) -> None:
    bag, mcap = full_copy(tmp_path)
    mcap.write_bytes(random.Random(3).randbytes(mcap.stat().st_size))
    out = tmp_path / "out"
    assert_one_line_error(run_cli(bag, "--out", out), str(bag), "cannot read recording")
    assert not (out / "estimates.csv").exists()


def test_cli_random_bytes_inside_the_storage_file(tmp_path: Path) -> None:
    bag, mcap = full_copy(tmp_path)
    data = bytearray(mcap.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4096] = random.Random(7).randbytes(4096)
    mcap.write_bytes(bytes(data))
    out = tmp_path / "out"
    assert_one_line_error(run_cli(bag, "--out", out), str(bag), "recording is damaged")
    _, rows = read_csv(out / "estimates.csv")
    assert len(rows) > 100


def test_cli_truncated_bag_replays_the_readable_part(tmp_path: Path) -> None:
    bag, mcap = full_copy(tmp_path)
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(0.6 * len(data))])
    out = tmp_path / "out"
    assert_one_line_error(run_cli(bag, "--out", out), "damaged", "truncated", mcap.name)
    readable = list(open_recording(bag, allow_partial=True).samples())
    _, rows = read_csv(out / "estimates.csv")
    assert len(rows) > 500
    assert_rows_equal(rows, estimator_outputs(readable))
    assert len(bag_messages(out / "estimates_bag")["/adhesion_limit"]) == len(rows)
    assert (out / "replay.png").is_file()


def test_cli_missing_topic(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "no_torque", drop="/brake_torque")
    assert_one_line_error(
        run_cli(bag, "--out", tmp_path / "out"), "required topic /brake_torque", "missing"
    )


def test_cli_wrong_message_type(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "wrong_type", retype="/vehicle_speed")
    assert_one_line_error(
        run_cli(bag, "--out", tmp_path / "out"),
        "/vehicle_speed",
        "sensor_msgs/msg/JointState",
        "geometry_msgs/msg/TwistStamped",
    )


def test_cli_missing_rig_sheet_then_given_with_params(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "no_rig")
    (bag / "rig.yaml").unlink()
    out = tmp_path / "out"
    assert_one_line_error(run_cli(bag, "--out", out), str(bag), "no rig.yaml", "--params")
    assert_one_line_error(
        run_cli(bag, "--params", tmp_path / "nope.yaml", "--out", out), "params file not found"
    )
    given = run_cli(bag, "--params", BAGS / RECORDING / "rig.yaml", "--out", out)
    assert given.returncode == 0, given.stderr
    assert read_csv(out / "estimates.csv")[1]


def test_cli_not_a_recording(tmp_path: Path) -> None:
    assert_one_line_error(
        run_cli(tmp_path / "nothing", "--out", tmp_path / "out"), "no such recording folder"
    )


def test_cli_unwritable_output_directory(tmp_path: Path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    bag = short_copy(tmp_path, "short_run", seconds=1.0)
    line = assert_one_line_error(
        run_cli(bag, "--no-progress", "--out", blocker / "out"), "writing the replay outputs failed"
    )
    assert "Not a directory" in line


def test_cli_unknown_law(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "law")
    assert_one_line_error(
        run_cli(bag, "--law", "teflon", "--out", tmp_path / "out"),
        "unknown friction_law 'teflon'",
        "auto",
    )


def test_replay_refuses_a_rig_sheet_the_node_refuses(tmp_path: Path) -> None:
    bag = short_copy(tmp_path, "big_wheel")
    sheet = bag / "rig.yaml"
    sheet.write_text(sheet.read_text().replace("wheel_radius: 0.46", "wheel_radius: 4.6"))
    assert_one_line_error(
        run_cli(bag, "--out", tmp_path / "out"),
        str(sheet),
        "wheel_radius = 4.6 above its maximum 2.0 [m]",
    )
    assert not (tmp_path / "out").exists()  # refused before anything is written
