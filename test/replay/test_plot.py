"""The replay's figure: with nothing to draw (a recording with one message per topic
replays with exit 0, no matplotlib warning, and a clear message instead), and for a long
recording (drawn at every k-th estimate)."""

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


def test_a_long_recording_is_drawn_at_every_kth_estimate(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from types import SimpleNamespace

    from conftest import rig_of
    from matplotlib.figure import Figure

    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
    from wheel_rail_adhesion.replay.plot import (
        POINTS_PER_LINE,
        Series,
        draw_replay,
        replay_figure,
    )

    rig = rig_of("rig_dry_120kmh")
    n = 3 * POINTS_PER_LINE + 1  # drawn at every 4th
    series = Series(
        t=[k * 0.02 for k in range(n)],
        creepage=[0.01] * n,
        adhesion=[0.2] * n,
        limit=[0.3] * n,
        limit_std=[0.01] * n,
        vehicle_speed=[30.0] * n,
    )
    drawn: list[Figure] = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *_, **__: drawn.append(self))
    last = {rig.axles[0]: SimpleNamespace(optimal_creepage=0.02)}
    figure = replay_figure({rig.axles[0]: series}, last, AdhesionEstimator(rig), "long")
    draw_replay(tmp_path / "replay.png", figure)
    data_lines = [
        line.get_xdata()
        for ax in drawn[0].axes
        for line in ax.get_lines()
        if len(line.get_xdata()) != 400
    ]  # all but the fitted curve (400 creepages)
    assert len(data_lines) == 4  # creepage, adhesion, limit over time; the (s, mu) pairs
    assert all(len(x) == -(-n // 4) <= POINTS_PER_LINE for x in data_lines)
    assert data_lines[0][-1] == pytest.approx((n - 1) * 0.02)  # the last estimate is drawn


def test_flagged_changes_of_surface_are_marked_and_the_first_band_does_not_set_the_range(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each flagged change of surface is a dashed vertical line at its time since the
    figure's start on both time plots, with one legend entry per axle; the adhesion plot's
    range holds the adhesion and the limit's band as it is for most of the recording, not
    the wide band of the first readings (which runs off the plot)."""
    from types import SimpleNamespace

    from conftest import rig_of
    from matplotlib.figure import Figure

    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
    from wheel_rail_adhesion.replay.plot import Series, draw_replay, replay_figure

    rig = rig_of("rig_dry_120kmh")
    n = 1000
    wide = 10  # the first 1 % of the estimates, before the creepage showed the curve
    series = Series(
        t=[100.0 + k * 0.02 for k in range(n)],
        creepage=[0.01] * n,
        adhesion=[0.2] * n,
        limit=[0.3] * n,
        limit_std=[0.5] * wide + [0.01] * (n - wide),
        vehicle_speed=[30.0] * n,
        surface_changes=[104.0, 110.0],
    )
    drawn: list[Figure] = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *_, **__: drawn.append(self))
    last = {rig.axles[0]: SimpleNamespace(optimal_creepage=0.02)}
    figure = replay_figure({rig.axles[0]: series}, last, AdhesionEstimator(rig), "changes")
    assert list(figure.axles[0].surface_changes) == pytest.approx([4.0, 10.0])
    draw_replay(tmp_path / "replay.png", figure)
    ax_s, ax_mu = drawn[0].axes[:2]
    for ax in (ax_s, ax_mu):
        marks = [line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == "--"]
        assert marks == pytest.approx([4.0, 10.0])
    labels = [t.get_text() for ax in (ax_s, ax_mu) for t in ax.get_legend().get_texts()]
    assert labels.count(f"{rig.axles[0]} surface change") == 1
    low, high = ax_mu.get_ylim()
    assert low < 0.2 and high > 0.3 + 2 * 0.01  # the adhesion and the band as it is
    assert high < 0.3 + 2 * 0.5 and low > 0.3 - 2 * 0.5  # the first band runs off the plot
