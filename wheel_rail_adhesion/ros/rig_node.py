"""The ``wsp_rig`` ROS 2 node: the closed-loop rig of :mod:`wheel_rail_adhesion.sim.closed_loop`
in real time, publishing the contract's topics and taking a torque command.

    wsp_rig --ros-args -p scenario:=braking_200kmh -p wet:=true -p effects:=true

Every tick of a ``1/sensor_rate`` timer it advances the rig's own clock by one sample
period, integrates the plant (:class:`~wheel_rail_adhesion.sim.closed_loop.LoopPlant`) over
it in steps of at most ``time_step`` and publishes ``wheel_speed`` and ``brake_torque``
(``sensor_msgs/JointState``, velocity [rad/s] / effort [N m] for the axle) and, every
second period, ``vehicle_speed`` (``geometry_msgs/TwistStamped``, ``twist.linear.x`` [m/s]),
stamped with the rig's clock (node clock at the start plus rig time), with the sensor
noise and quantisation of
:class:`~wheel_rail_adhesion.sim.sensors.SensorSuite` (the bag contract's), and the
``sensor_delay`` effect as a later stamp. The demand arrives on ``brake_torque_command``
(``sensor_msgs/JointState``, effort [N m] for the axle, positive retards). When the run
reaches its end speed the node stops the plant and logs the distance run. A starved
process (a late tick) slows the rig's clock down instead of integrating a burst with a
stale demand: the loop stays closed in rig time, which then runs behind the wall clock.
Once a controller has answered (its command stamped with the wheel-speed stamp it acts
on), the rig waits up to ``max_wait_ticks`` ticks for the answer to each sample before it
advances: the loop delay in rig time stays one sample however busy the machine is.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    stamp_to_seconds,
)
from wheel_rail_adhesion.ros.conversion import joint_state_message, twist_message
from wheel_rail_adhesion.ros.spin import spin_node
from wheel_rail_adhesion.sim.closed_loop import DEMO_SCENARIOS, LoopPlant, WetPatches
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG
from wheel_rail_adhesion.sim.sensors import SensorSuite
from wheel_rail_adhesion.sim.true_effects import RigEffects

NODE_NAME = "wsp_rig"
COMMAND_TOPIC = "brake_torque_command"
"""Topic of the torque demand (``sensor_msgs/JointState`` effort [N m], positive retards)."""
QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=50)
"""Reliable keep-last 50: matches both the estimator's sensor-data and reliable inputs."""


class RigNode(Node):
    """The real-time rig (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        names = {s.name: s for s in DEMO_SCENARIOS}
        name = self.declare_parameter("scenario", "braking_200kmh").value
        wet = bool(self.declare_parameter("wet", True).value)
        effects = bool(self.declare_parameter("effects", True).value)
        self.time_step = float(self.declare_parameter("time_step", 0.002).value)
        rate = float(self.declare_parameter("sensor_rate", 200.0).value)
        if name not in names:
            raise ValueError(f"unknown scenario {name!r}; known: {', '.join(names)}")
        scenario = names[name]
        if not wet:
            scenario = dataclasses.replace(scenario, patches=WetPatches())
        if not effects:
            scenario = dataclasses.replace(scenario, effects=RigEffects())
        self.scenario = scenario
        self.plant = LoopPlant(scenario)
        self.sensors = SensorSuite()
        self.rng = np.random.default_rng(scenario.seed)
        self.axle = BUNDLED_RIG.axles[0]
        self.command = 0.0
        self.ticks = 0
        self.done = False
        self._pubs = {
            WHEEL_SPEED: self.create_publisher(JointState, WHEEL_SPEED, QOS),
            BRAKE_TORQUE: self.create_publisher(JointState, BRAKE_TORQUE, QOS),
            VEHICLE_SPEED: self.create_publisher(TwistStamped, VEHICLE_SPEED, QOS),
        }
        self._command_sub = self.create_subscription(
            JointState, COMMAND_TOPIC, self._on_command, QOS
        )
        self.period = 1.0 / rate
        self.max_wait = int(self.declare_parameter("max_wait_ticks", 4).value)
        self.rig_time = 0.0
        self._start = self._now()
        self._published = self._start
        self._answered: float | None = None
        self._waits = 0
        self._timer = self.create_timer(self.period, self._tick)
        self.get_logger().info(f"rig {scenario.name} ({scenario.mode}), effects {effects}")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg: JointState) -> None:
        """Take the demand for the axle (effort [N m]) and the wheel-speed stamp it
        answers (its header.stamp)."""
        for axle, effort in zip(msg.name, msg.effort, strict=False):
            if axle == self.axle and np.isfinite(effort):
                self.command = float(effort)
                self._answered = stamp_to_seconds(msg.header.stamp)

    def _tick(self) -> None:
        """Advance the rig's clock by one sample period and publish its readings."""
        if not rclpy.ok():
            return
        waiting = self._answered is not None and self._answered < self._published - 1e-6
        if waiting and self._waits < self.max_wait:
            self._waits += 1  # the controller has not answered the last sample yet
            return
        self._waits = 0
        self._advance(self.period)
        self.rig_time += self.period
        self._published = self._start + self.rig_time
        try:
            self._publish(self._published)
        except Exception:  # the context went away during shutdown
            if rclpy.ok():
                raise

    def _advance(self, elapsed: float) -> None:
        """Integrate the plant over ``elapsed`` [s] in steps of at most time_step."""
        if self.done:
            return
        steps = max(1, int(np.ceil(elapsed / self.time_step - 1e-9)))
        for _ in range(steps):
            self.plant.step(self.command, elapsed / steps)
        if self.plant.finished:
            self.done = True
            self.get_logger().info(
                f"end speed reached after {self.plant.distance:.0f} m; plant stopped"
            )

    def _publish(self, time: float) -> None:
        """The readings at ``time`` [s]: wheel speed and torque, vehicle speed every second
        sample."""
        plant, delay = self.plant, self.scenario.effects.sensor_delay
        readings = {
            WHEEL_SPEED: plant.omega,
            BRAKE_TORQUE: plant.torque,
            VEHICLE_SPEED: plant.speed,
        }
        self.ticks += 1
        for channel, value in readings.items():
            if channel == VEHICLE_SPEED and self.ticks % 2:
                continue
            spec = self.sensors.spec(channel)
            reading = float(spec.measure(np.array(value), self.rng))
            stamp = time + delay.delay_of(channel)
            msg = (
                twist_message(stamp, reading, frame_id=self.axle)
                if channel == VEHICLE_SPEED
                else joint_state_message(stamp, channel, {self.axle: reading}, frame_id=self.axle)
            )
            self._pubs[channel].publish(msg)


def main(args: list[str] | None = None) -> int:
    """Console script ``wsp_rig``: spin the node until shutdown."""
    return spin_node(RigNode, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
