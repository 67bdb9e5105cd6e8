"""From aligned samples to one adhesion measurement per publish period.

Over a sliding window (``derivative_window``, e.g. 40 ms) of aligned samples, a straight
line fitted to the wheel speed gives omega and domega/dt at the window's mean time; the
vehicle speed and brake torque are averaged. The creepage and the wheelset balance
(:mod:`wheel_rail_adhesion.physics.wheelset`) then give the measured pair (s, mu) with variances
propagated from the sensor noise — what the Kalman filter consumes.

Wheel-speed samples that would need an acceleration no wheelset can have,
|domega/dt| > (|T_b| + n*Q*R*mu_ceiling)/J, are rejected as spikes before the fit.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from wheel_rail_adhesion.contract import NoEstimateReason
from wheel_rail_adhesion.estimation.alignment import AlignedSample
from wheel_rail_adhesion.estimation.outputs import AxleStatus
from wheel_rail_adhesion.estimation.samples import WHEEL_SPEED
from wheel_rail_adhesion.physics.wheelset import Wheelset, creepage

ADHESION_CEILING = 1.0
"""Adhesion coefficient no wheel–rail contact exceeds [-]; bounds the plausible wheel
acceleration for spike rejection (dry clean steel peaks near 0.6)."""
SPIKE_NOISE_ALLOWANCE = 6.0
"""Wheel-speed noise sigmas added to the largest physical change before a step counts as
a spike [-]: an engineering margin; the step of two noisy readings has sigma*sqrt(2), so
pure Gaussian noise alone exceeds it at ~2e-5 of the steps."""
SPIKE_RUN_LIMIT = 5
"""Spikes in a row after which the new level is believed (a real step, not a spike)."""


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the sensor noise: omega [rad/s], V [m/s], T_b [N m]."""

    wheel_speed: float = 0.01
    vehicle_speed: float = 0.003
    brake_torque: float = 100.0


@dataclass(frozen=True, slots=True)
class AdhesionMeasurement:
    """Measured state of one axle at ``stamp`` [s]: vehicle speed V [m/s], creepage s [-]
    with variance, adhesion coefficient mu [-] from the balance with variance."""

    stamp: float
    axle: str
    vehicle_speed: float
    creepage: float
    creepage_var: float
    adhesion: float
    adhesion_var: float


MeasurementStatus = AxleStatus
"""Why no measurement was made this period: 'stale' (with the channels), 'standstill'
(V below the minimum speed), or 'gap' (too few samples in the window) — the estimator's
:class:`~wheel_rail_adhesion.estimation.outputs.AxleStatus`, passed on as it is."""


class MeasurementBuilder:
    """Turns one axle's aligned samples into measurements at ``publish_rate`` [Hz]."""

    def __init__(
        self,
        axle: str,
        wheelset: Wheelset,
        *,
        publish_rate: float = 50.0,
        derivative_window: float = 0.04,
        min_vehicle_speed: float = 1.0,
        noise: SensorNoise | None = None,
    ) -> None:
        if publish_rate <= 0.0 or derivative_window <= 0.0 or min_vehicle_speed <= 0.0:
            raise ValueError("publish_rate, derivative_window, min_vehicle_speed must be > 0")
        self.axle = axle
        self.wheelset = wheelset
        self.period = 1.0 / publish_rate
        self.window = derivative_window
        self.min_vehicle_speed = min_vehicle_speed
        self.noise = noise or SensorNoise()
        self.rejected_spikes = 0
        self.reset()

    def reset(self) -> None:
        """Forget the window (after a time jump)."""
        self._samples: deque[AlignedSample] = deque()
        self._next_tick = -math.inf
        self._last_accepted: AlignedSample | None = None
        self._spike_run = 0

    def add(self, sample: AlignedSample) -> AdhesionMeasurement | MeasurementStatus | None:
        """Take one aligned sample; at each publish tick return a measurement or a status."""
        if self._is_spike(sample):
            self.rejected_spikes += 1
            return None
        self._samples.append(sample)
        while self._samples[0].stamp < sample.stamp - self.window:
            self._samples.popleft()
        if sample.stamp < self._next_tick:
            return None
        self._next_tick = (math.floor(sample.stamp / self.period) + 1) * self.period
        return self._measure()

    def _is_spike(self, sample: AlignedSample) -> bool:
        last = self._last_accepted
        if last is not None and self._spike_run < SPIKE_RUN_LIMIT:
            dt = sample.stamp - last.stamp
            ws = self.wheelset
            torque = max(abs(sample.brake_torque), abs(last.brake_torque))
            if math.isfinite(torque):
                max_acc = (torque + ws.torque_per_adhesion * ADHESION_CEILING) / ws.wheel_inertia
                allowed = max_acc * dt + SPIKE_NOISE_ALLOWANCE * self.noise.wheel_speed
                if abs(sample.wheel_speed - last.wheel_speed) > allowed:
                    self._spike_run += 1
                    return True
        self._spike_run = 0
        self._last_accepted = sample
        return False

    def _measure(self) -> AdhesionMeasurement | MeasurementStatus:
        window = self._samples
        newest = window[-1]
        if any(s.stale for s in window):
            stale = tuple(sorted({c for s in window for c in s.stale}))
            return MeasurementStatus(newest.stamp, self.axle, NoEstimateReason.STALE, stale)
        if len(window) < 3 or newest.stamp - window[0].stamp < 0.5 * self.window:
            return MeasurementStatus(newest.stamp, self.axle, NoEstimateReason.GAP, (WHEEL_SPEED,))
        # least-squares line through omega(t), in one pass of plain sums (the window holds
        # ~8 samples; times relative to the newest keep the sums well conditioned)
        n = len(window)
        t_ref = newest.stamp
        st = sw = stt = stw = sv = sq = 0.0
        for s in window:
            dt = s.stamp - t_ref
            st += dt
            sw += s.wheel_speed
            stt += dt * dt
            stw += dt * s.wheel_speed
            sv += s.vehicle_speed
            sq += s.brake_torque
        speed = sv / n
        if not speed >= self.min_vehicle_speed:
            return MeasurementStatus(newest.stamp, self.axle, NoEstimateReason.STANDSTILL)
        sxx = stt - st * st / n
        sxy = stw - st * sw / n
        return self._pair(t_ref + st / n, speed, sw / n, sxy / sxx, sq / n, n, sxx)

    def _pair(
        self,
        stamp: float,
        speed: float,
        omega: float,
        acceleration: float,
        torque: float,
        n: int,
        sxx: float,
    ) -> AdhesionMeasurement:
        """(s, mu) and their variances from the window statistics."""
        ws, noise = self.wheelset, self.noise
        radius = ws.wheel_radius
        s = creepage(speed, omega, radius)
        # vehicle speed comes at about half the wheel-speed rate: n/2 independent readings
        var_v = noise.vehicle_speed**2 / max(n / 2.0, 1.0)
        var_omega = noise.wheel_speed**2 / n
        var_s = (radius / speed) ** 2 * var_omega + (omega * radius / speed**2) ** 2 * var_v
        mu = ws.adhesion(torque, acceleration)
        var_acc = noise.wheel_speed**2 / sxx
        var_mu = (noise.brake_torque**2 / n + ws.wheel_inertia**2 * var_acc) / (
            ws.torque_per_adhesion**2
        )
        return AdhesionMeasurement(stamp, self.axle, speed, s, var_s, mu, var_mu)
