"""The estimator, as the data flows: samples -> alignment -> plausibility gate ->
measurement -> law filter (bank) -> limit propagation -> trust check -> outputs. The one
code path the node and the replay share; no ROS, no files.

Modules:
    samples: the input, one sensor reading on the sensor clock.
    alignment: the three asynchronous streams aligned on the sensor clock.
    plausibility: each sample checked against what a wheelset can do.
    measurement: aligned samples to one adhesion measurement per publish period.
    radius_calibration: the rolling-radius error learnt while rolling freely.
    creep_curve: the creep curve family the filter estimates (a law inside Polach).
    law_filter: the extended Kalman filter on one curve's parameters.
    law_bank: a bank of law filters with model probabilities (``friction_law: auto``).
    limit_propagation: the limit's mean and spread by the unscented transform.
    trust: what the published limit may claim, checked against the data.
    demonstrated: the adhesion the rails have shown, a bound and bracket of the peak (for trust).
    consistency: the windowed NIS test of a law filter's innovations (for trust).
    extrapolation: sigma for what the model extrapolates beyond the data (for trust).
    falling_branch: a bracketed peak's falling branch as the rails showed it (for trust).
    flagged_change: whether a change flagged beyond a bracketed peak was one (for trust).
    after_change: what a forgotten surface still says of the limit (for trust).
    settings: the estimator's settings (``EstimatorConfig``) and their params keys.
    estimator: the estimator that runs all of it per axle.
    outputs: what it says per axle (``AdhesionEstimate``, ``AxleStatus``).

May import: numpy, scipy, filterpy, numba; :mod:`~wheel_rail_adhesion.physics`,
:mod:`~wheel_rail_adhesion.config` (keys, rig sheet), :mod:`~wheel_rail_adhesion.contract`,
:mod:`~wheel_rail_adhesion.errors`. Never rclpy, rosbags or a file format.
"""

__all__ = [
    "after_change",
    "alignment",
    "consistency",
    "creep_curve",
    "demonstrated",
    "estimator",
    "extrapolation",
    "falling_branch",
    "flagged_change",
    "law_bank",
    "law_filter",
    "limit_propagation",
    "measurement",
    "outputs",
    "plausibility",
    "radius_calibration",
    "samples",
    "settings",
    "trust",
]
