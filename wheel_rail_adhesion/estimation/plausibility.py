"""The plausibility gate: each input sample checked against what a wheelset can do, before
the aligner sees it.

One bad message must not move the estimate: a speed of 1e4 m/s for 50 ms, a torque of
1e300 N m, a wheel speed stamped 1000 s ahead of every other channel. The gate refuses such
a sample and names why (:data:`GATE_REASONS`); the estimator counts the reasons and
``/diagnostics`` shows them. Three kinds of bound, per channel:

- range: |V| within ``max_vehicle_speed`` (no reverse beyond :data:`REVERSE_TOLERANCE`: the
  contract is forward positive, docs/bag-format.md), omega within the wheel speed of that vehicle
  speed with :data:`WHEEL_OVERSPEED`, T_b within [``min_brake_torque``,
  ``max_brake_torque``] (the actuator's range);
- rate: against the channel's last accepted sample, |dV/dt| within
  ``max_vehicle_acceleration`` and |dT_b/dt| within ``max_brake_torque_rate`` (an
  actuator slews, it does not jump from braking to traction between two readings), plus
  :data:`NOISE_ALLOWANCE` sensor-noise sigmas. A run of refused samples consistent
  with one another for :data:`RATE_CONFIRMATION` seconds is a real new level (e.g. a
  sensor reconnected), not a glitch: the gate moves to it. The wheel's acceleration bound,
  |domega/dt| <= (|T_b| + n*Q*R*mu_ceiling)/J from the balance J*domega/dt = n*mu*Q*R - T_b
  (docs/bag-format.md), needs the torque of the same instant: the measurement builder applies
  it to the aligned samples (its spike rejection);
- stamp: no more than ``max_stamp_lead`` ahead of the data clock (the newest stamp that
  passed this check). A forward jump of the clock is believed only when :data:`JUMP_CONFIRMATION`
  distinct samples in a row, stamps running forward, from more than one channel, agree
  on it — never on one message (robot_localization resets on a jump in the same spirit;
  the aligner applies the same rule to backward jumps).

Bounds are configuration keys (:mod:`wheel_rail_adhesion.config.keys`) with defaults wide
enough for any rig of the bag contract; the rig sheet supplies radius, inertia, load and
contact count. Clean recordings pass untouched (the golden test pins that).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheel_rail_adhesion.contract import RejectionReason
from wheel_rail_adhesion.estimation.alignment import JUMP_CONFIRMATION
from wheel_rail_adhesion.estimation.measurement import SensorNoise
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED, Sample
from wheel_rail_adhesion.physics.wheelset import Wheelset

OUT_OF_RANGE = RejectionReason.OUT_OF_RANGE
"""A value outside the channel's physical range."""
REVERSE_MOTION = RejectionReason.REVERSE_MOTION
"""A vehicle or wheel speed below -REVERSE_TOLERANCE: backwards, which the contract excludes
(forward positive); invalid input, not a standstill."""
IMPLAUSIBLE_RATE = RejectionReason.IMPLAUSIBLE_RATE
"""A change from the last accepted sample faster than the channel can change."""
FUTURE_STAMP = RejectionReason.FUTURE_STAMP
"""A stamp more than max_stamp_lead ahead of the data clock, not (yet) confirmed as a jump."""
GATE_REASONS: tuple[str, ...] = (OUT_OF_RANGE, REVERSE_MOTION, IMPLAUSIBLE_RATE, FUTURE_STAMP)
"""Why the gate refuses a sample (estimator counter names)."""

ALIGNER_REASONS: tuple[str, ...] = (
    RejectionReason.NON_FINITE,
    RejectionReason.UNKNOWN_AXLE,
    RejectionReason.UNKNOWN_CHANNEL,
    RejectionReason.OUT_OF_ORDER,
    RejectionReason.DUPLICATE_STAMP,
    RejectionReason.STALE_STAMP,
)
"""Why the aligner refuses a sample (:class:`~wheel_rail_adhesion.estimation.alignment.
InputAligner`)."""
REJECTION_REASONS: tuple[str, ...] = (*ALIGNER_REASONS, *GATE_REASONS, RejectionReason.SPIKE)
"""Every reason the estimator refuses an input sample for, each an estimator counter:
the aligner's, the gate's and the measurement builder's wheel-speed spikes."""

REVERSE_TOLERANCE = 0.5
"""Speed [m/s] a standing rig's sensors may read below zero (noise, offset) before the
reading counts as reverse motion."""
WHEEL_OVERSPEED = 1.5
"""omega*R may exceed the vehicle-speed limit by this factor [-] (a slipping wheel in
traction reaches creepage -0.5 at most before any slip control cuts in)."""
NOISE_ALLOWANCE = 6.0
"""Sensor-noise sigmas [-] allowed on top of the physical change between two readings (the
difference of two readings has sigma*sqrt(2); Gaussian noise exceeds 6*sigma at ~2e-9)."""
RATE_CONFIRMATION = 1.0
"""Seconds [s] over which refused, mutually consistent samples must run before the gate
takes them as the channel's new level; longer than any glitch the gate should ride out."""


@dataclass(frozen=True)
class PlausibilityLimits:
    """The configurable bounds (keys of the same names).

    max_vehicle_speed [m/s]: fastest the rig runs; max_vehicle_acceleration [m/s^2]: the
    largest |dV/dt| (deceleration or acceleration) of the vehicle / roller; min_brake_torque,
    max_brake_torque [N m]: the actuator's range (negative: traction);
    max_brake_torque_rate [N m/s]: its fastest slew; max_stamp_lead [s]: how far a stamp
    may lead the data clock.
    """

    max_vehicle_speed: float = 120.0
    max_vehicle_acceleration: float = 10.0
    min_brake_torque: float = -1.0e5
    max_brake_torque: float = 1.0e5
    max_brake_torque_rate: float = 1.0e6
    max_stamp_lead: float = 1.0

    def __post_init__(self) -> None:
        if not (
            self.max_vehicle_speed > 0.0
            and self.max_vehicle_acceleration > 0.0
            and self.max_stamp_lead > 0.0
            and self.max_brake_torque_rate > 0.0
            and self.min_brake_torque < self.max_brake_torque
        ):
            raise ValueError(
                "need max_vehicle_speed, max_vehicle_acceleration, max_brake_torque_rate, "
                "max_stamp_lead > 0 and "
                "min_brake_torque < max_brake_torque"
            )


class _Track:
    """The last accepted sample of a channel, and the run of refused samples that may be
    the channel's new level."""

    __slots__ = ("run_stamp", "run_start", "run_value", "stamp", "value")

    def __init__(self) -> None:
        self.stamp = math.nan
        self.value = math.nan
        self.run_start = math.nan
        self.run_stamp = math.nan
        self.run_value = math.nan


class PlausibilityGate:
    """Refuses implausible samples (see module doc); one per estimator.

    ``wheelset``: the rig's (its radius turns speeds into wheel speeds); ``noise``: the
    sensor-noise sigmas that widen the rate bound.
    """

    def __init__(
        self,
        wheelset: Wheelset,
        limits: PlausibilityLimits | None = None,
        noise: SensorNoise | None = None,
    ) -> None:
        self.limits = limits = limits or PlausibilityLimits()
        radius = wheelset.wheel_radius
        self.max_wheel_speed = WHEEL_OVERSPEED * limits.max_vehicle_speed / radius
        self.min_wheel_speed = -REVERSE_TOLERANCE / radius
        self.retune(noise or SensorNoise())
        self.reset()

    def retune(self, noise: SensorNoise) -> None:
        """Take new sensor-noise sigmas (the runtime tuning keys) for the rate bounds."""
        limits = self.limits
        self._rates = {  # channel: (largest rate, noise allowance)
            VEHICLE_SPEED: (limits.max_vehicle_acceleration, NOISE_ALLOWANCE * noise.vehicle_speed),
            BRAKE_TORQUE: (limits.max_brake_torque_rate, NOISE_ALLOWANCE * noise.brake_torque),
        }

    def reset(self) -> None:
        """Forget the tracks and the clock (the time base restarted)."""
        self.clock = -math.inf
        self._tracks: dict[tuple[str, str | None], _Track] = {}
        self._ahead: list[tuple[str, str | None, float]] = []

    def check(self, sample: Sample) -> str | None:
        """Why ``sample`` is implausible (a :data:`GATE_REASONS` name), or None to pass it
        on. Non-finite values and unknown channels are the aligner's to refuse."""
        stamp, value = sample.stamp, sample.value
        if not (math.isfinite(stamp) and math.isfinite(value)):
            return None
        reason = self._range(sample.channel, value)
        if reason is not None:
            return reason
        ahead = self.clock > -math.inf and stamp > self.clock + self.limits.max_stamp_lead
        if ahead and not self._confirms_jump(sample):
            return FUTURE_STAMP
        self._ahead = []
        if stamp > self.clock:  # a stamp in time, whatever its value's rate
            self.clock = stamp
        if sample.channel in self._rates and not self._rate_plausible(sample):
            return IMPLAUSIBLE_RATE
        return None

    def _range(self, channel: str, value: float) -> str | None:
        limits = self.limits
        if channel == VEHICLE_SPEED:
            if value < -REVERSE_TOLERANCE:
                return REVERSE_MOTION
            return OUT_OF_RANGE if value > limits.max_vehicle_speed else None
        if channel == WHEEL_SPEED:
            if value < self.min_wheel_speed:
                return REVERSE_MOTION
            return OUT_OF_RANGE if value > self.max_wheel_speed else None
        if channel == BRAKE_TORQUE:
            inside = limits.min_brake_torque <= value <= limits.max_brake_torque
            return None if inside else OUT_OF_RANGE
        return None

    def _confirms_jump(self, sample: Sample) -> bool:
        """Whether ``sample``, far ahead of the clock, is the JUMP_CONFIRMATION-th in a row
        of distinct samples, stamps running forward and within max_stamp_lead of one
        another, from more than one channel: a clock that really jumped forward."""
        key = (sample.channel, sample.axle, sample.stamp)
        run = self._ahead
        lead = self.limits.max_stamp_lead
        if run and key != run[-1] and run[-1][2] <= sample.stamp <= run[-1][2] + lead:
            run.append(key)
            del run[: -2 * JUMP_CONFIRMATION]  # only the latest few matter
        else:
            self._ahead = run = [key]
        return len(run) >= JUMP_CONFIRMATION and len({k[0] for k in run}) > 1

    def _rate_plausible(self, sample: Sample) -> bool:
        """Whether ``sample`` is within its channel's rate bound (the track moves to it):

        - while the channel is accepted, against its last sample;
        - during a glitch (the last sample refused): a step back to what the last accepted
          sample allows, away from the glitch's level, ends it; a glitch level held
          consistently for RATE_CONFIRMATION seconds is believed as a new level.
        """
        track = self._tracks.get((sample.channel, sample.axle))
        if track is None:
            track = self._tracks[sample.channel, sample.axle] = _Track()
        stamp, value = sample.stamp, sample.value
        rate = self._rates[sample.channel]
        glitch = math.isfinite(track.run_start)
        if not math.isfinite(track.stamp) or (
            self._within(rate, track, stamp, value)
            and not (glitch and self._within(rate, track, stamp, value, run=True))
        ):
            track.stamp, track.value = stamp, value
            track.run_start = math.nan
            return True
        if not (glitch and self._within(rate, track, stamp, value, run=True)):
            track.run_start = stamp  # a glitch starts (or jumps again)
        track.run_stamp, track.run_value = stamp, value
        if stamp - track.run_start >= RATE_CONFIRMATION:  # a real new level
            track.stamp, track.value = stamp, value
            track.run_start = math.nan
            return True
        return False

    @staticmethod
    def _within(
        rate: tuple[float, float], track: _Track, stamp: float, value: float, *, run: bool = False
    ) -> bool:
        """Whether the step from the track's last accepted (or last refused, ``run``)
        sample to (stamp, value) is within ``rate`` (largest rate, noise allowance)."""
        t0, v0 = (track.run_stamp, track.run_value) if run else (track.stamp, track.value)
        return abs(value - v0) <= rate[0] * abs(stamp - t0) + rate[1]
