"""What the estimator says per axle: an :class:`AdhesionEstimate`, or an
:class:`AxleStatus` when it has none.

Plain records without numerical dependencies, so that whatever only carries or encodes
estimates (the output messages, the replay's writer process, a consumer decoding the
``adhesion_estimate`` topic) needs neither numpy nor the estimator.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class AdhesionEstimate:
    """What the estimator publishes for one axle at ``stamp`` [s] (sensor clock).

    adhesion_limit: predicted peak adhesion coefficient mu_max at the current speed [-];
    adhesion_limit_std: its standard deviation [-]; optimal_creepage: s at mu_max [-];
    creepage, adhesion: the measured s and mu [-]; vehicle_speed V [m/s];
    friction_law: the most probable law and law_probability its probability [-];
    status: "ok", "not_excited" (|s| has not yet reached half of s_opt: the limit is an
    extrapolation), "model_mismatch" (the data contradict the model: the innovations fail
    the NIS test or the rails transmitted more than the model's limit; sigma is widened) or
    "low_confidence" (sigma above 10 % of the limit);
    surface_change: this measurement ended a run of outliers that means a new surface (say
    water on the rail): the filters re-opened their covariance and learn the new curve;
    creepage_offset: the free-rolling creepage of the wheel on the declared radius [-], e/(1+e)
    for a rolling-radius error e = R_true/R - 1 learnt online (0 until learnt). ``creepage``,
    ``adhesion`` and ``optimal_creepage`` are on the declared radius (as measured, as a
    controller measures them); the limit is on the calibrated one (mu / (1 + e));
    effects: the effects the model carries (names of :mod:`wheel_rail_adhesion.physics.effects`,
    empty for the plain model); calibration_names, calibration_values: the further calibrated
    parameters in use (the effects' parameters and the non-zero channel stamping delays, by
    key name as in model.yaml), each value in its parameter's SI unit.
    """

    stamp: float
    axle: str
    vehicle_speed: float
    creepage: float
    adhesion: float
    adhesion_limit: float
    adhesion_limit_std: float
    optimal_creepage: float
    optimal_creepage_std: float
    friction_law: str
    law_probability: float
    status: str
    surface_change: bool = False
    creepage_offset: float = 0.0
    effects: tuple[str, ...] = ()
    calibration_names: tuple[str, ...] = ()
    calibration_values: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class AxleStatus:
    """No estimate for ``axle`` at ``stamp`` [s]: ``reason`` is 'stale', 'standstill' or
    'gap'; ``channels`` names the stale inputs."""

    stamp: float
    axle: str
    reason: str
    channels: tuple[str, ...] = ()


Output = AdhesionEstimate | AxleStatus
