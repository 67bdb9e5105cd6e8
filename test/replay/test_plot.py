"""The replay's figure and summary when there is nothing to draw (issue 17): a recording
with one message per topic replays with exit 0, no matplotlib warning, and a clear
message instead."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest
from conftest import BAGS

from wheel_rail_adhesion.bag.writer import joint_state_message, twist_stamped_message, write_bag
from wheel_rail_adhesion.cli.main import main

T = 1_765_500_102_000_000_000  # [ns]


def one_message_per_topic(folder: Path) -> Path:
    write_bag(
        folder,
        [
            (
                "/wheel_speed",
                "sensor_msgs/msg/JointState",
                T,
                joint_state_message(stamp_ns=T, names=["wheelset_1"], velocity=[72.0]),
            ),
            (
                "/vehicle_speed",
                "geometry_msgs/msg/TwistStamped",
                T,
                twist_stamped_message(stamp_ns=T, linear_x=33.0),
            ),
            (
                "/brake_torque",
                "sensor_msgs/msg/JointState",
                T,
                joint_state_message(stamp_ns=T, names=["wheelset_1"], effort=[100.0]),
            ),
        ],
    )
    shutil.copy(BAGS / "rig_dry_120kmh" / "rig.yaml", folder / "rig.yaml")
    return folder


def test_one_message_per_topic_replays_with_a_clear_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = one_message_per_topic(tmp_path / "one")
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any matplotlib (or other) warning fails the test
        assert main(["replay", str(bag), "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "warning: no estimates: 3 samples over 0.000 s of data" in err
    assert (out / "replay.png").stat().st_size > 0
