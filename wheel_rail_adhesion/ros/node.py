"""The ``adhesion_estimator`` ROS 2 node: topics in, the estimator core, topics out.

    adhesion_estimator --ros-args --params-file <recording>/rig.yaml [-p use_sim_time:=true]

A thin door onto :class:`~wheel_rail_adhesion.estimation.estimator.AdhesionEstimator` —
the same object the offline replay drives — with the input conversion of
:mod:`wheel_rail_adhesion.ros.conversion` and the output messages of
:mod:`wheel_rail_adhesion.bag.messages`.

Inputs (relative names, remappable): ``wheel_speed`` and ``brake_torque``
(``sensor_msgs/JointState``), ``vehicle_speed`` (``geometry_msgs/TwistStamped``), with
sensor-data QoS, or reliable keep-last 1000 when ``reliable_inputs`` is true (tests, bag
playback); taken as CDR bytes and read without a message object
(:func:`~wheel_rail_adhesion.ros.conversion.samples_from_cdr`), in the input-first loop of
:func:`~wheel_rail_adhesion.ros.spin.spin_inputs_first`.

Outputs (reliable, keep-last ``startup.OUTPUT_BUFFER`` seconds of estimates): every estimate
at once on ``adhesion_limit`` (``Vector3Stamped``, ``mu_max = msg.vector.x``, for consumers
without the interface package) and ``adhesion_estimate``
(``wheel_rail_adhesion_msgs/AdhesionEstimate``, every field typed), stamped with the input
(sensor) time;
``/diagnostics`` per axle every ``diagnostics_period``, and at once when a level changes (a
silent or stale input, a refused sample, an axle's status). Each is published as the bytes
:func:`~wheel_rail_adhesion.bag.messages.serialize` makes — the bytes the replay writes
into its bag.

Parameters are declared from :mod:`wheel_rail_adhesion.config.keys`: the rig keys are
read-only and required (a rig sheet such as a recording's ``rig.yaml``); of the estimator
keys, the ``runtime`` ones may be set while running (validated, then applied with
``AdhesionEstimator.retune``), the others are read-only.

The node never dies on a bad message: an exception while handling one message is caught,
logged (throttled), counted and reported on ``/diagnostics``. All callbacks run in the
node's default (mutually exclusive) callback group, so the estimator needs no lock.
"""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import (
    SetParametersResult,
)
from rclpy.clock import ClockChange, JumpThreshold, TimeJump
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from wheel_rail_adhesion_msgs.msg import AdhesionEstimate as AdhesionEstimateMsg

from wheel_rail_adhesion.bag.diagnostics import NODE_ERRORS, REJECTION_REASONS, DiagnosticsReporter
from wheel_rail_adhesion.bag.messages import (
    DIAGNOSTICS_TOPIC,
    ESTIMATE_TOPIC,
    INPUT_TOPICS,
    LIMIT_TOPIC,
    output_messages,
    serialize,
)
from wheel_rail_adhesion.config.rig_sheet import DEFAULT_NODE_NAME
from wheel_rail_adhesion.errors import MessageError, NodeConfigurationError
from wheel_rail_adhesion.estimation.alignment import BACKWARD_JUMP
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    Output,
)
from wheel_rail_adhesion.estimation.samples import (
    CHANNELS,
    Sample,
)
from wheel_rail_adhesion.ros.conversion import INPUT_TYPES, samples_from_cdr
from wheel_rail_adhesion.ros.parameters import declare_parameters, tuning_values, validate_tuning
from wheel_rail_adhesion.ros.spin import spin_node
from wheel_rail_adhesion.ros.startup import (
    output_qos_for,
    params_files,
)

NODE_NAME = DEFAULT_NODE_NAME
RELIABLE_INPUT_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=1000
)
"""Inputs with ``reliable_inputs``: nothing lost while a test or ``ros2 bag play`` bursts."""
WATCH_PERIOD_MIN = 0.02
"""Shortest period [s] of the input watch (see ``_watch``)."""
CLOCK_JUMP_BACK = BACKWARD_JUMP
"""A backward jump of the node clock by more than this [s] (a looping bag under
use_sim_time) resets the estimator; the same threshold the aligner applies to stamps."""
LOG_THROTTLE = 5.0
"""At most one log line per this many seconds [s] for the per-message problems."""


class AdhesionEstimatorNode(Node):
    """ROS 2 door onto the estimator (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        # the given parameters (params files, -p, parameter_overrides) are declared as
        # given, read back through the public API, then re-declared with their descriptors
        super().__init__(
            NODE_NAME, **(kwargs | {"automatically_declare_parameters_from_overrides": True})
        )
        rig, config = declare_parameters(self)
        self.estimator = AdhesionEstimator(rig, config)
        self.reporter = DiagnosticsReporter(self.get_name(), rig.axles)
        self._live = None
        if self.get_parameter("auto_effects").value:  # ROS-free worker (analysis/live.py)
            from wheel_rail_adhesion.analysis.live import LiveAnalysis

            self._live = LiveAnalysis(rig, config, start_method="spawn")
        self.errors: Counter[str] = Counter()  # ros_messages.NODE_ERRORS
        self.last_error: str | None = None
        self._last_receive: dict[str, Time] = {}

        inputs_qos = (
            RELIABLE_INPUT_QOS
            if self.get_parameter("reliable_inputs").value
            else qos_profile_sensor_data
        )
        output_qos = output_qos_for(len(rig.axles), config.publish_rate)
        self._output_pubs = {
            LIMIT_TOPIC: self.create_publisher(Vector3Stamped, LIMIT_TOPIC, output_qos),
            ESTIMATE_TOPIC: self.create_publisher(AdhesionEstimateMsg, ESTIMATE_TOPIC, output_qos),
        }
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        self._inputs = [
            self.create_subscription(
                INPUT_TYPES[channel],
                INPUT_TOPICS[channel],
                self._handler(channel, partial(samples_from_cdr, channel=channel)),
                inputs_qos,
                raw=True,
            )
            for channel in CHANNELS
        ]
        self._timer = self.create_timer(
            self.get_parameter("diagnostics_period").value, self._publish_diagnostics
        )
        self._published_levels: tuple[Any, ...] | None = None
        self._refusals_reported = 0
        self._watch_timer = self.create_timer(
            max(config.stale_timeout / 4.0, WATCH_PERIOD_MIN), self._watch
        )
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(
                min_forward=None,
                min_backward=Duration(seconds=-CLOCK_JUMP_BACK),
                on_clock_change=True,
            ),
            post_callback=self._on_time_jump,
        )
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f"estimating axles {', '.join(rig.axles)} with {config.friction_law}; inputs "
            f"{'reliable' if inputs_qos is RELIABLE_INPUT_QOS else 'sensor-data'} QoS"
        )

    @property
    def input_subscriptions(self) -> list[Any]:
        """The three sensor subscriptions (raw: CDR bytes in), spun input-first
        (:func:`~wheel_rail_adhesion.ros.spin.spin_inputs_first`)."""
        return list(self._inputs)

    def destroy_node(self) -> None:
        """Stop the live analysis worker (if any), then destroy the node."""
        if self._live is not None:
            self._live.close()
        super().destroy_node()

    # -- parameters ---------------------------------------------------------------------
    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """On-set callback: see :func:`~wheel_rail_adhesion.ros.parameters.validate_tuning`."""
        return validate_tuning(self.estimator.config, parameters)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Post-set callback: retune the running estimator with the accepted tuning keys
        (``AdhesionEstimator.retune`` keeps its state)."""
        if tuning := tuning_values(parameters):
            self.estimator.retune(tuning)
            self.get_logger().info(f"retuned: {tuning}")

    # -- inputs -------------------------------------------------------------------------
    def _handler(
        self, channel: str, convert: Callable[[Any], Sequence[Sample]]
    ) -> Callable[[Any], None]:
        """Subscription callback for ``channel``: convert, estimate, publish; never raise."""

        def on_message(msg: Any) -> None:
            now = self.get_clock().now()
            if now.nanoseconds > 0:  # sim time before the first /clock reads 0: no receipt
                self._last_receive[channel] = now
            try:
                for sample in convert(msg):
                    self._publish(self.estimator.add(sample))
            except MessageError as err:
                self._refuse("malformed_message", str(err))
            except Exception as err:  # the node outlives any single bad message
                self._refuse("callback_error", f"{channel}: {type(err).__name__}: {err}")

        return on_message

    def _refuse(self, reason: str, text: str) -> None:
        self.errors[reason] += 1
        self.last_error = f"{reason}: {text}"
        self.get_logger().warning(
            f"{self.last_error} ({self.errors[reason]} so far)",
            throttle_duration_sec=LOG_THROTTLE,
        )

    def _publish(self, outputs: list[Output]) -> None:
        """Publish each estimate at once on both output topics."""
        for out in outputs:
            if isinstance(out, AdhesionEstimate):
                for topic, raw in output_messages(out):
                    self._output_pubs[topic].publish(raw)
        self.reporter.observe(outputs)
        if self._live is not None:  # never waits: only what the worker has finished
            for adoption in self._live.observe(outputs):
                self.estimator.adopt(
                    adoption.params,
                    axle=adoption.axle,
                    states=adoption.states,
                    stamp=adoption.stamp,
                )
                self.get_logger().info(
                    f"auto effects: {adoption.axle} adopts {', '.join(adoption.effects)} "
                    f"(window to {adoption.stamp:.3f} s)"
                )

    # -- time ---------------------------------------------------------------------------
    def _on_time_jump(self, jump: TimeJump) -> None:
        """Time went back (a looping bag) or the time source changed: start afresh."""
        self._last_receive.clear()
        if jump.clock_change in (ClockChange.ROS_TIME_ACTIVATED, ClockChange.ROS_TIME_DEACTIVATED):
            return
        self.estimator.reset()
        self.reporter.forget()
        self.get_logger().info(
            f"clock jumped back by {-jump.delta.nanoseconds / 1e9:.3f} s: estimator reset"
        )

    def _silent_inputs(self, now: Time) -> tuple[list[str], list[str]]:
        """(silent channels with their silence, channels still waiting for a first
        message) on the node clock; nothing is judged while sim time still reads 0."""
        errors: list[str] = []
        waiting: list[str] = []
        if now.nanoseconds > 0:
            timeout = self.estimator.config.stale_timeout
            for channel in CHANNELS:
                last = self._last_receive.get(channel)
                if last is None:
                    waiting.append(channel)
                elif (age := (now - last).nanoseconds / 1e9) > timeout:
                    errors.append(f"no {channel} input for {age:.1f} s")
        return errors, waiting

    def _stale_axles(self) -> list[Any]:
        """Stale axles: with several axles against the other axles' wheel speeds (one
        topic, so its delivery lag under load is no stale sensor), with one against the
        data clock (there is nothing else to compare with)."""
        return self.estimator.stale_axles(across_topics=len(self.estimator.axles) == 1)

    def _refusals(self) -> int:
        """Input samples and messages refused so far (every reason)."""
        counts = self.estimator.counters + self.errors
        return sum(counts[k] for k in (*REJECTION_REASONS, *NODE_ERRORS))

    def _levels(self, now: Time) -> tuple[Any, ...]:
        """What decides the /diagnostics levels: silent and waiting inputs, stale axles,
        refusals since the last report, each axle's latest status."""
        silent = self._silent_inputs(now)
        return (
            tuple(e.split(" input")[0] for e in silent[0]),
            tuple(silent[1]),
            tuple(s.axle for s in self._stale_axles()),
            self._refusals() > self._refusals_reported,
            tuple(
                getattr(o, "status", getattr(o, "reason", None))
                for o in self.reporter.latest.values()
            ),
        )

    def _watch(self) -> None:
        """Every stale_timeout/4: publish /diagnostics at once when a level would change
        (a silent or stale input, a refusal, an axle's status), not only on the period, so
        a stale input shows within about 1.25 stale_timeout."""
        try:
            if self._levels(self.get_clock().now()) != self._published_levels:
                self._publish_diagnostics()
        except Exception as err:  # the watch must not take the node down
            self._refuse("callback_error", f"watch: {type(err).__name__}: {err}")

    def _publish_diagnostics(self) -> None:
        """Per-axle /diagnostics: stale axles on the data clock, silent inputs on the node
        clock (not judged before the first /clock message, when sim time still reads 0)."""
        try:
            now = self.get_clock().now()
            errors, waiting = self._silent_inputs(now)
            self._published_levels = self._levels(now)
            self._refusals_reported = self._refusals()
            warnings = [f"waiting for first input on {', '.join(waiting)}"] if waiting else []
            report = self.reporter.report(
                now.nanoseconds / 1e9,
                counters=self.estimator.counters + self.errors,
                last_rejection=self.estimator.last_rejection,
                last_error=self.last_error,
                stale=self._stale_axles(),
                input_errors=errors,
                input_warnings=warnings,
            )
            self._diagnostics_pub.publish(serialize(report))
        except Exception as err:  # a report must not take the node down either
            self._refuse("callback_error", f"diagnostics: {type(err).__name__}: {err}")


def main(args: list[str] | None = None) -> int:
    """Console script ``adhesion_estimator``: init, spin until shutdown, clean up; a
    configuration the node refuses exits 2 with one line naming the params file."""

    def describe(err: Exception) -> str:
        files = params_files(sys.argv if args is None else args)
        where = f" (params file {', '.join(files)})" if files else ""
        return f"{' '.join(str(err).split())}{where}"

    return spin_node(
        AdhesionEstimatorNode,
        NODE_NAME,
        args,
        refused=(NodeConfigurationError, ParameterException),
        describe=describe,
        inputs=lambda node: node.input_subscriptions,
    )


if __name__ == "__main__":
    sys.exit(main())
