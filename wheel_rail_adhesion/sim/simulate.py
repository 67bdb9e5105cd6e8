"""Write a simulated roller-rig test as a recording folder.

``simulate_to_bag`` runs a named scenario (:mod:`wheel_rail_adhesion.sim.scenarios`) through the
simulator (:mod:`wheel_rail_adhesion.sim.simulator`) and writes what the recording contract
(docs/bag-format.md) asks:

- a rosbag2 folder (MCAP by default, through :func:`~wheel_rail_adhesion.bag.reader.write_bag`)
  with ``/wheel_speed`` and ``/brake_torque`` (``sensor_msgs/msg/JointState``: ``name`` =
  [axle], ``velocity`` = [omega] rad/s or ``effort`` = [T_b] N m) and ``/vehicle_speed``
  (``geometry_msgs/msg/TwistStamped``, ``twist.linear.x`` m/s); ``header.stamp`` is the
  sensor time, the bag time the (later, jittered) receive time; ``frame_id`` the axle name,
  as in the bundled recordings;
- ``rig.yaml``: the declared rig sheet as a ROS 2 params file for ``adhesion_estimator``
  (only the rig keys - a simulated effect is never declared);
- ``truth.csv``: the truth columns of the simulator.

``wheel-rail-adhesion simulate`` (:mod:`wheel_rail_adhesion.cli.simulate`) runs it;
:func:`parse_overrides` reads its ``--set KEY=VALUE`` settings.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from wheel_rail_adhesion.bag.reader import (
    DEFAULT_TOPICS,
    EXPECTED_TYPES,
    RIG_FILE_NAME,
    joint_state_message,
    ros2_typestore,
    twist_stamped_message,
    write_bag,
)
from wheel_rail_adhesion.bag.truth import TRUTH_FILE_NAME
from wheel_rail_adhesion.config.rig_sheet import RigParameters, params_file_text
from wheel_rail_adhesion.errors import ConfigurationError, OutputExistsError, UsageError
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    CHANNELS,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
)
from wheel_rail_adhesion.sim.scenarios import apply_overrides, get_scenario
from wheel_rail_adhesion.sim.simulator import TRUTH_COLUMNS, SimulationResult, simulate


def simulate_to_bag(
    scenario_name: str,
    out: str | Path,
    *,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    storage: Literal["mcap", "sqlite3"] = "mcap",
) -> Path:
    """Simulate ``scenario_name`` and write the recording folder ``out``; return its path.

    ``seed`` replaces the scenario's seed, ``overrides`` its settings by dotted path
    (:func:`~wheel_rail_adhesion.sim.scenarios.apply_overrides`, e.g. ``{"duration": 6.0}``).

    Raises:
        ValueError: unknown scenario or override, or a rig sheet with other than one axle.
        FileExistsError: ``out`` exists already (recordings are never overwritten).
    """
    target = Path(out)
    if target.exists():
        raise OutputExistsError(f"{target}: exists already; choose a new recording folder")
    config = apply_overrides(get_scenario(scenario_name).config, overrides)
    if len(config.rig.axles) != 1:
        raise ConfigurationError(
            f"the simulator models one braked wheelset; the rig sheet names "
            f"{len(config.rig.axles)} axles"
        )
    result = simulate(config, seed=seed)
    write_bag(target, recording_messages(result, axle=config.rig.axles[0]), storage=storage)
    write_rig_sheet(target / RIG_FILE_NAME, config.rig)
    write_truth(target / TRUTH_FILE_NAME, result.truth)
    return target


def recording_messages(
    result: SimulationResult, *, axle: str
) -> list[tuple[str, str, int, object]]:
    """The result's sensor messages as ``(topic, msgtype, receive_ns, message)``, in
    receive-time order (as ``ros2 bag record`` stores them)."""
    store = ros2_typestore()
    clock_ns = round(result.clock_start * 1e9)
    rows: list[tuple[int, str, str, object]] = []
    for channel in CHANNELS:
        record = result.channels[channel]
        stamps = clock_ns + np.round(record.stamp * 1e9).astype(np.int64)
        receive = clock_ns + np.round(record.receive * 1e9).astype(np.int64)
        topic, msgtype = DEFAULT_TOPICS[channel], EXPECTED_TYPES[channel]
        for stamp_ns, receive_ns, value in zip(stamps, receive, record.value, strict=True):
            message = _message(channel, int(stamp_ns), float(value), axle, store)
            rows.append((int(receive_ns), topic, msgtype, message))
    rows.sort(key=lambda row: row[0])
    return [(topic, msgtype, receive_ns, message) for receive_ns, topic, msgtype, message in rows]


def recording_samples(result: SimulationResult, *, axle: str) -> list[Sample]:
    """The samples a replay of the recording of ``result`` reads, without writing it.

    What :func:`~wheel_rail_adhesion.bag.reader.open_recording` returns for the folder
    :func:`simulate_to_bag` writes: the same nanosecond header stamps read back as seconds
    (:func:`~wheel_rail_adhesion.estimation.samples.stamp_to_seconds`), the same values,
    in stamp order with ties in the bag's receive order. For in-process runs (the
    scenario matrix) that need the estimator's input and not the file.
    """
    clock_ns = round(result.clock_start * 1e9)
    rows: list[tuple[int, float, str, float]] = []
    for channel in CHANNELS:
        record = result.channels[channel]
        stamps = clock_ns + np.round(record.stamp * 1e9).astype(np.int64)
        receive = clock_ns + np.round(record.receive * 1e9).astype(np.int64)
        for stamp_ns, receive_ns, value in zip(
            stamps.tolist(), receive.tolist(), record.value.tolist(), strict=True
        ):
            sec, nanosec = divmod(stamp_ns, 1_000_000_000)
            rows.append((receive_ns, sec + nanosec * 1e-9, channel, value))
    rows.sort(key=lambda row: row[0])  # the bag's order (stable: ties keep channel order)
    rows.sort(key=lambda row: row[1])  # the reader's order (stable)
    return [
        Sample(stamp, channel, None if channel == VEHICLE_SPEED else axle, value)
        for _, stamp, channel, value in rows
    ]


def _message(channel: str, stamp_ns: int, value: float, axle: str, store: Any) -> object:
    if channel == WHEEL_SPEED:
        return joint_state_message(
            stamp_ns=stamp_ns, names=[axle], velocity=[value], frame_id=axle, typestore=store
        )
    if channel == BRAKE_TORQUE:
        return joint_state_message(
            stamp_ns=stamp_ns, names=[axle], effort=[value], frame_id=axle, typestore=store
        )
    if channel == VEHICLE_SPEED:
        return twist_stamped_message(
            stamp_ns=stamp_ns, linear_x=value, frame_id=axle, typestore=store
        )
    raise ValueError(f"unknown channel {channel!r}")


def write_rig_sheet(path: Path, rig: RigParameters) -> None:
    """``rig`` as a ROS 2 params file: ``adhesion_estimator: ros__parameters:`` with the rig
    keys of docs/bag-format.md, nothing else."""
    text = params_file_text(
        rig.to_params(), comments=["roller-rig parameter sheet for this recording"]
    )
    path.write_text(text, encoding="utf-8")


def write_truth(path: Path, truth: Mapping[str, np.ndarray]) -> None:
    """truth.csv: a header of the column names, ``t`` with 6 decimals, the rest to 9
    significant digits."""
    columns = [np.asarray(truth[name], dtype=float) for name in TRUTH_COLUMNS]
    with path.open("w", encoding="utf-8") as out:
        out.write(",".join(TRUTH_COLUMNS) + "\n")
        for row in zip(*columns, strict=True):
            out.write(f"{row[0]:.6f}," + ",".join(f"{x:.9g}" for x in row[1:]) + "\n")


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["a.b=1", ...]`` to ``{"a.b": 1}``; values are read as YAML (numbers, booleans,
    lists)."""
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            overrides[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise UsageError(f"--set {key}: cannot read value {text!r}: {err}") from None
    return overrides
