"""Benchmark of the thin doors: the live node's latency and the offline replay's throughput.

Node latency (target p99 <= 5 ms): the node runs in this process (its executor on a
thread, as ``rclpy.spin`` would), a child process publishes the dry 120 km/h recording
over DDS at its own rates (200 Hz wheel speed and brake torque, 100 Hz vehicle speed, paced
at real time by header stamp) as 4-axle messages (the same readings for wheelset_1..4, with
a rig sheet naming the 4 axles). What is measured: ``time.perf_counter`` around each
subscription callback — message conversion, ``AdhesionEstimator.add`` for every axle of the
message, and the publishing of every estimate it completes on ``adhesion_limit`` and
``adhesion_estimate`` — for the callbacks that published at least one estimate. It is the
time from the callback receiving the input that completes an estimate to that estimate
being handed to DDS; transport and executor queueing are not included.

Before the node runs, a busy loop measures the machine's own stalls (gaps longer than 4 ms
with nothing else running, i.e. the virtual machine taking the CPU away): on a machine that
has them, the few callbacks they fall into set the p99.

Replay throughput (target >= 100x real time, single law): ``replay()`` of
bags/rig_dry_120kmh, median of 5 after a warm-up, as data time over wall time of the
estimator loop until the CSV and the output bag are closed (the writer process has written
everything; excluding bag reading: the target), with the bag reading too (reported, with the
same target shown for reference), and of the whole ``replay()`` call (reading, writer start,
loop, figure); the estimator alone, on samples in memory, for reference.

    .venv/bin/python benchmarks/bench_node.py [--seconds 12]

Prints a table; exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
BAG = REPO / "bags" / "rig_dry_120kmh"
AXLES = [f"wheelset_{i}" for i in range(1, 5)]
TARGET_P99 = 5e-3  # [s]
TARGET_REPLAY = 100.0  # x real time


# --- publisher (child process) -----------------------------------------------------------


def publish(seconds: float) -> int:
    """Child: publish the first ``seconds`` of the recording as 4-axle messages."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    from sensor_msgs.msg import JointState

    from wheel_rail_adhesion.estimation.samples import stamp_to_seconds

    types = {"wheel_speed": JointState, "vehicle_speed": TwistStamped, "brake_torque": JointState}
    messages = []
    with Reader(BAG) as reader:
        for connection, _, raw in reader.messages():
            channel = connection.topic.lstrip("/")
            msg = deserialize_message(raw, types[channel])
            if channel != "vehicle_speed":
                msg.name = AXLES
                msg.velocity = list(msg.velocity) * len(AXLES) if msg.velocity else []
                msg.effort = list(msg.effort) * len(AXLES) if msg.effort else []
            messages.append((stamp_to_seconds(msg.header.stamp), channel, msg))
    messages.sort(key=lambda m: m[0])
    t0 = messages[0][0]
    messages = [m for m in messages if m[0] < t0 + seconds]

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {c: node.create_publisher(t, c, qos) for c, t in types.items()}
    deadline = time.monotonic() + 20
    while any(p.get_subscription_count() == 0 for p in pubs.values()):
        if time.monotonic() > deadline:
            print("bench publisher: the node never subscribed", file=sys.stderr)
            return 1
        time.sleep(0.05)
    time.sleep(1.0)  # let discovery settle
    start = time.perf_counter()
    for stamp, channel, msg in messages:
        delay = start + (stamp - t0) - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        pubs[channel].publish(msg)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


# --- node latency ------------------------------------------------------------------------


def node_latency(seconds: float) -> tuple[np.ndarray, int]:
    """Callback times [s] of the callbacks that published estimates, and the estimates."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from wheel_rail_adhesion.config.rig_sheet import load_params_file
    from wheel_rail_adhesion.ros.node import AdhesionEstimatorNode

    params = load_params_file(BAG / "rig.yaml") | {"axles": AXLES, "reliable_inputs": True}
    rclpy.init()
    node = AdhesionEstimatorNode(
        parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )
    counters = node.estimator.counters
    times: list[float] = []
    clock = time.perf_counter

    for sub in node.subscriptions:  # time each input callback where the executor calls it
        inner = sub.callback

        def timed(msg, inner=inner) -> None:
            before = counters["estimates"]
            t0 = clock()
            inner(msg)
            elapsed = clock() - t0
            if counters["estimates"] > before:
                times.append(elapsed)

        sub.callback = timed

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stop = threading.Event()

    def spin() -> None:  # as rclpy.spin, but stopped between callbacks, never inside one
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    child = subprocess.run(
        [sys.executable, __file__, "--publish", str(seconds)], cwd=REPO, check=False
    )
    time.sleep(0.5)
    stop.set()
    spinner.join()
    executor.shutdown()
    estimates = counters["estimates"]
    node.destroy_node()
    rclpy.try_shutdown()
    if child.returncode != 0:
        raise SystemExit("bench: the publisher failed")
    return np.asarray(times), estimates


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

    summaries, calls = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(runs + 1):
            t0 = time.perf_counter()
            summaries.append(replay(BAG, params=None, law=None, out_dir=Path(tmp), progress=False))
            calls.append(time.perf_counter() - t0)
    summaries, calls = summaries[1:], calls[1:]
    samples = list(open_recording(BAG).samples())
    alone = []
    for _ in range(runs):
        estimator = AdhesionEstimator(*load_configuration(BAG, None, None))
        t0 = time.perf_counter()
        for s in samples:
            estimator.add(s)
        estimator.flush()
        alone.append(time.perf_counter() - t0)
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
        "runs": runs,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seconds",
        type=float,
        default=12.0,
        help="seconds of the recording published live (default 12)",
    )
    parser.add_argument("--publish", type=float, help=argparse.SUPPRESS)
    parser.add_argument("--replay-part", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.publish is not None:
        return publish(args.publish)
    if args.replay_part:
        print(json.dumps(replay_throughput()))
        return 0

    os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

    # the node first (the replays' file writes keep the kernel busy for a while after),
    # the replays in a fresh interpreter (the node's DDS threads can outlive rclpy's
    # shutdown)
    stalls = machine_stalls(args.seconds)
    times, estimates = node_latency(args.seconds)
    r = json.loads(
        subprocess.run(
            [sys.executable, __file__, "--replay-part"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    ms = 1e3
    p50, p99 = (np.percentile(times, q) for q in (50, 99)) if times.size else (np.inf, np.inf)
    rows = [
        (f"node: callbacks completing estimates ({len(AXLES)} axles)", f"{times.size}", "", None),
        ("node: estimates published", f"{estimates}", "", None),
        ("node: latency p50 [ms]", f"{p50 * ms:.2f}", "", None),
        (
            "node: latency p99 [ms]",
            f"{p99 * ms:.2f}",
            f"<= {TARGET_P99 * ms:.0f}",
            p99 <= TARGET_P99,
        ),
        (
            "node: latency p95 / max [ms]",
            f"{np.percentile(times, 95) * ms:.2f} / {times.max() * ms:.2f}" if times.size else "-",
            "",
            None,
        ),
        (
            f"machine: stalls > {STALL * ms:.0f} ms of a busy loop in {args.seconds:.0f} s "
            "(count / max [ms])",
            f"{stalls.size} / {stalls.max() * ms if stalls.size else 0.0:.1f}",
            "",
            None,
        ),
        (
            f"replay ({r['law']}, {r['duration']:.0f} s, median of {r['runs']}): "
            "excl. bag reading [x real time]",
            f"{r['excl']:.0f}",
            f">= {TARGET_REPLAY:.0f}",
            r["excl"] >= TARGET_REPLAY,
        ),
        (
            "replay: incl. bag reading [x real time]",
            f"{r['incl']:.0f}",
            f"(>= {TARGET_REPLAY:.0f})",
            None,
        ),
        ("replay: whole replay() call, incl. figure [x real time]", f"{r['all']:.0f}", "", None),
        (
            "replay: read / run / figure / whole call [s]",
            f"{r['read']:.2f} / {r['run']:.2f} / {r['plot']:.2f} / {r['call']:.2f}",
            "",
            None,
        ),
        ("estimator alone, samples in memory [x real time]", f"{r['alone']:.0f}", "", None),
    ]
    width = max(len(name) for name, *_ in rows)
    print(f"{'benchmark':{width}s} {'measured':>20s}  {'target':8s} verdict")
    for name, measured, target, ok in rows:
        verdict = "" if ok is None else ("ok" if ok else "MISSED")
        print(f"{name:{width}s} {measured:>20s}  {target:8s} {verdict}")
    return 0 if all(ok for *_, ok in rows if ok is not None) else 1


if __name__ == "__main__":
    sys.exit(main())
