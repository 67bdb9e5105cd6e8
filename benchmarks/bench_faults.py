"""Benchmark of the reliability targets of issue 17 that take too long for the tests.

1. Dead-sensor soak (target: memory growth <= TARGET_GROWTH per hour of data): the
   estimator in process, a 2-axle rig whose second wheel-speed sensor is dead while vehicle
   speed (100 Hz), both brake torques and the first wheel speed (200 Hz) run on, for
   ``--hours`` of data time; memory by tracemalloc, from the end of the first tenth.
2. 16 axles through a stall (target: 0 outputs lost): SIXTEEN_NODES node processes of
   8 axles each (``axles`` one group, ``other_axles`` the rest: one estimator per core)
   with reliable inputs on the SIXTEEN_TRANSPORT, and for reference (reported, not judged)
   the same on Fast DDS's default transports and one node with all 16;
   the recording published at real time as 16-axle messages (bench_node's driver,
   serialised before the run; the estimates received as bytes in the input-first loop of
   ros/spin.py and keyed by their header:
   the harness shares the 2 cores with the nodes, so it does no more than a rig's
   hardware and a C++ consumer would); this process's subscription stalls for STALL
   seconds once in the middle (a VM or consumer stall); every estimate the in-process
   estimator makes from the same messages must arrive.
3. 8 axles, reliable input QoS (targets: p99 latency <= TARGET_P99_8, no "stale" or
   "no ... input" ERROR on /diagnostics while every sensor runs).

    .venv/bin/python benchmarks/bench_faults.py [--hours 1] [--seconds 10] [--skip-node]

Prints the figures; exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_node

TARGET_GROWTH = 1.0e6  # [bytes per hour of data]
TARGET_P99_8 = 0.050  # [s]
STALL = 0.3  # [s]
SIXTEEN_NODES = 2  # the target's deployment: a node per 8 axles (one estimator per core)
TRANSPORT_VARIABLE = "FASTDDS_BUILTIN_TRANSPORTS"
DEFAULT_TRANSPORT = "DEFAULT"  # shared memory between processes of one machine, and UDPv4
SIXTEEN_TRANSPORT = "UDPv4"
"""The 16-axle deployment's transport: on this 2-core machine, with two nodes and this
driver near 170 % of the two cores, shared memory lost 128 estimates in 1 of 6 quiet runs
(every JointState input silent for 0.3 s at once; 24-288 in 4 of 5 runs while a stray
process held a core), loopback UDPv4 none in 8 (2026-12-17); judged on UDPv4, the default
reported."""


def dead_sensor_soak(hours: float) -> float:
    """Memory growth [bytes per hour of data] with one dead wheel-speed sensor."""
    from wheel_rail_adhesion.config.rig_sheet import RigParameters
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
    from wheel_rail_adhesion.estimation.samples import (
        BRAKE_TORQUE,
        VEHICLE_SPEED,
        WHEEL_SPEED,
        Sample,
    )

    rig = RigParameters(0.46, 220.0, 63765.0, 2, 0.0065, 0.0055, ("a1", "a2"))
    estimator = AdhesionEstimator(rig)
    rng = np.random.default_rng(0)
    steps = int(hours * 3600 * 200)
    noise = rng.normal(size=(4096, 3))
    before = 0
    started = time.perf_counter()
    for k in range(steps):
        t = k / 200.0
        n = noise[k % 4096]
        if k == steps // 10:
            tracemalloc.start()
            before = tracemalloc.get_traced_memory()[0]
        if k % 2 == 0:
            estimator.add(Sample(t + 0.0003, VEHICLE_SPEED, None, 33.0 + 0.003 * n[0]))
        creep = 0.004 * (1.0 + np.sin(0.5 * t))  # a slow braking cycle on axle a1
        estimator.add(
            Sample(t + 0.0001, WHEEL_SPEED, "a1", 33.0 * (1 - creep) / 0.46 + 0.01 * n[1])
        )
        estimator.add(Sample(t + 0.0002, BRAKE_TORQUE, "a1", 12000.0 * creep / 0.008 + 100 * n[2]))
        estimator.add(Sample(t + 0.0002, BRAKE_TORQUE, "a2", 5000.0 + 100 * n[2]))
    growth = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    per_hour = growth / (0.9 * hours)
    print(
        f"dead-sensor soak: {hours:g} h of data in {time.perf_counter() - started:.0f} s; "
        f"memory growth {growth / 1e6:.3f} MB = {per_hour / 1e6:.3f} MB/h "
        f"(target <= {TARGET_GROWTH / 1e6:g}); counters {dict(estimator.counters)}"
    )
    return per_hour


class _StallingReceiver:
    """Counts adhesion_limit messages; stalls once for STALL seconds at ``stall_at``."""

    def __init__(self, stall_at: int) -> None:
        self.keys: set[tuple[str, int]] = set()
        self.stall_at = stall_at
        self.stalled = False
        self.lock = threading.Lock()

    def __call__(self, key: tuple[str, int]) -> None:
        with self.lock:
            self.keys.add(key)
            count = len(self.keys)
        if not self.stalled and count >= self.stall_at:
            self.stalled = True
            time.sleep(STALL)


def process_cpu_seconds(pid: int) -> float:
    """User + system CPU time [s] of process ``pid`` so far (/proc/<pid>/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def node_run(
    axles: int, seconds: float, *, stall: bool, nodes: int = 1, transport: str = DEFAULT_TRANSPORT
) -> dict[str, Any]:
    """``nodes`` node processes sharing ``axles`` axles (each its own consecutive group,
    the others' names as ``other_axles``) with reliable inputs, fed ``seconds`` of the
    recording at real time, every participant on Fast DDS's builtin ``transport``
    (``FASTDDS_BUILTIN_TRANSPORTS``; DEFAULT_TRANSPORT: shared memory and UDPv4): estimates
    expected, received, p99 latency [s], false stale errors, estimates the nodes reported
    made."""
    previous = os.environ.get(TRANSPORT_VARIABLE)
    os.environ[TRANSPORT_VARIABLE] = transport  # read as each participant is created
    try:
        return _node_run(axles, seconds, stall=stall, nodes=nodes)
    finally:
        if previous is None:
            del os.environ[TRANSPORT_VARIABLE]
        else:
            os.environ[TRANSPORT_VARIABLE] = previous


def _node_run(axles: int, seconds: float, *, stall: bool, nodes: int) -> dict[str, Any]:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped, Vector3Stamped
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from wheel_rail_adhesion.bag.cdr import header_fields
    from wheel_rail_adhesion.bag.diagnostics import level_name
    from wheel_rail_adhesion.config.rig_sheet import params_file_text
    from wheel_rail_adhesion.estimation.settings import NO_AXLES
    from wheel_rail_adhesion.ros.spin import spin_inputs_first

    bench_node.AXLES = [f"wheelset_{i}" for i in range(1, axles + 1)]
    messages = bench_node.input_messages(seconds)
    completes = bench_node.completing_inputs(messages)
    messages = [(stamp, channel, serialize_message(msg)) for stamp, channel, msg in messages]
    receiver = _StallingReceiver(len(completes) // 2 if stall else 1 << 60)
    published = np.full(len(messages), np.nan)
    arrival: dict[tuple[str, int], float] = {}
    false_errors: list[str] = []
    made: dict[str, int] = {}  # each node's own estimates counter (its last /diagnostics)
    groups = [[str(a) for a in g] for g in np.array_split(bench_node.AXLES, nodes)]
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory(prefix="bench_faults_") as tmp:
        processes = []
        for index, group in enumerate(groups):
            name = f"adhesion_estimator_{index + 1}" if nodes > 1 else "adhesion_estimator"
            others = [a for a in bench_node.AXLES if a not in group] or [NO_AXLES]
            params = bench_node.node_params() | {"axles": group, "other_axles": others}
            params_file = Path(tmp) / f"{name}.yaml"
            params_file.write_text(params_file_text(params, node_name=name))
            command = [*bench_node.node_command(params_file), "-r", f"__node:={name}"]
            processes.append(subprocess.Popen(command, cwd=tmp, stdout=subprocess.DEVNULL))
        rclpy.init()
        node = rclpy.create_node("bench_faults_driver")
        qos = QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST
        )
        types = {"wheel_speed": JointState, "vehicle_speed": TwistStamped}
        types["brake_torque"] = JointState
        pubs = {c: node.create_publisher(t, c, qos) for c, t in types.items()}

        def on_limit(raw: bytes) -> None:  # the axle and stamp from the bytes (cdr.py)
            sec, nanosec, axle = header_fields(raw)
            key = (axle, sec * 1_000_000_000 + nanosec)
            arrival.setdefault(key, time.perf_counter())
            receiver(key)

        def on_diagnostics(msg: DiagnosticArray) -> None:
            for s in msg.status[:1]:
                values = {kv.key: kv.value for kv in s.values}
                count = int(values.get("estimates", "0"))
                made[s.name] = max(made.get(s.name, 0), count)
            for s in msg.status:
                if level_name(s.level) == "ERROR" and ("stale" in s.message or "no " in s.message):
                    false_errors.append(s.message)

        sub = node.create_subscription(Vector3Stamped, "adhesion_limit", on_limit, qos, raw=True)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, qos)
        # the estimates taken as the node takes its inputs (ros/spin.py): this process
        # receives 800 estimates/s at 16 axles, which rclpy's executor alone would spend
        # a third of a core on
        spinner = threading.Thread(target=spin_inputs_first, args=(node, [sub]), daemon=True)
        spinner.start()
        try:
            deadline = time.monotonic() + 120
            while any(p.get_subscription_count() < nodes for p in pubs.values()) or (
                sub.get_publisher_count() < nodes
            ):
                if time.monotonic() > deadline or any(p.poll() is not None for p in processes):
                    raise SystemExit("bench: the node never connected")
                time.sleep(0.05)
            time.sleep(1.0)
            cpu_before = [process_cpu_seconds(p.pid) for p in processes]
            own_before = time.process_time()
            start, t0 = time.perf_counter(), messages[0][0]
            for index, (stamp, channel, msg) in enumerate(messages):
                delay = start + (stamp - t0) - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                published[index] = time.perf_counter()
                pubs[channel].publish(msg)  # serialised before the run
            span = time.perf_counter() - start  # the recording's publication
            cpu = [
                process_cpu_seconds(p.pid) - c for p, c in zip(processes, cpu_before, strict=True)
            ]
            own = time.process_time() - own_before
            settle = time.monotonic() + 15.0
            while len(receiver.keys) < len(completes) and time.monotonic() < settle:
                time.sleep(0.05)
            errors_while_running = list(false_errors)
        finally:
            rclpy.try_shutdown()  # ends spin_inputs_first
            spinner.join()
            node.destroy_node()
            for process in processes:
                process.terminate()
            for process in processes:
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:  # a hung shutdown must not load the next run
                    print(f"bench: node {process.pid} ignored SIGTERM for 20 s; killed")
                    process.kill()
                    process.wait()
    latencies = np.array(
        [at - published[completes[k]] for k, at in arrival.items() if k in completes]
    )
    return {
        "expected": len(completes),
        "received": len(receiver.keys & set(completes)),
        "p99": float(np.percentile(latencies, 99)) if latencies.size else float("nan"),
        "false_stale": len(errors_while_running),
        "made": sum(made.values()),
        "node_cpu": [c / span for c in cpu],  # each node's share of one core while published
        "driver_cpu": own / span,
        "first_error": errors_while_running[0] if errors_while_running else "",
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0, help="data time of the soak [h]")
    parser.add_argument("--seconds", type=float, default=10.0, help="recording span [s]")
    parser.add_argument("--skip-soak", action="store_true")
    parser.add_argument("--skip-node", action="store_true")
    args = parser.parse_args()
    missed = []
    if not args.skip_soak and dead_sensor_soak(args.hours) > TARGET_GROWTH:
        missed.append("dead-sensor memory")
    if not args.skip_node:
        runs = [(1, DEFAULT_TRANSPORT), (SIXTEEN_NODES, DEFAULT_TRANSPORT)]
        for nodes, transport in [*runs, (SIXTEEN_NODES, SIXTEEN_TRANSPORT)]:
            sixteen = node_run(16, args.seconds, stall=True, nodes=nodes, transport=transport)
            lost = sixteen["expected"] - sixteen["received"]
            judged = (nodes, transport) == (SIXTEEN_NODES, SIXTEEN_TRANSPORT)
            print(
                f"16 axles on {nodes} node(s), {transport} transport, {STALL * 1e3:.0f} ms "
                f"stall: {lost} of {sixteen['expected']} lost (the nodes reported "
                f"{sixteen['made']} estimates made, p99 latency {sixteen['p99'] * 1e3:.0f} ms; "
                f"CPU of one core: nodes {', '.join(f'{c:.0%}' for c in sixteen['node_cpu'])}, "
                f"driver {sixteen['driver_cpu']:.0%})" + ("" if judged else " [reported]")
            )
        if lost:
            missed.append("16-axle loss")
        eight = node_run(8, args.seconds, stall=False)
        print(
            f"8 axles, reliable inputs: p99 {eight['p99'] * 1e3:.1f} ms (target <= "
            f"{TARGET_P99_8 * 1e3:.0f}), {eight['false_stale']} stale/silent ERROR report(s) "
            f"{eight['first_error'][:120]}"
        )
        if eight["p99"] > TARGET_P99_8:
            missed.append("8-axle p99")
        if eight["false_stale"]:
            missed.append("8-axle false stale")
    if missed:
        print(f"missed: {', '.join(missed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
