"""The ROS way, as the README's "The ROS way" section describes it: both packages built by
colcon in a workspace, the installed layout, ``colcon test`` running the pytest suite, and
the installed node, started with the installed parameters, publishing typed estimates.

The workspace is temporary: ``src/wheel_rail_adhesion`` is a link to this checkout (a
clone would do the same), and the venv stands in for a ROS installation — its ros-jazzy-*
wheels are the underlay (``AMENT_PREFIX_PATH``, what ``source /opt/ros/jazzy/setup.bash``
sets) and its colcon does the build. The build (~40 s of CPU) is shared by the tests of
this module.
"""

from __future__ import annotations

import os

os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)  # as test_node: before rclpy.init
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

import math
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
from conftest import wait_for
from geometry_msgs.msg import TwistStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

REPO = Path(__file__).resolve().parents[2]
PACKAGE = "wheel_rail_adhesion"
MSGS = "wheel_rail_adhesion_msgs"
RECORDING = "rig_dry_120kmh"
TYPES = {"wheel_speed": JointState, "vehicle_speed": TwistStamped, "brake_torque": JointState}
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
SPAN = 5.0
"""Seconds of the installed recording published to the installed node (braking starts at
about 2.5 s)."""
PACE = 1.0
"""Published in real time, as the rig would: the installed parameters' alignment_delay
(0.15 s) is meant for that, and on a loaded machine a faster replay lets topics fall behind
each other by more and loses samples."""
MIN_ESTIMATES = 100
"""Typed estimates expected at least, of the ~220 of SPAN at 50 Hz (test_node pins the
count and the values against the offline replay; this test shows that the installed node
runs and what it publishes)."""
COLCON_TEST_SELECTION = ("test/physics/test_friction_laws.py",)
"""What ``colcon test`` runs here: a small part of the suite (the whole suite is ``make
test``'s); enough to show that colcon finds pytest and runs the tests of the package."""


def run(args: list[str], cwd: Path, env: dict[str, str], timeout: float) -> str:
    """Run ``args``; its output, or a failure with the output's tail."""
    done = subprocess.run(
        args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    output = done.stdout + done.stderr
    assert done.returncode == 0, f"{' '.join(args)} failed ({done.returncode}):\n{output[-3000:]}"
    return output


def underlay_environment(workspace: Path) -> dict[str, str]:
    """This environment with the venv as the only ROS underlay: no workspace of the caller
    (AMENT_/COLCON_/CMAKE_ variables, PYTHONPATH), the venv's programs first."""
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("AMENT_", "COLCON_", "CMAKE_")) and k != "PYTHONPATH"
    }
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["AMENT_PREFIX_PATH"] = sys.prefix
    env["COLCON_HOME"] = str(workspace / ".colcon")  # no defaults.yaml of the user
    return env


def sourced_environment(workspace: Path, underlay: dict[str, str]) -> dict[str, str]:
    """The environment after ``source install/setup.bash``."""
    done = subprocess.run(
        ["bash", "-c", "source install/setup.bash && env -0"],
        cwd=workspace,
        env=underlay,
        capture_output=True,
        check=True,
        timeout=60,
    )
    pairs = (item.split("=", 1) for item in done.stdout.decode().split("\0") if "=" in item)
    return dict(pairs)


def colcon(*args: str) -> list[str]:
    return [str(Path(sys.executable).parent / "colcon"), "--log-base", "log", *args]


BASE_PATHS = ["--base-paths", "src", f"src/{PACKAGE}/interfaces"]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A workspace with both packages built and installed by colcon."""
    ws = tmp_path_factory.mktemp("ros2_ws")
    (ws / "src").mkdir()
    (ws / "src" / PACKAGE).symlink_to(REPO, target_is_directory=True)
    output = run(
        colcon("build", *BASE_PATHS, "--cmake-args", "-DBUILD_TESTING=OFF"),
        cwd=ws,
        env=underlay_environment(ws),
        timeout=900,
    )
    assert "Summary: 2 packages finished" in output, output[-2000:]
    return ws


def test_colcon_builds_both_packages_into_the_ros_layout(workspace: Path) -> None:
    install = workspace / "install"
    share = install / PACKAGE / "share" / PACKAGE
    node = install / PACKAGE / "lib" / PACKAGE / "adhesion_estimator"
    assert node.is_file() and os.access(node, os.X_OK)
    assert (share / "package.xml").read_text() == (REPO / "package.xml").read_text()
    assert (share / "launch" / "adhesion_estimator.launch.py").is_file()
    assert (share / "config" / "adhesion_estimator.yaml").is_file()
    bags = sorted(p.name for p in (share / "bags").iterdir())
    assert bags == sorted(p.name for p in (REPO / "bags").iterdir() if p.is_dir())
    assert (share / "bags" / RECORDING / "metadata.yaml").is_file()
    index = install / PACKAGE / "share" / "ament_index" / "resource_index" / "packages"
    assert (index / PACKAGE).is_file()
    msgs = install / MSGS
    assert (msgs / "share" / MSGS / "msg" / "AdhesionEstimate.msg").read_text() == (
        REPO / "interfaces" / MSGS / "msg" / "AdhesionEstimate.msg"
    ).read_text()
    assert (msgs / "share" / "ament_index" / "resource_index" / "packages" / MSGS).is_file()
    assert (msgs / "include" / MSGS / MSGS / "msg" / "adhesion_estimate.hpp").is_file()
    assert list(msgs.glob(f"lib/python3*/site-packages/{MSGS}/msg/_adhesion_estimate.py"))


def test_the_sourced_workspace_imports_the_installed_packages(workspace: Path) -> None:
    env = sourced_environment(workspace, underlay_environment(workspace))
    code = (
        "import wheel_rail_adhesion, wheel_rail_adhesion_msgs.msg as m; "
        "print(wheel_rail_adhesion.__file__); print(m.__file__); "
        "print(m.AdhesionEstimate.STATUS_MODEL_MISMATCH)"
    )
    lines = run([sys.executable, "-c", code], cwd=workspace, env=env, timeout=60).split()
    install = str(workspace / "install")
    assert lines[0].startswith(f"{install}/{PACKAGE}/"), lines
    assert lines[1].startswith(f"{install}/{MSGS}/"), lines
    assert lines[2] == str(AdhesionEstimateMsg.STATUS_MODEL_MISMATCH)


def test_colcon_test_runs_the_pytest_suite(workspace: Path) -> None:
    env = underlay_environment(workspace)
    run(
        colcon(
            "test",
            *BASE_PATHS,
            "--packages-select",
            PACKAGE,
            "--pytest-args",
            *COLCON_TEST_SELECTION,
        ),
        cwd=workspace,
        env=env,
        timeout=300,
    )
    summary = run(colcon("test-result", "--all"), cwd=workspace, env=env, timeout=60)
    found = re.search(r"Summary: (\d+) tests, (\d+) errors, (\d+) failures", summary)
    assert found, summary
    tests, errors, failures = map(int, found.groups())
    assert tests >= 20 and errors == 0 and failures == 0, summary


def recorded_inputs(bag: Path, span: float) -> list[tuple[float, str, Any]]:
    """The first ``span`` seconds of a recording as (stamp [s], channel, rclpy message)."""
    out = []
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            channel = connection.topic.lstrip("/")
            msg = deserialize_message(raw, TYPES[channel])
            out.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, channel, msg))
    out.sort(key=lambda m: m[0])
    return [m for m in out if m[0] < out[0][0] + span]


@pytest.fixture
def probe() -> Iterator[tuple[Any, dict[str, Any], list[Any]]]:
    """A node of the test: publishers of the inputs, collector of the typed estimates."""
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("colcon_test_probe", context=context)
    publishers = {c: node.create_publisher(t, c, RELIABLE) for c, t in TYPES.items()}
    received: list[Any] = []
    lock = threading.Lock()

    def on_estimate(msg: Any) -> None:
        with lock:
            received.append(msg)

    node.create_subscription(AdhesionEstimateMsg, "adhesion_estimate", on_estimate, RELIABLE)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    yield node, publishers, received
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    spinner.join(timeout=5)


def test_the_installed_node_publishes_typed_estimates(workspace: Path, probe) -> None:
    _, publishers, received = probe
    share = workspace / "install" / PACKAGE / "share" / PACKAGE
    env = sourced_environment(workspace, underlay_environment(workspace))
    log = workspace / "node.log"
    with log.open("wb") as sink:
        process = subprocess.Popen(
            [
                str(workspace / "install" / PACKAGE / "lib" / PACKAGE / "adhesion_estimator"),
                "--ros-args",
                "--params-file",
                str(share / "config" / "adhesion_estimator.yaml"),
                "-p",
                "reliable_inputs:=true",
            ],
            cwd=workspace,
            env=env,
            stdout=sink,
            stderr=subprocess.STDOUT,
        )
    try:
        wait_for(
            lambda: (
                all(p.get_subscription_count() >= 1 for p in publishers.values())
                or process.poll() is not None
            ),
            180,  # its first start compiles the numba kernels of the installed copy
            "the installed node's input subscriptions",
        )
        assert process.poll() is None, log.read_text()
        time.sleep(0.3)  # the node's publishers are discovered too
        inputs = recorded_inputs(share / "bags" / RECORDING, SPAN)
        start, t0 = time.perf_counter(), inputs[0][0]
        for stamp, channel, msg in inputs:
            if (delay := start + (stamp - t0) / PACE - time.perf_counter()) > 0:
                time.sleep(delay)
            publishers[channel].publish(msg)
        wait_for(lambda: len(received) >= MIN_ESTIMATES, 60, f"{MIN_ESTIMATES} typed estimates")
        settled = [-1]

        def settled_count() -> bool:  # no new estimate for half a second: the burst is over
            count, settled[0] = settled[0], len(received)
            time.sleep(0.5)
            return count == settled[0]

        wait_for(settled_count, 60, "the end of the typed estimates")
    finally:
        process.send_signal(signal.SIGINT)
        try:
            code = process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            raise
    assert code == 0, log.read_text()
    estimates = list(received)
    statuses = {m.status for m in estimates}
    assert statuses <= {
        AdhesionEstimateMsg.STATUS_OK,
        AdhesionEstimateMsg.STATUS_NOT_EXCITED,
        AdhesionEstimateMsg.STATUS_LOW_CONFIDENCE,
        AdhesionEstimateMsg.STATUS_MODEL_MISMATCH,
    }
    assert AdhesionEstimateMsg.STATUS_OK in statuses, statuses
    for msg in estimates:
        assert msg.axle == msg.header.frame_id == "wheelset_1"
        assert 0.05 < msg.adhesion_limit < 1.0 and msg.adhesion_limit_std > 0.0
        assert 0.0 < msg.optimal_creepage < 0.1 and math.isfinite(msg.creepage)
        assert 30.0 < msg.vehicle_speed < 36.0  # the 120 km/h recording
        assert msg.friction_law == "polach_exponential" and 0.0 <= msg.law_probability <= 1.0
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in estimates]
    assert stamps == sorted(stamps) and stamps[-1] - stamps[0] > 2.0
