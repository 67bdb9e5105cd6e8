"""Benchmark of the thin doors: the live node's latency and the offline replay's throughput.

Node latency (target p99 <= TARGET_P99): the installed node runs as a process of its own
(``adhesion_estimator`` beside this interpreter, else ``python -m
wheel_rail_adhesion.ros.node``), with the dry 120 km/h rig sheet naming 4 axles. This
process publishes the recording over DDS at its own rates (200 Hz wheel speed and brake
torque, 100 Hz vehicle speed, paced at real time by header stamp) as 4-axle messages (the
same readings for wheelset_1..4) and subscribes to the node's ``adhesion_limit``. What is
measured, per estimate: from the publication (``time.perf_counter`` just before
``publish``) of the input message that completes it to the receipt of its
``adhesion_limit`` message in this process's subscription callback: conversion, transport
both ways, the node's executor and estimator, serialisation. Which input completes which
estimate is found by running the same messages through an in-process estimator first (the
node's own conversion and estimator, in publication order).

Before the node runs, a busy loop measures the machine's own stalls (gaps longer than 4 ms
with nothing else running, i.e. the virtual machine taking the CPU away): on a machine that
has them, the few estimates they fall into set the p99.

Replay throughput (targets: >= TARGET_REPLAY x real time, a guard at about half the quiet
VM's figure, and, side by side in one run, the replay loop at >= TARGET_PACE of the
estimator alone's speed; single law): ``replay()`` of
bags/rig_dry_120kmh, median of 5 after a warm-up, as data time over wall time of the
estimator loop until the CSV and the output bag are closed (the writer process has written
everything; excluding bag reading: the target), with the bag reading too, and of the whole
``replay()`` call (reading, writer start, loop, figure); the estimator alone, on samples in
memory, for reference. And the user's figure (reported): the whole ``wheel-rail-adhesion
replay`` command on a generated 300 s recording (the dry recording repeated end to end),
from the command's start to its exit with every file written, and the largest resident
set of its processes (target <= TARGET_RSS: issue 15).

    .venv/bin/python benchmarks/bench_node.py [--seconds 12]

Prints a table; exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import recordings
from machine import machine_line
from recordings import BAG, long_recording

AXLES = [f"wheelset_{i}" for i in range(1, 5)]
TARGET_P99 = 5e-3  # [s]
TARGET_REPLAY = 50.0  # x real time, excl. bag reading (measured 106-132x on a quiet VM)
TARGET_PACE = 0.6  # replay loop's speed over the estimator alone's (measured ~0.85-1.0)
TARGET_RSS = 300e6  # [B] peak resident set of the whole replay command (issue 15)
RSS_PROBE = (
    "import resource, subprocess, sys, time\n"
    "t0 = time.perf_counter()\n"
    "done = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "wall = time.perf_counter() - t0\n"
    "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024\n"
    "sys.stderr.write(done.stderr)\n"
    "print(wall, peak, done.returncode)\n"
)
"""Runs a command as its only child and prints its wall clock [s], the largest resident
set among it and its children [B] (Linux reports ru_maxrss in KiB) and its exit status."""
LONG_RECORDING = 300.0  # [s] of the generated recording the whole command replays
CHANNEL_TYPES = ("wheel_speed", "vehicle_speed", "brake_torque")


def input_messages(seconds: float) -> list[tuple[float, str, Any]]:
    """The first ``seconds`` of the recording as 4-axle rclpy messages (stamp, channel,
    message), in stamp order."""
    return recordings.input_messages(seconds, AXLES)


def node_params() -> dict[str, Any]:
    """The node's parameters: the bundled rig sheet with 4 axles, reliable inputs."""
    from wheel_rail_adhesion.config.rig_sheet import load_params_file

    return load_params_file(BAG / "rig.yaml") | {"axles": AXLES, "reliable_inputs": True}


def completing_inputs(messages: list[tuple[float, str, Any]]) -> dict[tuple[str, int], int]:
    """(axle, estimate stamp [ns]) -> index of the message whose arrival completes the
    estimate, from the node's own conversion and estimator fed in publication order."""
    from wheel_rail_adhesion.bag.messages import seconds_to_nanoseconds
    from wheel_rail_adhesion.config.rig_sheet import RigParameters
    from wheel_rail_adhesion.estimation.estimator import (
        AdhesionEstimate,
        AdhesionEstimator,
        EstimatorConfig,
    )
    from wheel_rail_adhesion.ros.conversion import sample_from_twist, samples_from_joint_state

    params = node_params()
    estimator = AdhesionEstimator(
        RigParameters.from_params(params), EstimatorConfig.from_params(params)
    )
    completes: dict[tuple[str, int], int] = {}
    for index, (_, channel, msg) in enumerate(messages):
        samples = (
            [sample_from_twist(msg)]
            if channel == "vehicle_speed"
            else samples_from_joint_state(msg, channel)
        )
        for sample in samples:
            for out in estimator.add(sample):
                if isinstance(out, AdhesionEstimate):
                    completes[(out.axle, seconds_to_nanoseconds(out.stamp))] = index
    return completes


# --- node latency --------------------------------------------------------------------------


def node_command(params_file: Path) -> list[str]:
    """The installed node: the console script beside this interpreter, else the module."""
    script = Path(sys.executable).parent / "adhesion_estimator"
    head = (
        [str(script)] if script.exists() else [sys.executable, "-m", "wheel_rail_adhesion.ros.node"]
    )
    return [*head, "--ros-args", "--params-file", str(params_file)]


def node_latency(seconds: float) -> tuple[np.ndarray, int, int, str]:
    """Latencies [s] of the estimates received, their count, the estimates expected, and
    how the node was started."""
    import rclpy
    from geometry_msgs.msg import TwistStamped, Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    from wheel_rail_adhesion.config.rig_sheet import params_file_text

    messages = input_messages(seconds)
    completes = completing_inputs(messages)
    clock = time.perf_counter
    published = np.full(len(messages), np.nan)
    received: dict[tuple[str, int], float] = {}

    with tempfile.TemporaryDirectory(prefix="bench_node_") as tmp:
        params_file = Path(tmp) / "node.yaml"
        params_file.write_text(params_file_text(node_params()))
        command = node_command(params_file)
        node_process = subprocess.Popen(command, cwd=tmp, stdout=subprocess.DEVNULL)
        rclpy.init()
        bench = rclpy.create_node("bench_node_driver")
        qos = QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST
        )
        types = {
            "wheel_speed": JointState,
            "vehicle_speed": TwistStamped,
            "brake_torque": JointState,
        }
        pubs = {c: bench.create_publisher(types[c], c, qos) for c in CHANNEL_TYPES}

        def on_limit(msg: Vector3Stamped) -> None:
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            received[(msg.header.frame_id, stamp)] = clock()

        sub = bench.create_subscription(Vector3Stamped, "adhesion_limit", on_limit, qos)
        executor = SingleThreadedExecutor()
        executor.add_node(bench)
        stop = threading.Event()

        def spin() -> None:  # as rclpy.spin, but stopped between callbacks
            while not stop.is_set():
                executor.spin_once(timeout_sec=0.05)

        spinner = threading.Thread(target=spin, daemon=True)
        spinner.start()
        try:
            deadline = time.monotonic() + 120  # the node imports numpy, scipy, numba first
            while any(p.get_subscription_count() == 0 for p in pubs.values()) or (
                sub.get_publisher_count() == 0
            ):
                if time.monotonic() > deadline or node_process.poll() is not None:
                    raise SystemExit("bench: the node never connected")
                time.sleep(0.05)
            time.sleep(1.0)  # let discovery settle
            t0 = messages[0][0]
            start = clock()
            for index, (stamp, channel, msg) in enumerate(messages):
                delay = start + (stamp - t0) - clock()
                if delay > 0:
                    time.sleep(delay)
                published[index] = clock()
                pubs[channel].publish(msg)
            settle = time.monotonic() + 10.0  # the last estimates, however late
            while len(received) < len(completes) and time.monotonic() < settle:
                time.sleep(0.05)
        finally:
            stop.set()
            spinner.join()
            executor.shutdown()
            bench.destroy_node()
            rclpy.try_shutdown()
            node_process.send_signal(signal.SIGINT)
            try:
                node_process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                node_process.kill()
                node_process.wait()
    latencies = [at - published[completes[key]] for key, at in received.items() if key in completes]
    return np.asarray(latencies), len(received), len(completes), " ".join(command[:3])


# --- the machine's own stalls ------------------------------------------------------------

STALL = 4e-3  # [s]


def machine_stalls(seconds: float) -> np.ndarray:
    """Gaps [s] longer than STALL in a busy loop of ``seconds`` with nothing else running:
    the time the virtual machine takes the CPU away. A callback the stall falls into is
    late by it, whatever the node does; a few such callbacks decide the p99 of a run."""
    gaps = []
    clock = time.perf_counter
    last = start = clock()
    while (now := clock()) - start < seconds:
        if now - last > STALL:
            gaps.append(now - last)
        last = now
    return np.asarray(gaps)


# --- replay throughput -------------------------------------------------------------------


def replay_throughput(runs: int = 5) -> dict[str, float]:
    """Median over ``runs`` replays after a warm-up one, each figure on its own."""
    from wheel_rail_adhesion.bag.reader import open_recording
    from wheel_rail_adhesion.config.loading import load_configuration
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
    from wheel_rail_adhesion.replay.run import replay

    samples = list(open_recording(BAG).samples())
    summaries, calls, alone = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(runs + 1):  # side by side: a replay, then the estimator alone
            t0 = time.perf_counter()
            summaries.append(replay(BAG, params=None, law=None, out_dir=Path(tmp), progress=False))
            calls.append(time.perf_counter() - t0)
            estimator = AdhesionEstimator(*load_configuration(BAG, None, None))
            t0 = time.perf_counter()
            for s in samples:
                estimator.add(s)
            estimator.flush()
            alone.append(time.perf_counter() - t0)
    summaries, calls, alone = summaries[1:], calls[1:], alone[1:]
    d = summaries[0].duration
    read = float(np.median([s.read_seconds for s in summaries]))
    run = float(np.median([s.run_seconds for s in summaries]))
    plot = float(np.median([s.plot_seconds for s in summaries]))
    return {
        "duration": d,
        "law": summaries[0].friction_law,
        "read": read,
        "run": run,
        "plot": plot,
        "call": float(np.median(calls)),
        "excl": d / run,
        "incl": d / float(np.median([s.read_seconds + s.run_seconds for s in summaries])),
        "all": d / float(np.median(calls)),
        "alone": d / float(np.median(alone)),
        "pace": float(
            np.median([a / s.run_seconds for a, s in zip(alone, summaries, strict=True)])
        ),
        "runs": runs,
    }


def replay_command(seconds: float) -> dict[str, float]:
    """Wall clock [s] of the whole ``wheel-rail-adhesion replay`` command on a generated
    recording of ``seconds``: from starting the command to its exit, every file written."""
    script = Path(sys.executable).parent / "wheel-rail-adhesion"
    head = [str(script)] if script.exists() else [sys.executable, "-m", "wheel_rail_adhesion"]
    with tempfile.TemporaryDirectory(prefix="bench_replay_") as tmp:
        bag, duration = long_recording(Path(tmp) / "long", seconds)
        out = Path(tmp) / "out"
        command = [*head, "replay", str(bag), "--out", str(out), "--no-progress"]
        done = subprocess.run(
            [sys.executable, "-c", RSS_PROBE, *command],
            capture_output=True,
            text=True,
            check=False,
        )
        wall_text, peak_text, status = done.stdout.split()
        if status != "0" or not (out / "estimates.csv").is_file():
            raise SystemExit(f"bench: the replay command failed: {done.stderr.strip()}")
        wall, peak = float(wall_text), float(peak_text)
        written = all(
            (out / name).exists() for name in ("estimates.csv", "replay.png", "estimates_bag")
        )
    return {
        "duration": duration,
        "wall": wall,
        "factor": duration / wall,
        "written": written,
        "peak_rss": peak,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seconds",
        type=float,
        default=12.0,
        help="seconds of the recording published live (default 12)",
    )
    parser.add_argument(
        "--parts",
        nargs="+",
        choices=("node", "replay", "command"),
        default=["node", "replay", "command"],
        help="node latency, replay() throughput, the whole replay command (default: all)",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="judge delivery only, report the latency (make bench-check)",
    )
    parser.add_argument("--replay-part", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.replay_part:
        print(json.dumps(replay_throughput()))
        return 0

    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

    ms = 1e3
    rows: list[tuple[str, str, str, bool | None]] = []
    # the node first (the replays' file writes keep the kernel busy for a while after),
    # the replays in a fresh interpreter (rclpy's DDS threads can outlive its shutdown)
    if "node" in args.parts:
        stalls = machine_stalls(args.seconds)
        times, received, expected, command = node_latency(args.seconds)
        p50, p95, p99 = np.percentile(times, [50, 95, 99]) if times.size else [np.inf] * 3
        rows += [
            (f"node: process `{command}`, {len(AXLES)} axles", "", "", None),
            (
                "node: adhesion_limit received / expected",
                f"{received} / {expected}",
                "all" if not args.check else "> 0",
                received > 0 if args.check else received == expected > 0,
            ),
            (
                "node: latency publication -> receipt p50 / p95 [ms]",
                f"{p50 * ms:.2f} / {p95 * ms:.2f}",
                "",
                None,
            ),
            (
                "node: latency p99 [ms]",
                f"{p99 * ms:.2f}",
                f"<= {TARGET_P99 * ms:.0f}",
                None if args.check else p99 <= TARGET_P99,
            ),
            ("node: latency max [ms]", f"{times.max() * ms:.2f}" if times.size else "-", "", None),
            (
                f"machine: stalls > {STALL * ms:.0f} ms of a busy loop in {args.seconds:.0f} s "
                "(count / max [ms])",
                f"{stalls.size} / {stalls.max() * ms if stalls.size else 0.0:.1f}",
                "",
                None,
            ),
        ]
    if "replay" in args.parts:
        r = json.loads(
            subprocess.run(
                [sys.executable, __file__, "--replay-part"],
                check=True,
                capture_output=True,
                text=True,
            ).stdout
        )
        rows += [
            (
                f"replay() ({r['law']}, {r['duration']:.0f} s, median of {r['runs']}): "
                "excl. bag reading [x real time]",
                f"{r['excl']:.0f}",
                f">= {TARGET_REPLAY:.0f}",
                r["excl"] >= TARGET_REPLAY,
            ),
            ("replay(): incl. bag reading [x real time]", f"{r['incl']:.0f}", "", None),
            ("replay(): whole call, incl. figure [x real time]", f"{r['all']:.0f}", "", None),
            (
                "replay(): read / run / figure / whole call [s]",
                f"{r['read']:.2f} / {r['run']:.2f} / {r['plot']:.2f} / {r['call']:.2f}",
                "",
                None,
            ),
            ("estimator alone, samples in memory [x real time]", f"{r['alone']:.0f}", "", None),
            (
                "replay(): loop pace / estimator alone's, side by side",
                f"{r['pace']:.2f}",
                f">= {TARGET_PACE:.1f}",
                r["pace"] >= TARGET_PACE,
            ),
        ]
    if "command" in args.parts:
        c = replay_command(LONG_RECORDING)
        rows += [
            (
                f"replay command, generated {c['duration']:.0f} s recording: wall clock [s]",
                f"{c['wall']:.1f}",
                "",
                None,
            ),
            (
                "replay command: x real time (start to files written)",
                f"{c['factor']:.0f}",
                "",
                None,
            ),
            (
                "replay command: estimates.csv, replay.png, estimates_bag written",
                "yes" if c["written"] else "NO",
                "all",
                c["written"],
            ),
            (
                "replay command: peak resident set of its processes [MB]",
                f"{c['peak_rss'] / 1e6:.0f}",
                f"<= {TARGET_RSS / 1e6:.0f}",
                c["peak_rss"] <= TARGET_RSS,
            ),
        ]
    width = max(len(name) for name, *_ in rows)
    print(machine_line())
    print(f"{'benchmark':{width}s} {'measured':>20s}  {'target':8s} verdict")
    for name, measured, target, ok in rows:
        verdict = "" if ok is None else ("ok" if ok else "MISSED")
        print(f"{name:{width}s} {measured:>20s}  {target:8s} {verdict}")
    return 0 if all(ok for *_, ok in rows if ok is not None) else 1


if __name__ == "__main__":
    sys.exit(main())
