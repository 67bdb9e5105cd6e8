"""Run one node until shutdown: the ``main`` every console script of the package shares,
and the input-first spin loop of the estimator node.

rclpy's executors hand every message to its callback through a wait set rebuilt over all of
the node's entities and a :class:`~rclpy.task.Task` per callback: about 0.4 ms of Python per
message on a slow 2-core machine, 22 % of a core at the 500 messages/s of an 8-axle rig,
before the callback did anything (``benchmarks/bench_faults.py``). :func:`spin_inputs_first`
waits on the high-rate input subscriptions alone, takes every message queued on each and
calls its callback directly, and leaves everything else (timers, parameter services, the
clock) to a standard executor that it runs without blocking every ``others_period``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from typing import Any, TypeVar

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor, TimeoutException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.subscription import Subscription

N = TypeVar("N", bound=Node)

OTHERS_PERIOD = 0.01
"""Longest time [s] between two passes of the standard executor over the node's other
entities: the most a timer or a parameter request waits behind the inputs."""
OTHERS_PER_PASS = 16
"""Most callbacks one standard-executor pass runs, so that a flood of other work cannot
hold the inputs back."""
TAKES_PER_ROUND = 100
"""Most messages taken from one input per round, so that inputs arriving faster than they
are handled cannot hold the timers back."""


def spin_node(
    make_node: Callable[[], N],
    name: str,
    args: list[str] | None = None,
    *,
    refused: tuple[type[Exception], ...] = (ValueError,),
    describe: Callable[[Exception], str] = str,
    inputs: Callable[[N], Sequence[Subscription]] | None = None,
) -> int:
    """Init rclpy, spin the node ``make_node`` builds until shutdown, clean up.

    With ``inputs`` (the node's high-rate subscriptions) the node runs in
    :func:`spin_inputs_first`, otherwise in ``rclpy.spin``. Returns the exit status: 0
    after Ctrl-C or an external shutdown, 2 when the node refuses its configuration (one of
    ``refused``, printed as one line ``name: error: ...`` with ``describe``).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        if inputs is None:
            rclpy.spin(node)
        else:
            spin_inputs_first(node, inputs(node))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # Ctrl-C can shut the context down while a message is being taken; rclpy then
        # raises from the take ("Unable to convert call argument"). Only then is it noise.
        if rclpy.ok():
            raise
    except refused as err:
        print(f"{name}: error: {describe(err)}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def spin_inputs_first(
    node: Node, inputs: Sequence[Subscription], *, others_period: float = OTHERS_PERIOD
) -> None:
    """Spin ``node`` until its context shuts down, the messages of ``inputs`` first.

    Each round waits at most ``others_period`` [s] for a message on ``inputs``, takes every
    message queued on each of them (in order, per subscription) and calls its callback in
    this thread; at least every ``others_period``, and whenever no input came, one pass of
    a :class:`~rclpy.executors.SingleThreadedExecutor` that leaves ``inputs`` alone runs
    whatever else is ready without waiting. Every callback runs in this one thread, so the
    node's callbacks never overlap, as in its default mutually exclusive callback group.
    A shutdown of the context ends the loop (an exception raised after it is its echo).
    """
    executor = _OthersExecutor(inputs, context=node.context)
    executor.add_node(node)
    wait_ns = max(int(others_period * 1e9), 1)
    next_pass = time.monotonic()
    try:
        while node.context.ok():
            took = _take_inputs(node, inputs, wait_ns)
            now = time.monotonic()
            if not took or now >= next_pass:
                _run_others(executor)
                next_pass = now + others_period
    except Exception:
        # a shutdown while waiting or taking invalidates the wait set and the handles
        if node.context.ok():
            raise
    finally:
        executor.shutdown(timeout_sec=0)


def _take_inputs(node: Node, inputs: Sequence[Subscription], wait_ns: int) -> int:
    """Wait up to ``wait_ns`` [ns] for any of ``inputs``, then hand the queued messages of
    each ready one (up to TAKES_PER_ROUND) to its callback; the number of messages taken."""
    context = node.context.handle
    assert context is not None, "the node's context was never initialised"
    with ExitStack() as held:  # the handles stay valid while the wait set points at them
        held.enter_context(context)
        wait_set = _rclpy.WaitSet(len(inputs), 0, 0, 0, 0, 0, context)
        for sub in inputs:
            held.enter_context(sub.handle)
            wait_set.add_subscription(sub.handle)
        wait_set.wait(wait_ns)
        ready = wait_set.get_ready_entities("subscription")
    taken = 0
    for sub in inputs:
        if sub.handle.pointer not in ready:
            continue
        for _ in range(TAKES_PER_ROUND):
            with sub.handle:
                message = sub.handle.take_message(sub.msg_type, sub.raw)
            if message is None:
                break
            taken += 1
            sub.callback(message[0])
    return taken


class _OthersExecutor(SingleThreadedExecutor):
    """A single-threaded executor that leaves the input subscriptions alone (they are
    never in its wait set): everything of the node but the inputs."""

    def __init__(self, inputs: Sequence[Subscription], *, context: Context) -> None:
        super().__init__(context=context)
        self._inputs = frozenset(id(sub) for sub in inputs)

    def can_execute(self, entity: Any) -> bool:
        return id(entity) not in self._inputs and super().can_execute(entity)


def _run_others(executor: SingleThreadedExecutor) -> None:
    """Run up to OTHERS_PER_PASS ready callbacks of ``executor``, not waiting for any."""
    for _ in range(OTHERS_PER_PASS):
        try:
            handler, _, _ = executor.wait_for_ready_callbacks(timeout_sec=0)
        except TimeoutException:
            return
        handler()
        if (error := handler.exception()) is not None:
            raise error
