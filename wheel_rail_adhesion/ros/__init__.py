"""The ROS 2 side: the only modules that import rclpy and the ROS message packages.

Modules:
    conversion: rclpy input messages to samples and back.
    startup: what the node settles before it runs (parameter types, queue depths).
    parameters: the node's parameters declared, built into a configuration, validated.
    node: the ``adhesion_estimator`` node (topics in, the estimator, topics out).
    slip_controller: the reference slip controller node on the published estimate.
    rig_node: the closed-loop simulated rig as a node.
    spin: the console scripts' run-until-shutdown of one node.

May import: rclpy, rcl_interfaces, builtin_interfaces, std_msgs, sensor_msgs,
geometry_msgs, diagnostic_msgs, rosgraph_msgs, wheel_rail_adhesion_msgs; every subpackage
but :mod:`~wheel_rail_adhesion.cli`.
"""

__all__ = [
    "conversion",
    "node",
    "parameters",
    "rig_node",
    "slip_controller",
    "spin",
    "startup",
]
