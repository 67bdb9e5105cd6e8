"""Per-channel stamping delays from the recording alone, by a vectorised re-measurement.

A late channel makes the measured pairs (s, mu) trace different curves on the way up and
down in creepage: mu = (T_b + J domega/dt)/(n Q R) mixes a torque and a wheel
acceleration of different instants, s = 1 - omega R/V a wheel and a vehicle speed of
different instants. The delay search therefore re-measures the recording for each pair of
delays and scores how far the pairs are from one function of s (the roughness of mu
sorted by s: squared steps between neighbours, which grows with every branch a lag opens
and is otherwise the noise floor).

Re-measuring through the estimator's path (aligner, windowed line fit) for each of the
thousands of delay pairs is far too slow, so the search uses the same window statistics
on a uniform grid: the line fit of omega over ``derivative_window`` (its value and
slope), window means of V and T_b, each channel read at t + d_c. The chosen delays are then
measured once more through the estimator's own path by the analyser.

Only the lags between channels are identifiable: one shift common to all three moves every
pair in time and leaves the set of pairs as it was. The vehicle speed's delay is pinned
at 0; the wheel-speed and brake-torque delays are relative to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
)
from wheel_rail_adhesion.physics.wheelset import Wheelset, creepage

Array = NDArray[np.float64]

DELAY_RANGE = 0.15
"""Half-width of the delay search [s] (each of wheel speed and brake torque)."""
COARSE_STEP = 0.005
"""Step of the coarse delay grid [s]."""
FINE_STEP = 0.001
"""Step of the refinement around the coarse optimum [s] (the estimate is within half of
it of the grid's best)."""
GRID_STEP = 0.001
"""Resampling step of the channels [s] (below the sensors' 5 ms period)."""


@dataclass(frozen=True)
class DelaySearch:
    """The best delays [s] (vehicle speed pinned at 0), the roughness there and at zero."""

    wheel_speed_delay: float
    brake_torque_delay: float
    roughness: float
    roughness_at_zero: float

    @property
    def delays(self) -> dict[str, float]:
        """The delays as params-file keys."""
        return {
            "wheel_speed_delay": self.wheel_speed_delay,
            "vehicle_speed_delay": 0.0,
            "brake_torque_delay": self.brake_torque_delay,
        }


class Remeasurement:
    """Window statistics of the three channels on a uniform grid, read at shifted times."""

    def __init__(
        self,
        samples: Sequence[Sample],
        rig: RigParameters,
        axle: str,
        *,
        derivative_window: float,
    ) -> None:
        def channel(name: str, of_axle: bool) -> tuple[Array, Array]:
            rows = [
                (s.stamp, s.value)
                for s in samples
                if s.channel == name and (not of_axle or s.axle == axle) and np.isfinite(s.value)
            ]
            if len(rows) < 4:
                raise ValueError(f"delay search: too few {name} samples")
            a = np.array(sorted(rows))
            return a[:, 0], a[:, 1]

        wt, wv = channel(WHEEL_SPEED, True)
        vt, vv = channel(VEHICLE_SPEED, False)
        bt, bv = channel(BRAKE_TORQUE, True)
        self.t0 = max(wt[0], vt[0], bt[0])
        t1 = min(wt[-1], vt[-1], bt[-1])
        self.grid = np.arange(self.t0, t1, GRID_STEP)
        n_win = max(round(derivative_window / GRID_STEP), 3)
        kernel = np.ones(n_win) / n_win
        omega = np.interp(self.grid, wt, wv)
        tau = (np.arange(n_win) - (n_win - 1) / 2.0) * GRID_STEP
        slope_kernel = tau[::-1] / float(tau @ tau)  # least-squares slope of a centred window
        self.omega = np.convolve(omega, kernel, "same")
        self.acceleration = np.convolve(omega, slope_kernel, "same")
        self.speed = np.convolve(np.interp(self.grid, vt, vv), kernel, "same")
        self.torque = np.convolve(np.interp(self.grid, bt, bv), kernel, "same")
        self.wheelset = Wheelset(
            rig.wheel_radius, rig.wheel_inertia, rig.normal_load, rig.contacts_per_axle
        )

    def pairs(self, t: Array, wheel_delay: float, torque_delay: float) -> tuple[Array, Array]:
        """(s, mu) at times ``t`` [s] with the wheel speed read at t + d_w and the brake
        torque at t + d_T (a channel stamped d late shows at stamp t the value of t - d)."""
        g = self.grid
        omega = np.interp(t + wheel_delay, g, self.omega)
        acc = np.interp(t + wheel_delay, g, self.acceleration)
        speed = np.interp(t, g, self.speed)
        torque = np.interp(t + torque_delay, g, self.torque)
        s = np.asarray(creepage(speed, omega, self.wheelset.wheel_radius), dtype=float)
        return s, np.asarray(self.wheelset.adhesion(torque, acc), dtype=float)


def roughness(s: Array, mu: Array) -> Array:
    """Mean squared step of mu between neighbours in s [-^2] (over the last axis of
    ``mu``, rows of torque delays): small when the pairs lie on one curve, larger with
    every branch a lag opens."""
    step = np.diff(mu[..., np.argsort(s)], axis=-1)
    return np.asarray(np.mean(step * step, axis=-1))


@dataclass(frozen=True)
class EffectCorrection:
    """What the model's effects do at measurement times ``t`` [s]: the creepage shift [-]
    to add and the friction scale [-] to divide the adhesion by, so that the pairs of a
    stationary curve with those effects lie on one curve again."""

    t: Array
    shift: Array
    scale: Array

    def at(self, t: Array) -> tuple[Array, Array]:
        """(shift, scale) interpolated at times ``t`` [s]."""
        return np.interp(t, self.t, self.shift), np.interp(t, self.t, self.scale)


def _scores(
    remeasure: Remeasurement,
    t: Array,
    wheel: Array,
    torque: Array,
    correction: EffectCorrection | None = None,
) -> Array:
    """Roughness for every (wheel delay, torque delay) of the two grids [s]: the wheel
    delay sets the order in s, all torque delays are scored at once against it."""
    g, ws = remeasure.grid, remeasure.wheelset
    torques = np.interp(t[None, :] + torque[:, None], g, remeasure.torque)
    speed = np.interp(t, g, remeasure.speed)
    taken_off = correction.at(t) if correction is not None else None  # the same at every delay
    out = np.empty((wheel.size, torque.size))
    for i, dw in enumerate(wheel):
        omega = np.interp(t + dw, g, remeasure.omega)
        inertial = ws.wheel_inertia * np.interp(t + dw, g, remeasure.acceleration)
        s = np.asarray(creepage(speed, omega, ws.wheel_radius), dtype=float)
        mu = (torques + inertial) / ws.torque_per_adhesion
        if taken_off is not None:
            shift, scale = taken_off
            s, mu = s + shift, mu / scale
        out[i] = roughness(s, mu)
    return out


def search_delays(
    remeasure: Remeasurement,
    t: Array,
    *,
    min_creepage: float,
    limit: float = DELAY_RANGE,
    correction: EffectCorrection | None = None,
) -> DelaySearch:
    """Grid search over (d_w, d_T) in [-limit, limit]^2 at COARSE_STEP, refined at
    FINE_STEP within one coarse step of the best, at measurement times ``t`` [s].

    ``correction``: the effects already in the model, taken off the pairs before they are
    scored. An effect that moves the curve with time (the layer cleaned on the way up in
    creepage and back on the way down) opens branches as a lag does; left in the pairs,
    a delay would be fitted to it."""
    s0, _ = remeasure.pairs(t, 0.0, 0.0)
    t = t[np.abs(s0) >= min_creepage]  # the pairs the analyser fits
    coarse = np.round(np.arange(-limit, limit + 1e-9, COARSE_STEP), 4)
    scores = _scores(remeasure, t, coarse, coarse, correction)
    i, j = np.unravel_index(int(np.argmin(scores)), scores.shape)
    fine = np.round(np.arange(-COARSE_STEP, COARSE_STEP + 1e-9, FINE_STEP), 4)
    wheel, torque = coarse[i] + fine, coarse[j] + fine
    scores = _scores(remeasure, t, wheel, torque, correction)
    k, m = np.unravel_index(int(np.argmin(scores)), scores.shape)
    zero = float(_scores(remeasure, t, np.zeros(1), np.zeros(1), correction)[0, 0])
    return DelaySearch(float(wheel[k]) + 0.0, float(torque[m]) + 0.0, float(scores[k, m]), zero)
