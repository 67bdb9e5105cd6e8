"""Tests of the simulator's recording adapter and its command line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from wheel_rail_adhesion.bag.reader import open_recording, ros2_typestore
from wheel_rail_adhesion.bag.truth import TRUTH_COLUMNS, load_truth
from wheel_rail_adhesion.cli.main import main
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED
from wheel_rail_adhesion.sim.scenarios import (
    BUNDLED_RIG,
    SCENARIOS,
    apply_overrides,
    get_scenario,
)
from wheel_rail_adhesion.sim.simulate import (
    parse_overrides,
    recording_samples,
    simulate_to_bag,
)
from wheel_rail_adhesion.sim.simulator import simulate
from wheel_rail_adhesion.sim.true_effects import EFFECT_NAMES

DURATION = 4.0
RATES = {"/wheel_speed": 200.0, "/vehicle_speed": 100.0, "/brake_torque": 200.0}


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sim") / "thermal_rehearsal"
    return simulate_to_bag("sweep_with_thermal", out, overrides={"duration": DURATION})


def test_recording_reads_with_the_right_topics_counts_and_rates(recording: Path) -> None:
    rec = open_recording(recording)
    assert rec.complete and rec.skipped_total == 0
    assert rec.rig_file == recording / "rig.yaml"
    assert (recording / f"{recording.name}.mcap").is_file()
    for topic, rate in RATES.items():
        expected = rate * DURATION + 1
        count = rec.topic_message_counts[topic]
        assert 0.97 * expected <= count <= expected  # a few messages missing
    by_channel: dict[str, list[float]] = {WHEEL_SPEED: [], VEHICLE_SPEED: [], BRAKE_TORQUE: []}
    for sample in rec.samples():
        by_channel[sample.channel].append(sample.stamp)
        assert sample.axle in (None, "wheelset_1")
    for channel, topic in (
        (WHEEL_SPEED, "/wheel_speed"),
        (VEHICLE_SPEED, "/vehicle_speed"),
        (BRAKE_TORQUE, "/brake_torque"),
    ):
        period = np.median(np.diff(by_channel[channel]))
        assert period == pytest.approx(1.0 / RATES[topic], rel=0.05)


def test_in_process_samples_equal_the_recording_read_back(recording: Path) -> None:
    """recording_samples gives the replay's input without the bag, sample for sample."""
    config = apply_overrides(get_scenario("sweep_with_thermal").config, {"duration": DURATION})
    in_process = recording_samples(simulate(config), axle=BUNDLED_RIG.axles[0])
    read_back = list(open_recording(recording).samples())
    assert len(in_process) == len(read_back) > 1900  # 4 s at 500 messages/s, 0.4 % dropped
    assert in_process == read_back


def test_receive_time_is_later_than_the_stamp(recording: Path) -> None:
    store = ros2_typestore()
    latency = []
    with Reader(recording) as reader:
        for connection, receive_ns, raw in reader.messages():
            message = store.deserialize_cdr(raw, connection.msgtype)
            stamp_ns = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
            latency.append((receive_ns - stamp_ns) * 1e-9)
    latency_s = np.array(latency)
    assert latency_s.min() > 0.0
    assert 0.8e-3 < np.median(latency_s) < 2.0e-3


def test_rig_sheet_loads_and_does_not_mention_the_effect(recording: Path) -> None:
    assert RigParameters.from_file(recording / "rig.yaml") == BUNDLED_RIG
    text = (recording / "rig.yaml").read_text().lower()
    assert text.startswith("# roller-rig parameter sheet")
    for word in (*EFFECT_NAMES, "thermal", "temperature", "effect", "sweep", "truth"):
        assert word not in text


def test_truth_columns(recording: Path) -> None:
    header = (recording / "truth.csv").read_text().splitlines()[0].split(",")
    assert tuple(header[: len(TRUTH_COLUMNS)]) == TRUTH_COLUMNS
    assert header[len(TRUTH_COLUMNS) :] == ["h", "T"]
    truth = load_truth(recording / "truth.csv")
    assert np.diff(truth.t) == pytest.approx(0.005, abs=1e-6)
    stamps = [s.stamp for s in open_recording(recording).samples()]
    assert abs(truth.t[0] - stamps[0]) < 1e-3  # the same clock as header.stamp
    assert truth.adhesion_limit.min() > 0.3


def test_existing_folder_is_not_overwritten(recording: Path) -> None:
    with pytest.raises(FileExistsError):
        simulate_to_bag("sweep_dry_120", recording)


def test_same_seed_same_recording(tmp_path: Path) -> None:
    overrides = {"duration": 1.0}
    a = simulate_to_bag("sweep_dry_120", tmp_path / "a", seed=3, overrides=overrides)
    b = simulate_to_bag("sweep_dry_120", tmp_path / "b", seed=3, overrides=overrides)
    assert (a / "truth.csv").read_bytes() == (b / "truth.csv").read_bytes()
    samples_a, samples_b = list(open_recording(a).samples()), list(open_recording(b).samples())
    assert samples_a == samples_b


def test_cli_writes_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rehearsal"
    assert (
        main(
            ["simulate", "sweep_dry_120", "--out", str(out), "--seed", "5", "--set", "duration=1.5"]
        )
        == 0
    )
    assert str(out) in capsys.readouterr().out
    assert open_recording(out).topic_message_counts["/vehicle_speed"] <= 151


def test_cli_lists_scenarios(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--list"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == list(SCENARIOS)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "sweep_on_ice", "--out", "x"], "known scenarios"),
        (["simulate", "sweep_dry_120"], "--out"),
        (["simulate", "--out", "y"], "SCENARIO"),
    ],
)
def test_cli_user_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    argv = [str(tmp_path / a) if a in ("x", "y") else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and err[0].startswith("wheel-rail-adhesion: error:")


def test_overrides_parse() -> None:
    assert parse_overrides(["effects.thermal.enabled=true", "duration=2"]) == {
        "effects.thermal.enabled": True,
        "duration": 2,
    }
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_overrides(["duration"])
