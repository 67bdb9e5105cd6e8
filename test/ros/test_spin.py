"""ros/spin: the input-first loop hands every input over in order, and the node's other
entities (a timer, another subscription, its parameter services) keep being served, also
while the inputs flood; it returns when the context shuts down."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
import rclpy
from conftest import wait_for
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Int64

from wheel_rail_adhesion.ros.spin import OTHERS_PERIOD, TAKES_PER_ROUND, spin_inputs_first

QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=5000
)
FLOOD = 3000
"""Messages published as fast as possible: many more than one round takes."""


class Listener(Node):
    """A node with one input, one other subscription, a fast timer and a parameter."""

    def __init__(self, context: Context) -> None:
        super().__init__("spin_listener", context=context)
        self.declare_parameter("gain", 1.0)
        self.inputs: list[int] = []
        self.others: list[int] = []
        self.ticks: list[int] = []  # len(self.inputs) at each timer call
        self.input = self.create_subscription(Int64, "spin_input", self._on_input, QOS)
        self.create_subscription(Int64, "spin_other", lambda m: self.others.append(m.data), QOS)
        self.create_timer(0.02, lambda: self.ticks.append(len(self.inputs)))

    def _on_input(self, msg: Int64) -> None:
        self.inputs.append(msg.data)
        time.sleep(20e-6)  # an estimator's work: the queue fills while one is handled


@pytest.fixture
def spinning() -> Iterator[tuple[Listener, Node, Context, threading.Thread]]:
    context = Context()
    rclpy.init(context=context)
    listener = Listener(context)
    talker = rclpy.create_node("spin_talker", context=context)
    thread = threading.Thread(
        target=spin_inputs_first, args=(listener, [listener.input]), daemon=True
    )
    thread.start()
    try:
        yield listener, talker, context, thread
    finally:
        rclpy.try_shutdown(context=context)
        thread.join(timeout=5)
        talker.destroy_node()
        listener.destroy_node()


def connected(publisher, subscribers: int = 1) -> None:
    wait_for(lambda: publisher.get_subscription_count() >= subscribers, 10, "the listener")


def test_every_input_arrives_in_order_while_the_other_entities_are_served(spinning) -> None:
    listener, talker, _, _ = spinning
    inputs = talker.create_publisher(Int64, "spin_input", QOS)
    other = talker.create_publisher(Int64, "spin_other", QOS)
    connected(inputs)
    connected(other)
    for i in range(FLOOD):
        inputs.publish(Int64(data=i))
        if i % 100 == 0:
            other.publish(Int64(data=i))
    wait_for(lambda: len(listener.inputs) == FLOOD, 20, "every input")
    assert listener.inputs == list(range(FLOOD))
    wait_for(lambda: len(listener.others) == FLOOD // 100, 5, "the other subscription")
    assert listener.others == list(range(0, FLOOD, 100))
    # the timer kept firing while the flood was being taken, not only after it
    assert any(0 < n < FLOOD for n in listener.ticks), listener.ticks[:20]
    assert FLOOD > 3 * TAKES_PER_ROUND


def test_parameter_services_answer_and_shutdown_returns(spinning) -> None:
    listener, talker, context, thread = spinning
    client = AsyncParameterClient(talker, "spin_listener")
    assert client.wait_for_services(timeout_sec=10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(talker)
    started = time.monotonic()
    future = client.set_parameters([Parameter("gain", value=2.5)])
    executor.spin_until_future_complete(future, timeout_sec=10)
    assert future.done() and future.result().results[0].successful
    assert time.monotonic() - started < 5
    assert listener.get_parameter("gain").value == 2.5
    executor.shutdown()
    rclpy.shutdown(context=context)
    thread.join(timeout=10 * OTHERS_PERIOD + 2)
    assert not thread.is_alive(), "spin_inputs_first did not return after shutdown"
