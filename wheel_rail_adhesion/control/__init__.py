"""Reference slip control on the published adhesion estimate (plain Python, no ROS).

:mod:`.slip_target` turns the estimate into a creepage target (estimator-guided), or gives a
fixed or an externally known target; :mod:`.creepage_loop` holds the measured creepage at the
target with the brake (wheel-slide protection) or motor (anti-slip) torque.

May import: numpy; :mod:`~wheel_rail_adhesion.estimation` (the outputs). Never ROS.
"""

from wheel_rail_adhesion.control.creepage_loop import (
    BRAKING,
    MOTORING,
    CreepageLoop,
    LoopParameters,
)
from wheel_rail_adhesion.control.slip_target import (
    EstimateGuidedTarget,
    FixedTarget,
    TargetParameters,
)

__all__ = [
    "BRAKING",
    "MOTORING",
    "CreepageLoop",
    "EstimateGuidedTarget",
    "FixedTarget",
    "LoopParameters",
    "TargetParameters",
]
