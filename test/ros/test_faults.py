"""Fault injection into the real node over DDS (issue 17): glitches and bad stamps are
refused, counted and shown on /diagnostics, the limit stays within 3 % of a clean offline
run, a silent sensor is flagged stale within 2 x stale_timeout, and every documented value
of every key starts the node.

The node process, the probe and the recorded messages are test_node's (imported from it).
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import rclpy
import test_node
import yaml
from rclpy.context import Context
from rclpy.parameter import Parameter
from test_node import (
    BAGS,
    RECORDING,
    RIG_YAML,
    Message,
    Probe,
    offline_limits,
    recorded_messages,
    wait_for,
)

from wheel_rail_adhesion.bag.diagnostics import level_name
from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS, RIG_KEY_DESCRIPTIONS, ConfigKey
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AdhesionEstimator
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    stamp_to_seconds,
)
from wheel_rail_adhesion.ros.conversion import (
    joint_state_message,
    sample_from_twist,
    samples_from_joint_state,
    twist_message,
)

probe = test_node.probe  # the node test's fixtures: its probe node and node process
start_node = test_node.start_node

AXLE = "wheelset_1"
NODE = (sys.executable, "-m", "wheel_rail_adhesion.ros.node")
LIMIT_MOVE = 0.03
"""Largest relative move of the live limit against the clean offline run (issue 17)."""


def params_file(tmp_path: Path, **values: Any) -> Path:
    """The bundled rig sheet with ``values`` set."""
    sheet = yaml.safe_load(RIG_YAML.read_text())
    sheet["adhesion_estimator"]["ros__parameters"].update(values)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(sheet))
    return path


def with_faults(messages: list[Message]) -> tuple[list[Message], dict[str, int]]:
    """``messages`` with the table's faults injected (issue 17), and how many samples of
    each refusal they must cause."""
    t0 = messages[0][0]
    out: list[Message] = []
    expected = {"future_stamp": 1, "stale_stamp": 2, "out_of_range": 0, "implausible_rate": 0}

    def window(stamp: float, start: float, length: float) -> bool:
        return t0 + start <= stamp < t0 + start + length

    injected = set()
    for stamp, channel, msg in messages:
        if channel == WHEEL_SPEED and stamp >= t0 + 3.5 and "future" not in injected:
            injected.add("future")  # one wheel speed stamped 1000 s ahead
            out.append((stamp, channel, joint_state_message(stamp + 1000.0, channel, {AXLE: 70.0})))
        if channel == WHEEL_SPEED and stamp >= t0 + 4.5 and "old" not in injected:
            injected.add("old")  # a stamp 10 s old, and sec = -5
            out.append((stamp, channel, joint_state_message(stamp - 10.0, channel, {AXLE: 70.0})))
            negative = twist_message(0.0, 33.0)
            negative.header.stamp.sec = -5
            out.append((stamp, VEHICLE_SPEED, negative))
        value, reason = None, "out_of_range"
        if channel == VEHICLE_SPEED and window(stamp, 4.0, 0.05):
            value = 1e4  # 1e4 m/s for 50 ms
        elif (channel == VEHICLE_SPEED and window(stamp, 5.0, 0.05)) or (
            channel == BRAKE_TORQUE and window(stamp, 5.5, 0.05)
        ):
            value = 1e300
        elif channel == BRAKE_TORQUE and window(stamp, 6.0, 0.5):
            value, reason = -2e4, "implausible_rate"  # -2e4 N m for 0.5 s, from braking
        if value is None:
            out.append((stamp, channel, msg))
            continue
        expected[reason] += 1
        faulty = (
            twist_message(stamp, value)
            if channel == VEHICLE_SPEED
            else joint_state_message(stamp, channel, {AXLE: value})
        )
        out.append((stamp, channel, faulty))
    return out, expected


def offline_faulty(messages: list[Message], params: Path) -> list[AdhesionEstimate]:
    """The estimates of ``messages`` through the node's own conversion and an in-process
    estimator configured as the node is (the node publishes exactly these)."""
    estimator = AdhesionEstimator(*load_configuration(BAGS / RECORDING, params, None))
    out = []
    for _, channel, msg in messages:
        samples = (
            [sample_from_twist(msg)]
            if channel == VEHICLE_SPEED
            else samples_from_joint_state(msg, channel)
        )
        for sample in samples:
            out.extend(o for o in estimator.add(sample) if isinstance(o, AdhesionEstimate))
    return out


def counters_of(probe: Probe) -> dict[str, int]:
    final = probe.diagnostics_after(0)[-1].status[0]
    return {kv.key: int(kv.value) for kv in final.values if kv.value.isdigit()}


def error_text(probe: Probe, since: int) -> str:
    return " | ".join(
        s.message
        for d in probe.diagnostics_after(since)
        for s in d.status
        if level_name(s.level) == "ERROR"
    )


def test_glitches_are_refused_counted_and_move_the_limit_under_3_percent(
    probe: Probe, start_node, tmp_path: Path
) -> None:
    params = params_file(tmp_path, alignment_delay=0.5)  # live equals offline (test_node)
    node = start_node("diagnostics_period:=0.2", params_file=params)
    clean = recorded_messages(7.5)
    faulty, expected = with_faults(clean)
    reference = {(e.stamp, e.axle): e.adhesion_limit for e in offline_limits(clean, params)}
    diag_start = len(probe.diagnostics_after(0))
    expected_live = len(offline_faulty(faulty, params))  # what the node must publish
    first = probe.limit_count()
    probe.replay(faulty, pace=2.0)
    wait_for(lambda: probe.limit_count() - first >= expected_live, 30, "every estimate")
    time.sleep(1.0)  # the last reports
    with probe.lock:
        live = probe.limits[first:]
    torque_faults = clean[0][0] + 5.5  # the limit criterion is the stamp's and the speed's
    moves = [
        abs(msg.vector.x / reference[key] - 1.0)
        for msg in live
        if (key := (stamp_to_seconds(msg.header.stamp), msg.header.frame_id)) in reference
        and key[0] < torque_faults
    ]
    assert len(moves) > 200
    assert max(moves) <= LIMIT_MOVE, f"limit moved {max(moves):.2%}"
    counters = counters_of(probe)
    for reason, count in expected.items():
        assert counters.get(reason, 0) == count, (reason, counters)
    assert counters.get("callback_error", 0) == 0 and counters.get("time_jumps", 0) == 0
    errors = error_text(probe, diag_start)
    for reason in ("future_stamp", "stale_stamp", "out_of_range", "last: "):
        assert reason in errors, f"{reason!r} not on /diagnostics: {errors[:500]}"
    assert node.alive(), node.output()


def first_error_after(probe: Probe, since: int, wall: float, text: str) -> float | None:
    """Seconds from ``wall`` (time.time()) to the first /diagnostics ERROR containing
    ``text`` stamped after it, by the report's stamp (the node's system clock). Reports
    before ``wall`` are left out: on a loaded machine a stall can hold the messages back
    longer than the stale timeout while the sensor still sends, and the node then says so,
    rightly."""
    for d in probe.diagnostics_after(since):
        stamp = stamp_to_seconds(d.header.stamp)
        if stamp <= wall:
            continue
        for s in d.status:
            if level_name(s.level) == "ERROR" and text in s.message:
                return stamp - wall
    return None


def test_a_silent_sensor_is_flagged_stale_within_two_stale_timeouts(
    probe: Probe, start_node
) -> None:
    stale_timeout = 0.3
    node = start_node()  # diagnostics_period 1 s: the change is published at once
    messages = recorded_messages(5.0)
    t0 = messages[0][0]
    start = time.time()
    last_wheel = math.nan
    since = len(probe.diagnostics_after(0))
    for stamp, channel, msg in messages:  # real time; the wheel speed dies at 3 s
        if channel == WHEEL_SPEED and stamp > t0 + 3.0:
            continue
        delay = start + (stamp - t0) - time.time()
        if delay > 0:
            time.sleep(delay)
        probe.publish(channel, msg)
        if channel == WHEEL_SPEED:
            last_wheel = time.time()
    everything = time.time()  # then every sensor falls silent
    time.sleep(1.0)
    dead = first_error_after(probe, since, last_wheel, "stale input: wheel_speed")
    silent = first_error_after(probe, since, everything, "no vehicle_speed input")
    assert dead is not None and silent is not None, error_text(probe, since)
    assert dead <= 2 * stale_timeout, f"dead wheel sensor flagged after {dead:.3f} s"
    assert silent <= 2 * stale_timeout, f"silent sensors flagged after {silent:.3f} s"
    assert node.alive()


def range_ends(key: ConfigKey) -> list[Any]:
    """The documented extremes of ``key``, in its type."""
    if key.minimum is None or key.maximum is None:
        return []
    kind = type(key.default)
    return [kind(key.minimum), kind(key.maximum)]


RIG_VALUES = {
    k: v
    for k, v in yaml.safe_load(RIG_YAML.read_text())["adhesion_estimator"][
        "ros__parameters"
    ].items()
}


def test_every_documented_value_starts_the_node() -> None:
    from wheel_rail_adhesion.ros.node import AdhesionEstimatorNode

    context = Context()
    rclpy.init(context=context)
    failures = []
    try:
        for key in (*RIG_KEY_DESCRIPTIONS, *ESTIMATOR_KEYS):
            for value in range_ends(key):
                values = RIG_VALUES | {key.name: value}
                if key.name.startswith("contact_semi_axis_"):  # a/b stays in Kalker's table
                    values |= {"contact_semi_axis_a": value, "contact_semi_axis_b": value}
                overrides = [Parameter(k, value=v) for k, v in values.items()]
                try:
                    node = AdhesionEstimatorNode(context=context, parameter_overrides=overrides)
                except Exception as err:  # every failure listed, not just the first
                    failures.append(f"{key.name} = {value!r}: {type(err).__name__}: {err}")
                else:
                    node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert failures == []


@pytest.mark.parametrize(
    ("line", "reason"),
    [
        ("stale_timeout: true", "stale_timeout must be a number [s], got True"),
        ("change_detection_count: 2.5", "change_detection_count must be an integer"),
    ],
)
def test_a_wrong_type_names_key_and_file(tmp_path: Path, line: str, reason: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(RIG_YAML.read_text().rstrip() + f"\n    {line}\n")
    result = subprocess.run(
        [*NODE, "--ros-args", "--params-file", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    lines = [ln for ln in result.stderr.splitlines() if "error" in ln]
    assert len(lines) == 1 and reason in lines[0] and str(path) in lines[0], result.stderr
