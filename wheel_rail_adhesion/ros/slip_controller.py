"""The ``slip_controller`` ROS 2 node: the reference wheel-slide-protection (or anti-slip)
controller of :mod:`wheel_rail_adhesion.control` on the estimator's published estimate.

    slip_controller --ros-args -p mode:=braking -p wheel_radius:=0.46 -p wheel_inertia:=220.0

Subscribes to ``adhesion_estimate`` (the estimator node's output; every estimate of the
axle goes to :class:`~wheel_rail_adhesion.control.slip_target.EstimateGuidedTarget`),
``wheel_speed`` (``sensor_msgs/JointState``) and ``vehicle_speed``
(``geometry_msgs/TwistStamped``); on every wheel-speed message it runs
:class:`~wheel_rail_adhesion.control.creepage_loop.CreepageLoop` with the latest vehicle
speed and publishes the demand on ``brake_torque_command`` (``sensor_msgs/JointState``,
effort [N m] for the axle, positive retards the wheel; stamped with the wheel-speed stamp
it answers). The declared ``wheel_radius`` [m]
and ``wheel_inertia`` [kg m^2] are the rig sheet's; ``axle`` names the wheelset.
"""

from __future__ import annotations

import importlib
import math
import sys
from typing import Any

from geometry_msgs.msg import TwistStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.messages import ESTIMATE_TOPIC, OUTPUT_TYPES, estimates_from_message
from wheel_rail_adhesion.control.creepage_loop import CreepageLoop, LoopParameters
from wheel_rail_adhesion.control.slip_target import EstimateGuidedTarget
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    stamp_to_seconds,
)
from wheel_rail_adhesion.ros.conversion import joint_state_message
from wheel_rail_adhesion.ros.rig_node import COMMAND_TOPIC
from wheel_rail_adhesion.ros.spin import spin_node

NODE_NAME = "slip_controller"
QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=100)
WHEEL_SPEED_RATE = 200.0
"""Rate [Hz] of the wheel-speed messages the loop runs on (the bag contract's)."""


def message_class(type_name: str) -> Any:
    """The rclpy class of a message type ``package/msg/Name``."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


class SlipControllerNode(Node):
    """The controller (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        mode = self.declare_parameter("mode", "braking").value
        radius = float(self.declare_parameter("wheel_radius", 0.46).value)
        inertia = float(self.declare_parameter("wheel_inertia", 220.0).value)
        self.axle = self.declare_parameter("axle", "wheelset_1").value
        self.loop = CreepageLoop(
            LoopParameters(sample_rate=WHEEL_SPEED_RATE),
            mode=mode,
            declared_radius=radius,
            wheel_inertia=inertia,
        )
        self.target = EstimateGuidedTarget()
        self.vehicle_speed = math.nan
        self.last_target = math.nan
        self._pub = self.create_publisher(JointState, COMMAND_TOPIC, QOS)
        self._estimate_sub: Any = None
        self._discovery = self.create_timer(0.2, self._subscribe_estimates)
        self._subs = [
            self.create_subscription(JointState, WHEEL_SPEED, self._on_wheel_speed, QOS),
            self.create_subscription(TwistStamped, VEHICLE_SPEED, self._on_vehicle_speed, QOS),
        ]
        self.get_logger().info(f"{mode} slip control of {self.axle}")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _subscribe_estimates(self) -> None:
        """Subscribe to the estimate topic with the type its publisher advertises (the
        package's :data:`OUTPUT_TYPES` spelling when nobody publishes yet is not enough: a
        type mismatch would silently match nothing)."""
        topic = self.resolve_topic_name(ESTIMATE_TOPIC)
        for name, types in self.get_topic_names_and_types():
            if name == topic and types:
                wanted = OUTPUT_TYPES[ESTIMATE_TOPIC]
                type_name = wanted if wanted in types else types[0]
                self._estimate_sub = self.create_subscription(
                    message_class(type_name), ESTIMATE_TOPIC, self._on_estimate, QOS
                )
                self._discovery.cancel()
                self.get_logger().info(f"following {topic} ({type_name})")
                return

    def _on_estimate(self, msg: Any) -> None:
        for estimate in estimates_from_message(msg):
            if estimate.axle == self.axle:
                self.target.observe(estimate, self._now())

    def _on_vehicle_speed(self, msg: TwistStamped) -> None:
        self.vehicle_speed = float(msg.twist.linear.x)

    def _on_wheel_speed(self, msg: JointState) -> None:
        if not math.isfinite(self.vehicle_speed):
            return
        for axle, omega in zip(msg.name, msg.velocity, strict=False):
            if axle != self.axle or not math.isfinite(omega):
                continue
            self.last_target = self.target.target(self._now(), 1.0 / WHEEL_SPEED_RATE)
            torque = self.loop.update(
                wheel_speed=float(omega), vehicle_speed=self.vehicle_speed, target=self.last_target
            )
            command = joint_state_message(  # stamped with the sample it answers
                stamp_to_seconds(msg.header.stamp),
                BRAKE_TORQUE,
                {self.axle: torque},
                frame_id=self.axle,
            )
            self._pub.publish(command)


def main(args: list[str] | None = None) -> int:
    """Console script ``slip_controller``: spin the node until shutdown."""
    return spin_node(SlipControllerNode, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
