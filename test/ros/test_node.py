"""The real node over DDS: the estimator process started like ``ros2 run`` would, a test node
publishing recorded messages and listening to its outputs.

Each test starts its own ``python -m wheel_rail_adhesion.ros.node`` with the rig sheet of
bags/rig_dry_120kmh and ``reliable_inputs: true``. The DDS domain is unique to this test
session and discovery stays on this machine, so parallel runs do not hear each other.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)  # before rclpy.init, for children too
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

import pytest
import rclpy
import yaml
from conftest import BAGS, recording_samples, wait_for
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.diagnostics import level_name
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AdhesionEstimator
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    stamp_to_seconds,
)
from wheel_rail_adhesion.ros.conversion import joint_state_message, seconds_to_stamp, twist_message

RECORDING = "rig_dry_120kmh"
RIG_YAML = BAGS / RECORDING / "rig.yaml"
REPO = Path(__file__).resolve().parents[2]
TYPES = {WHEEL_SPEED: JointState, VEHICLE_SPEED: TwistStamped, BRAKE_TORQUE: JointState}
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LIVE_SPAN = 8.0
"""Seconds of the recording replayed live (braking starts at about 2.5 s)."""
PACE = 2.0
"""Live replay at twice real time."""
ALIGNMENT_DELAY = 0.5
"""alignment_delay [s] of the equality test. The aligner's output depends on the arrival
order across topics only when a sample arrives later than about alignment_delay minus one
sample period behind the newest stamp; DDS delivered the JointState topics up to 150 ms
(data time, at 2x) behind the TwistStamped one on a loaded 2-CPU machine, as late as the
default alignment_delay (0.15 s). With 0.5 s on both sides the live result must equal the
offline one exactly."""

Message = tuple[float, str, Any]  # header stamp [s], channel, rclpy message


def recorded_messages(span: float) -> list[Message]:
    """The recording's first ``span`` seconds as rclpy messages, in header-stamp order."""
    out: list[Message] = []
    with Reader(BAGS / RECORDING) as reader:
        for connection, _, raw in reader.messages():
            channel = connection.topic.lstrip("/")
            msg = deserialize_message(raw, TYPES[channel])
            out.append((stamp_to_seconds(msg.header.stamp), channel, msg))
    out.sort(key=lambda m: m[0])
    t0 = out[0][0]
    return [m for m in out if m[0] < t0 + span]


@dataclass
class Probe:
    """The test's own node: publishers of the inputs (and /clock), collectors of outputs."""

    node: Any
    publishers: dict[str, Any]
    clock: Any
    limits: list[Vector3Stamped] = field(default_factory=list)
    diagnostics: list[DiagnosticArray] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def publish(self, channel: str, msg: Any) -> None:
        self.publishers[channel].publish(msg)

    def replay(self, messages: list[Message], pace: float | None = PACE) -> None:
        """Publish in order; at ``pace`` x real time of the stamps, or as fast as possible."""
        if not messages:
            return
        start, t0 = time.perf_counter(), messages[0][0]
        for stamp, channel, msg in messages:
            if pace is not None:
                delay = start + (stamp - t0) / pace - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            self.publish(channel, msg)

    def limit_count(self) -> int:
        with self.lock:
            return len(self.limits)

    def diagnostics_after(self, index: int) -> list[DiagnosticArray]:
        with self.lock:
            return list(self.diagnostics[index:])


@pytest.fixture(scope="module")
def probe() -> Iterator[Probe]:
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("adhesion_test_probe", context=context)
    probe = Probe(
        node=node,
        publishers={c: node.create_publisher(t, c, RELIABLE) for c, t in TYPES.items()},
        clock=node.create_publisher(Clock, "/clock", 10),
    )

    def on_limit(msg: Vector3Stamped) -> None:
        with probe.lock:
            probe.limits.append(msg)

    def on_diagnostics(msg: DiagnosticArray) -> None:
        with probe.lock:
            probe.diagnostics.append(msg)

    node.create_subscription(Vector3Stamped, "adhesion_limit", on_limit, RELIABLE)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, RELIABLE)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    yield probe
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    spinner.join(timeout=5)


@dataclass
class EstimatorProcess:
    process: subprocess.Popen[bytes]
    log: Path

    def alive(self) -> bool:
        return self.process.poll() is None

    def output(self) -> str:
        return self.log.read_text(errors="replace")


@pytest.fixture
def start_node(probe: Probe, tmp_path: Path) -> Iterator[Callable[..., EstimatorProcess]]:
    """Start the node as its console script does, wait until it is wired to the probe."""
    started: list[EstimatorProcess] = []

    def start(*params: str, params_file: Path = RIG_YAML) -> EstimatorProcess:
        log = tmp_path / f"node_{len(started)}.log"
        args = [
            sys.executable,
            "-m",
            "wheel_rail_adhesion.ros.node",
            "--ros-args",
            "--params-file",
            str(params_file),
            "-p",
            "reliable_inputs:=true",
        ]
        for p in params:
            args += ["-p", p]
        with log.open("wb") as sink:
            process = subprocess.Popen(args, cwd=REPO, stdout=sink, stderr=subprocess.STDOUT)
        started.append(EstimatorProcess(process, log))
        wait_for(
            lambda: (
                all(p.get_subscription_count() >= 1 for p in probe.publishers.values())
                or process.poll() is not None
            ),
            timeout=90,  # the node imports numpy, scipy, numba first (slow on a loaded VM)
            what="the node's input subscriptions",
        )
        assert process.poll() is None, log.read_text()
        time.sleep(0.3)  # let the output side of discovery settle too
        return started[-1]

    yield start
    for node in started:
        if node.alive():
            node.process.send_signal(signal.SIGINT)
        try:
            code = node.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            node.process.kill()
            raise
        assert code == 0, node.output()


def offline_limits(messages: list[Message], params: Path) -> list[AdhesionEstimate]:
    """The replay's estimates for the same messages: the recording's samples of that span
    through a fresh estimator configured from the node's params file as the replay does
    (no flush: the live node does not flush either)."""
    last = messages[-1][0]
    samples = [s for s in recording_samples(RECORDING) if s.stamp <= last]
    estimator = AdhesionEstimator(*load_configuration(BAGS / RECORDING, params, None))
    out = []
    for s in samples:
        out.extend(o for o in estimator.add(s) if isinstance(o, AdhesionEstimate))
    return out


def test_live_limits_equal_the_offline_replay(probe: Probe, start_node, tmp_path: Path) -> None:
    params = tmp_path / "params.yaml"
    sheet = yaml.safe_load(RIG_YAML.read_text())
    sheet["adhesion_estimator"]["ros__parameters"]["alignment_delay"] = ALIGNMENT_DELAY
    params.write_text(yaml.safe_dump(sheet))
    node = start_node(params_file=params)
    messages = recorded_messages(LIVE_SPAN)
    expected = offline_limits(messages, params)
    assert len(expected) > 350
    first = probe.limit_count()
    probe.replay(messages, pace=PACE)
    wait_for(lambda: probe.limit_count() - first >= len(expected), 10, "all estimates")
    time.sleep(0.2)
    with probe.lock:
        live = probe.limits[first:]
    assert len(live) == len(expected)
    for msg, est in zip(live, expected, strict=True):
        assert msg.header.frame_id == est.axle
        assert stamp_to_seconds(msg.header.stamp) == pytest.approx(est.stamp, abs=1e-6)
        assert msg.vector.x == pytest.approx(est.adhesion_limit, abs=1e-9, rel=0)
        assert msg.vector.y == pytest.approx(est.adhesion_limit_std, abs=1e-9, rel=0)
        assert msg.vector.z == pytest.approx(est.optimal_creepage, abs=1e-9, rel=0)
    assert node.alive()


def error_messages(diagnostics: list[DiagnosticArray]) -> str:
    return " | ".join(
        s.message for d in diagnostics for s in d.status if level_name(s.level) == "ERROR"
    )


def drained(probe: Probe, since: int, at_least: int) -> bool:
    """The node's out_of_order count has reached ``at_least`` and stayed the same in its
    last three reports since report ``since`` (0.2 s apart): it has worked off its input
    queue."""
    counts = []
    for report in probe.diagnostics_after(since)[-3:]:
        values = {kv.key: kv.value for kv in report.status[0].values}
        counts.append(int(values.get("out_of_order", 0)))
    return len(counts) == 3 and counts[0] >= at_least and len(set(counts)) == 1


def test_bad_inputs_are_reported_and_the_node_carries_on(probe: Probe, start_node) -> None:
    """Every kind of bad input is counted and reported; nothing resets the estimator.

    The recording goes in at PACE: rclpy's executor takes one message per ready topic in
    turn, so at 8x real time this 2-core machine's node fell behind on the two 200 Hz topics
    (wheel speed and brake torque arriving over 1 s of data behind the vehicle speed, the
    queue overflowing and the NaN message with it) — a load test, which bench_faults is."""
    node = start_node("diagnostics_period:=0.2", "other_axles:=[bogie_2_axle_1]")
    messages = recorded_messages(5.0)
    before = [m for m in messages if m[0] < messages[0][0] + 3.0]
    after = messages[len(before) :]
    probe.replay(before, pace=PACE)
    wait_for(lambda: probe.limit_count() > 0, 10, "first estimates")
    t = before[-1][0]
    diag_start = len(probe.diagnostics_after(0))

    nan_wheel = joint_state_message(t + 0.001, WHEEL_SPEED, {"wheelset_1": float("nan")})
    unknown = joint_state_message(t + 0.001, BRAKE_TORQUE, {"wheelset_9": 100.0})
    another_nodes = joint_state_message(t + 0.001, WHEEL_SPEED, {"bogie_2_axle_1": 72.0})
    mismatched = joint_state_message(t + 0.001, WHEEL_SPEED, {"wheelset_1": 72.0})
    mismatched.name = ["wheelset_1", "wheelset_2"]
    empty = JointState()
    empty.header.stamp = seconds_to_stamp(t + 0.001)
    out_of_order = joint_state_message(t - 0.5, WHEEL_SPEED, {"wheelset_1": 72.0})
    duplicate = next(m for m in reversed(before) if m[1] == BRAKE_TORQUE)
    negative_wheel = joint_state_message(t + 0.002, WHEEL_SPEED, {"wheelset_1": -72.0})
    negative_speed = twist_message(t + 0.002, -33.0)
    for channel, msg in [
        (WHEEL_SPEED, nan_wheel),
        (BRAKE_TORQUE, unknown),
        (WHEEL_SPEED, another_nodes),  # other_axles: skipped and counted, not refused
        (WHEEL_SPEED, mismatched),
        (BRAKE_TORQUE, empty),
        (WHEEL_SPEED, out_of_order),
        (BRAKE_TORQUE, duplicate[2]),
        (WHEEL_SPEED, negative_wheel),
        (VEHICLE_SPEED, negative_speed),
    ]:
        probe.publish(channel, msg)
    time.sleep(0.3)
    flood = joint_state_message(t - 0.2, WHEEL_SPEED, {"wheelset_1": 72.0})
    flood_start = len(probe.diagnostics_after(0))
    for _ in range(3000):  # a flood of stale repeats, more than the input queue holds
        probe.publish(WHEEL_SPEED, flood)
    # all of it delivered (reliable QoS: the node's reader acknowledged it), then worked
    # off; the rest of the recording would otherwise queue up behind the flood on
    # wheel_speed and arrive far behind the other channels, where it is refused as stale
    assert probe.publishers[WHEEL_SPEED].wait_for_all_acked(Duration(seconds=20))
    wait_for(lambda: drained(probe, flood_start, 500), 20, "the node to work off the flood")
    assert node.alive(), node.output()

    count = probe.limit_count()
    probe.replay(after, pace=PACE)
    wait_for(lambda: probe.limit_count() > count + 50, 10, "estimates after the bad inputs")
    wait_for(lambda: len(probe.diagnostics_after(diag_start)) > 3, 5, "diagnostics")
    errors = error_messages(probe.diagnostics_after(diag_start))
    for reason in (
        "non_finite",
        "unknown_axle",
        "malformed_message",
        "out_of_order",
        "duplicate_stamp",
        "reverse_motion",  # the negative wheel and vehicle speeds (plausibility gate)
        "last: malformed_message: ",
    ):
        assert reason in errors, f"{reason!r} not reported: {errors}"
    assert node.alive(), node.output()
    final = probe.diagnostics_after(0)[-1].status[0]
    counters = {kv.key: int(kv.value) for kv in final.values if kv.value.isdigit()}
    assert counters["malformed_message"] == 2 and counters["non_finite"] == 1
    assert counters["unknown_axle"] == 1 and counters["out_of_order"] > 500
    assert counters["other_axle_samples"] == 1
    assert counters.get("resets", 0) == 0 and counters.get("time_jumps", 0) == 0
    assert "malformed_message" in node.output()  # logged (throttled)


def test_runtime_tuning_is_validated(probe: Probe, start_node) -> None:
    start_node()
    client = AsyncParameterClient(probe.node, "adhesion_estimator")
    assert client.wait_for_services(timeout_sec=10)

    def set_one(name: str, value: Any) -> Any:
        future = client.set_parameters([Parameter(name, value=value)])
        wait_for(future.done, 10, f"setting {name}")
        return future.result().results[0]

    assert set_one("model_noise", 0.01).successful
    rejected = set_one("model_noise", -1.0)
    assert not rejected.successful and "out of range" in rejected.reason
    for name, value in [("publish_rate", 20.0), ("wheel_radius", 0.5)]:
        result = set_one(name, value)
        assert not result.successful and "read-only" in result.reason
    future = client.describe_parameters(["wheel_radius", "model_noise", "axles"])
    wait_for(future.done, 10, "describe_parameters")
    radius, noise, axles = future.result().descriptors
    assert radius.read_only and "[m]" in radius.description
    assert radius.floating_point_range[0].from_value == 0.05
    assert not noise.read_only and noise.floating_point_range[0].to_value == 0.2
    assert axles.read_only and axles.type == Parameter.Type.STRING_ARRAY.value
    future = client.get_parameters(["model_noise", "axles", "friction_law"])
    wait_for(future.done, 10, "get_parameters")
    values = [v for v in future.result().values]
    assert values[0].double_value == 0.01
    assert list(values[1].string_array_value) == ["wheelset_1"]
    assert values[2].string_value == "polach_exponential"


def test_sim_time_zero_guard_and_backward_jump_reset(probe: Probe, start_node) -> None:
    """Under use_sim_time, inputs before the first /clock (time 0) are not taken as received
    at 0 (no 'no input for 100 s' once the clock starts at 100 s); a jump back of /clock (a
    looping bag) resets the estimator and /diagnostics says so."""
    node = start_node("use_sim_time:=true", "diagnostics_period:=0.5")
    messages = recorded_messages(1.5)
    chunks = [messages[i * len(messages) // 21 : (i + 1) * len(messages) // 21] for i in range(21)]

    def tick(seconds: float) -> None:
        probe.clock.publish(Clock(clock=seconds_to_stamp(seconds)))

    diag_start = len(probe.diagnostics_after(0))
    probe.replay(chunks[0], None)  # before any /clock: sim time still reads 0
    time.sleep(0.2)
    for i, chunk in enumerate(chunks[1:]):  # sim time 100.0 .. 101.9 s while the data flow
        tick(100.0 + 0.1 * i)
        probe.replay(chunk, None)
        time.sleep(0.02)
    wait_for(lambda: len(probe.diagnostics_after(diag_start)) >= 2, 5, "sim-time diagnostics")
    ages = [
        float(m)
        for m in re.findall(
            r"input for ([0-9.]+) s", error_messages(probe.diagnostics_after(diag_start))
        )
    ]
    assert all(age < 1.0 for age in ages), ages
    for i in range(20):  # the bag loops: time starts again at 50 s
        tick(50.0 + 0.1 * i)
        time.sleep(0.03)
    wait_for(
        lambda: (
            "estimator reset"
            in " ".join(s.message for d in probe.diagnostics_after(diag_start) for s in d.status)
        ),
        5,
        "a reset reported on /diagnostics",
    )
    assert "clock jumped back" in node.output()
    assert node.alive()


@pytest.mark.parametrize(
    ("args", "reason"),
    [
        ([], "rig parameter(s) wheel_radius"),
        (
            ["--params-file", str(RIG_YAML), "-p", "friction_law:=teflon"],
            "unknown friction_law 'teflon'",
        ),
        (["--params-file", str(RIG_YAML), "-p", "publish_rate:=500.0"], "out of range"),
    ],
)
def test_bad_configuration_stops_the_node_with_one_line(args: list[str], reason: str) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "wheel_rail_adhesion.ros.node", "--ros-args", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=30,
    )
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and errors[0].startswith("adhesion_estimator: error: ")
    assert reason in errors[0]
