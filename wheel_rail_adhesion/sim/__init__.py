"""The roller-rig simulator: a braked wheelset on a speed-controlled roller, its true
contact and effects (named ``Rig*``, apart from the estimator's effect models), sensors,
controllers, scenarios, and recordings written from it.

Modules:
    true_contact: the rig's true contact (surfaces, the layer between them, effects).
    true_effects: the rig's true effects (``RigThermal``, ``RigCleaning``, ...).
    profiles: time profiles of a test (creepage target, roller speed, supply).
    sensors: sampling, noise, quantisation, stamps, drops, latency.
    control: the rig's brake slip controller.
    simulator: the simulation itself.
    scenarios: named test scenarios and their overrides.
    simulate: a scenario written as a recording folder.
    closed_loop: a slip controller with the estimator in the loop.
    closed_loop_report: the wheel-slide-protection demo's report.

May import: numpy, yaml, matplotlib; :mod:`~wheel_rail_adhesion.physics`,
:mod:`~wheel_rail_adhesion.config`, :mod:`~wheel_rail_adhesion.bag` (writing),
:mod:`~wheel_rail_adhesion.estimation` (samples; the estimator in closed_loop),
:mod:`~wheel_rail_adhesion.control`, the top-level modules.
"""

__all__ = [
    "closed_loop",
    "closed_loop_report",
    "control",
    "profiles",
    "scenarios",
    "sensors",
    "simulate",
    "simulator",
    "true_contact",
    "true_effects",
]
