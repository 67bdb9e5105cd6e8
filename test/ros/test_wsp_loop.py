"""The wheel-slide-protection loop over DDS: rig, estimator and slip controller as three
processes (as ``ros2 launch wheel_rail_adhesion wsp_loop.launch.py`` starts them), heard by
a test node for 10 s of rig time.

The rig, started once the estimator and the controller are up, brakes from 200 km/h on
dry rail without effects. The test checks that the controller never comes near a slide and,
once the estimate is confident (status ok), holds the creepage near the estimated optimum
(the target backs off below it by design). The loop can also settle just below the peak
before the estimate is confident: the controller then holds the plateau it found by the
measured slope, and the data, all below the peak on a flat top, do not place the peak, so
the model's s_opt stays an extrapolation (in about 1 run of 3 under the full suite's load,
0 of 335 late estimates ok, all not_excited at a creepage of 0.0135). Then the estimate
must say so (not_excited, nothing worse) and the creepage must hold steady. The windowed
NIS test flags a consistent filter's window as a model mismatch at its 1 % false-alarm
rate (:data:`~wheel_rail_adhesion.estimation.consistency.NIS_TEST_PROBABILITY`): 335
estimates span ~7 windows, so some runs see one, and an alarm lasts about a window: one
(:data:`~wheel_rail_adhesion.estimation.consistency.NIS_WINDOW` estimates) is allowed. The
DDS domain (71) is this test's own and discovery stays on this machine.
"""

from __future__ import annotations

import os

os.environ["ROS_DOMAIN_ID"] = "71"  # before rclpy.init, for the children too
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

import signal
import statistics
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
from conftest import BAGS
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wheel_rail_adhesion.bag.messages import ESTIMATE_TOPIC, estimates_from_message
from wheel_rail_adhesion.estimation.consistency import NIS_WINDOW
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.ros.slip_controller import message_class

REPO = Path(__file__).resolve().parents[2]
RIG_YAML = BAGS / "rig_dry_120kmh" / "rig.yaml"
LOOP_SPAN = 10.0
"""Seconds of rig time (estimate stamps) the test collects once the first one arrives [s]."""
WALL_SPAN = 45.0
"""Longest wall time for them [s]: a starved rig slows its clock down (rig_node)."""
STARTUP_TIMEOUT = 90.0
"""Longest wait for the first estimate [s] (three interpreters importing on a busy VM)."""
CONFIDENT_SHARE = 0.3
"""Share of the last two thirds' estimates with status ok above which the loop is judged
against the estimated optimum [-]."""
QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=500)


def _start(module: str, *ros_args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", module, "--ros-args", *ros_args],
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


@pytest.fixture
def loop() -> Iterator[list[subprocess.Popen[bytes]]]:
    """Estimator and controller; the test starts the rig once both are up."""
    processes = [
        _start("wheel_rail_adhesion.ros.node", "--params-file", str(RIG_YAML)),
        _start("wheel_rail_adhesion.ros.slip_controller"),
    ]
    yield processes
    for p in processes:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in processes:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


class _Listener:
    """A node that subscribes to the estimate topic with the type its publisher
    advertises and keeps every estimate."""

    def __init__(self, context: Context) -> None:
        self.node = Node("wsp_loop_test", context=context)
        self.estimates: list[AdhesionEstimate] = []
        self.subscription: Any = None

    def subscribe_when_advertised(self) -> None:
        if self.subscription is not None:
            return
        topic = self.node.resolve_topic_name(ESTIMATE_TOPIC)
        for name, types in self.node.get_topic_names_and_types():
            if name == topic and types:
                self.subscription = self.node.create_subscription(
                    message_class(types[0]), ESTIMATE_TOPIC, self._on_estimate, QOS
                )

    def loop_ready(self) -> bool:
        """The estimator advertises its estimates and the controller its command."""
        names = {name for name, _ in self.node.get_topic_names_and_types()}
        return {"/adhesion_estimate", "/brake_torque_command"} <= names

    def _on_estimate(self, msg: Any) -> None:
        self.estimates.extend(estimates_from_message(msg))


def _spin_until(
    executor: SingleThreadedExecutor, listener: _Listener, done: Any, timeout: float
) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not done():
        listener.subscribe_when_advertised()
        executor.spin_once(timeout_sec=0.05)


def test_controller_holds_creepage_near_estimated_optimum(
    loop: list[subprocess.Popen[bytes]],
) -> None:
    context = Context()
    rclpy.init(context=context)
    try:
        listener = _Listener(context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener.node)
        _spin_until(executor, listener, listener.loop_ready, STARTUP_TIMEOUT)
        assert listener.loop_ready(), "estimator or controller did not come up"
        loop.append(
            _start("wheel_rail_adhesion.ros.rig_node", "-p", "wet:=false", "-p", "effects:=false")
        )
        _spin_until(executor, listener, lambda: bool(listener.estimates), STARTUP_TIMEOUT)
        crashed = [p for p in loop if p.poll() is not None]
        assert not crashed, [p.stderr.read().decode()[-2000:] for p in crashed if p.stderr]
        assert listener.estimates, "no estimate within the startup timeout"
        first = listener.estimates[0].stamp
        _spin_until(
            executor, listener, lambda: listener.estimates[-1].stamp - first > LOOP_SPAN, WALL_SPAN
        )
        executor.shutdown()
        listener.node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)

    estimates = listener.estimates
    summary = [
        (round(e.vehicle_speed, 1), round(e.creepage, 4), round(e.optimal_creepage, 4), e.status)
        for e in estimates[::50]
    ]
    span = estimates[-1].stamp - estimates[0].stamp
    assert span > 0.3 * LOOP_SPAN, f"{span:.1f} s of rig time"  # a busy VM: rig time is slow
    assert len(estimates) >= 0.8 * 50.0 * span  # the 50 Hz publish rate in rig time
    assert max(abs(e.creepage) for e in estimates) < 0.1, summary  # far from a slide (0.3)
    late = estimates[len(estimates) // 3 :]
    settled = [e for e in late if e.status == "ok"]
    creepages = [abs(e.creepage) for e in late]
    report = (
        f"statuses {Counter(e.status for e in late)}, "
        f"{sum(e.surface_change for e in estimates)} surface changes, median creepage "
        f"{statistics.median(creepages):.4f}, s_opt "
        f"{statistics.median(abs(e.optimal_creepage) for e in late):.4f}; {summary}"
    )
    if len(settled) >= CONFIDENT_SHARE * len(late):
        ratio = statistics.median(abs(e.creepage) / abs(e.optimal_creepage) for e in settled)
        assert 0.6 <= ratio <= 1.1, f"creepage / estimated optimum: median {ratio:.2f}; {report}"
    else:  # settled just below the peak, which the data do not yet place (module docstring)
        flagged = Counter(e.status for e in late if e.status not in {"ok", "not_excited"})
        assert set(flagged) <= {"model_mismatch"}, report
        assert flagged["model_mismatch"] <= NIS_WINDOW, report  # one false alarm at most
        first_quartile, _, third_quartile = statistics.quantiles(creepages, n=4)
        median = statistics.median(creepages)
        assert 0.7 * median <= first_quartile <= third_quartile <= 1.3 * median, report


def test_launch_file_starts_the_three_installed_nodes() -> None:
    """launch/wsp_loop.launch.py, evaluated on its syntax tree as test_launch does (the venv
    has no launch package), names the rig, the estimator and the controller, each an
    entry point of setup.py."""
    import ast

    from test_launch import Interpreter

    tree = ast.parse((REPO / "launch" / "wsp_loop.launch.py").read_text(encoding="utf-8"))
    description = Interpreter(tree).call("generate_launch_description")
    nodes = [e for e in description.args[0] if e.kind == "Node"]
    executables = {n.kwargs["executable"] for n in nodes}
    assert executables == {"wsp_rig", "adhesion_estimator", "slip_controller"}
    setup = (REPO / "setup.py").read_text(encoding="utf-8")
    for name in executables:
        assert f'"{name} = wheel_rail_adhesion.ros.' in setup, name
