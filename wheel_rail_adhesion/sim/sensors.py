"""Sensor models of the simulated rig: sampling, noise, quantisation, stamps, drops, latency.

Each channel of the recording contract (docs/bag-format.md) is sampled on its own clock at its
own rate; a sample's ``header.stamp`` is the time it was taken (plus a stamping delay when
the ``sensor_delay`` effect names the channel), and the bag's receive time is later. The
defaults reproduce what the bundled recordings ``bags/rig_*`` show (measured against their
truth.csv):

| channel | rate | noise (1 sigma) | quantum |
|---|---|---|---|
| wheel speed | 200 Hz | 0.010 rad/s | 0.0015 rad/s (encoder counts) |
| vehicle speed | 100 Hz | 0.003 m/s | none |
| brake torque | 200 Hz | 80 N m | none |

and for all channels: sample times on the nominal grid k/rate with a Gaussian jitter of
0.2 ms, truncated at +-0.75 ms; about 0.4 % of the messages missing, independently; the
receive time later than the stamp by 0.8 ms plus a gamma-distributed latency (shape 2,
scale 0.24 ms: median ~1.2 ms, 95 % below ~2 ms). Noise is white and Gaussian (the
recordings show no correlation between successive errors).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SensorSpec:
    """One channel: ``rate`` [Hz], ``noise_std`` and ``quantum`` in the channel's unit,
    stamp jitter [s], drop probability [-] and the receive latency model [s]."""

    rate: float
    noise_std: float
    quantum: float = 0.0
    stamp_jitter_std: float = 2.0e-4
    stamp_jitter_limit: float = 7.5e-4
    drop_probability: float = 0.004
    latency_min: float = 8.0e-4
    latency_shape: float = 2.0
    latency_scale: float = 2.4e-4

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rate) and self.rate > 0.0):
            raise ValueError(f"sensor rate must be positive [Hz], got {self.rate!r}")
        if self.noise_std < 0.0 or self.quantum < 0.0:
            raise ValueError("sensor noise_std and quantum must be >= 0")
        if not 0.0 <= self.stamp_jitter_limit < 0.5 / self.rate:
            raise ValueError("sensor stamp_jitter_limit must lie in [0, half a period)")
        if not 0.0 <= self.drop_probability < 1.0:
            raise ValueError("sensor drop_probability must lie in [0, 1)")
        if self.latency_min < 0.0 or self.latency_shape <= 0.0 or self.latency_scale < 0.0:
            raise ValueError("sensor latency: need latency_min >= 0, shape > 0, scale >= 0")

    def sample_times(self, duration: float, rng: np.random.Generator) -> Array:
        """Times [s] the samples are taken within [0, ``duration``], dropped ones removed.

        Nominal grid k/rate, plus a truncated Gaussian jitter (redrawn beyond the limit),
        clipped to the test (the first sample may fall exactly on t = 0).
        """
        nominal = np.arange(0.0, duration + 1e-12, 1.0 / self.rate)
        jitter = self._truncated_normal(nominal.size, rng)
        times = np.clip(nominal + jitter, 0.0, duration)
        keep = rng.random(nominal.size) >= self.drop_probability
        return times[keep]

    def measure(self, true_values: Array, rng: np.random.Generator) -> Array:
        """Readings of ``true_values``: white Gaussian noise, then quantised to ``quantum``."""
        values = np.asarray(true_values, dtype=float)
        noisy = values + self.noise_std * rng.standard_normal(values.shape)
        if self.quantum > 0.0:
            noisy = np.round(noisy / self.quantum) * self.quantum
        return noisy

    def receive_latency(self, count: int, rng: np.random.Generator) -> Array:
        """Receive time minus stamp [s] of ``count`` messages (always > 0)."""
        return self.latency_min + rng.gamma(self.latency_shape, self.latency_scale, count)

    def _truncated_normal(self, count: int, rng: np.random.Generator) -> Array:
        if self.stamp_jitter_std == 0.0 or self.stamp_jitter_limit == 0.0:
            return np.zeros(count)
        out = self.stamp_jitter_std * rng.standard_normal(count)
        bad = np.abs(out) > self.stamp_jitter_limit
        while np.any(bad):
            out[bad] = self.stamp_jitter_std * rng.standard_normal(int(bad.sum()))
            bad = np.abs(out) > self.stamp_jitter_limit
        return out


def _wheel_speed() -> SensorSpec:
    return SensorSpec(rate=200.0, noise_std=0.010, quantum=0.0015)


def _vehicle_speed() -> SensorSpec:
    return SensorSpec(rate=100.0, noise_std=0.003)


def _brake_torque() -> SensorSpec:
    return SensorSpec(rate=200.0, noise_std=80.0)


@dataclass(frozen=True)
class SensorSuite:
    """The three channels of the contract: wheel speed [rad/s], vehicle speed [m/s],
    brake torque [N m]."""

    wheel_speed: SensorSpec = field(default_factory=_wheel_speed)
    vehicle_speed: SensorSpec = field(default_factory=_vehicle_speed)
    brake_torque: SensorSpec = field(default_factory=_brake_torque)

    def spec(self, channel: str) -> SensorSpec:
        """The spec of ``channel``, a name of :data:`.samples.CHANNELS`."""
        by_channel = {
            WHEEL_SPEED: self.wheel_speed,
            VEHICLE_SPEED: self.vehicle_speed,
            BRAKE_TORQUE: self.brake_torque,
        }
        try:
            return by_channel[channel]
        except KeyError:
            raise ValueError(f"unknown channel {channel!r}; known: {sorted(by_channel)}") from None

    def noiseless(self) -> SensorSuite:
        """The same sampling with no noise and no quantisation (for checks)."""
        return SensorSuite(
            *(
                replace(spec, noise_std=0.0, quantum=0.0)
                for spec in (self.wheel_speed, self.vehicle_speed, self.brake_torque)
            )
        )
