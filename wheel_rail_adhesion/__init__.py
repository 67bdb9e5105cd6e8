"""Wheel-rail adhesion estimation: the physics, a ROS-free estimator, its ROS 2 node, the
offline replay, the analyser, the tuner and a roller-rig simulator.

The subpackages, in the order the data flows:

    physics/     friction laws, contact, Polach, FASTSIM, Carter, peak, effect models
    config/      the key table, the rig sheet, params files
    estimation/  samples -> alignment -> gate -> measurement -> filter -> limit -> outputs
    bag/         recordings read and written, output messages, /diagnostics (rosbags)
    ros/         the nodes (the only rclpy importers)
    replay/      a recording through the estimator, outputs to files
    analysis/    the effect the model lacks, fitted
    tuning/      the filter's noise levels tuned against recordings
    sim/         the roller-rig simulator
    control/     a reference slip controller on the estimate
    evaluation/  the scenario matrix
    cli/         one module per command

Top-level modules: :mod:`.contract` (the recording and topic contract, the published
vocabulary), :mod:`.errors` (the exceptions), :mod:`.output_paths` (outputs never replace
what the tool did not write). Importing the package imports no subpackage.
"""

__all__ = [
    "analysis",
    "bag",
    "cli",
    "config",
    "contract",
    "control",
    "errors",
    "estimation",
    "evaluation",
    "output_paths",
    "physics",
    "replay",
    "ros",
    "sim",
    "tuning",
]
