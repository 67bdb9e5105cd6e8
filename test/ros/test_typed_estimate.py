"""The typed estimate over DDS: the real node process publishes
``wheel_rail_adhesion_msgs/AdhesionEstimate`` on ``adhesion_estimate``, and an rclpy
subscriber in another process receives every field of the estimator's output.

The node process, the probe and the recorded messages are test_node's (imported from it).
"""

from __future__ import annotations

import threading
import time
from dataclasses import fields
from pathlib import Path

import pytest
import test_node
import yaml
from test_node import (
    ALIGNMENT_DELAY,
    PACE,
    RELIABLE,
    RIG_YAML,
    Probe,
    offline_limits,
    recorded_messages,
    wait_for,
)
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

from wheel_rail_adhesion.bag.messages import ESTIMATE_STATUS, ESTIMATE_TOPIC, estimates_from_message
from wheel_rail_adhesion.estimation.samples import stamp_to_seconds

probe = test_node.probe  # the node test's fixtures: its probe node and node process
start_node = test_node.start_node

SPAN = 5.0
"""Seconds of the recording replayed (braking starts at about 2.5 s, so the estimates go
from not excited to ok)."""


def test_the_node_publishes_every_field_typed(probe: Probe, start_node, tmp_path: Path) -> None:
    received: list[AdhesionEstimateMsg] = []
    lock = threading.Lock()

    def on_estimate(msg: AdhesionEstimateMsg) -> None:
        with lock:
            received.append(msg)

    subscription = probe.node.create_subscription(
        AdhesionEstimateMsg, ESTIMATE_TOPIC, on_estimate, RELIABLE
    )
    params = tmp_path / "params.yaml"
    sheet = yaml.safe_load(RIG_YAML.read_text())
    sheet["adhesion_estimator"]["ros__parameters"]["alignment_delay"] = ALIGNMENT_DELAY
    params.write_text(yaml.safe_dump(sheet))
    node = start_node(params_file=params)
    wait_for(lambda: subscription.get_publisher_count() >= 1, 10, "the estimate publisher")
    messages = recorded_messages(SPAN)
    expected = offline_limits(messages, params)
    assert len(expected) > 200
    probe.replay(messages, pace=PACE)

    def count() -> int:
        with lock:
            return len(received)

    wait_for(lambda: count() >= len(expected), 30, f"{len(expected)} typed estimates")
    time.sleep(0.2)
    with lock:
        live = list(received)
    probe.node.destroy_subscription(subscription)
    assert len(live) == len(expected)
    statuses = set()
    for msg, est in zip(live, expected, strict=True):
        assert msg.header.frame_id == msg.axle == est.axle
        assert stamp_to_seconds(msg.header.stamp) == pytest.approx(est.stamp, abs=1e-6)
        assert msg.status == ESTIMATE_STATUS[est.status]
        (decoded,) = estimates_from_message(msg)
        for f in fields(est):
            got, want = getattr(decoded, f.name), getattr(est, f.name)
            if isinstance(want, float) and f.name != "stamp":
                # live stamps go through the header's nanoseconds: the last bits may differ
                assert got == pytest.approx(want, abs=1e-9, rel=0), f.name
            elif f.name != "stamp":
                assert got == want, f.name
        statuses.add(est.status)
    assert {"not_excited", "ok"} <= statuses, statuses
    assert node.alive()
