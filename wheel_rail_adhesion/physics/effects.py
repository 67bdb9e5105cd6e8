"""Effects the falling-friction models lack, as small physical models.

Each effect has a few named, bounded parameters (:class:`~wheel_rail_adhesion.physics.parameters.
Parameter`), maybe a state, and a driver signal taken from the measurements. It changes
the creep-curve prediction in one of two ways:

* a creepage shift Δs: the creepage the contact sees is s_meas + Δs;
* a friction scale m: the local friction f(w) of the law is multiplied by m.

The analyser (:mod:`wheel_rail_adhesion.analysis.fit`) runs an effect over a whole recording
(``series``); the online estimator steps the same effect measurement by measurement
(``step``). Both use the same equations, so a params file written by ``analyze`` makes the
online filter run with exactly the effect that was fitted.

A sensor delay is not a change of the prediction but of the measurement itself: each
channel's stamps are shifted before alignment (``wheel_speed_delay``,
``vehicle_speed_delay``, ``brake_torque_delay``), see the analyser.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.parameters import Parameter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Drivers:
    """Driver signals of the effects at measurement times t [s]: vehicle speed V [m/s],
    measured creepage s [-] and adhesion mu [-], normal load Q per contact [N]."""

    t: Array
    vehicle_speed: Array
    creepage: Array
    adhesion: Array
    normal_load: float

    @property
    def frictional_power(self) -> Array:
        """:func:`frictional_power` of the series [W]."""
        return frictional_power(self.adhesion, self.normal_load, self.creepage, self.vehicle_speed)


def frictional_power(
    adhesion: ArrayLike, normal_load: float, creepage: ArrayLike, vehicle_speed: ArrayLike
) -> Array:
    """P = |mu| Q |s| V [W]: power dissipated in one contact (the thermal and cleaning
    driver; Ertz & Knothe 2002, Voltr & Lata 2015), for arrays or floats (the online
    estimator's one measurement at a time)."""
    return np.abs(adhesion) * normal_load * np.abs(np.multiply(creepage, vehicle_speed))


class Effect:
    """Base: ``series`` gives (Δs, m) over a recording for parameter values ``p``."""

    name: ClassVar[str] = ""
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    """The parameters the analyser fits."""
    fixed: ClassVar[tuple[Parameter, ...]] = ()
    """Parameters the analyser sets from the recording instead of fitting them, which the
    online step needs as well (they are params-file keys like the fitted ones)."""
    changes_prediction: ClassVar[bool] = True
    """False for an effect on the measurement itself (applied before alignment), which
    leaves the creep-curve prediction alone."""
    driver: ClassVar[str] = ""
    """What drives the effect, for the residual plots."""

    @property
    def keys(self) -> tuple[str, ...]:
        """Params-file keys of the effect: fitted, then fixed parameters."""
        return tuple(p.name for p in (*self.parameters, *self.fixed))

    def series(self, p: Mapping[str, float], d: Drivers) -> tuple[Array, Array]:
        """Creepage shift Δs [-] and friction scale m [-] at each time of ``d``."""
        n = len(d.t)
        return np.zeros(n), np.ones(n)

    def driver_signal(self, d: Drivers) -> Array:
        """The driver signal at each time (x axis of the residual plot)."""
        return d.t

    def fixed_values(self, d: Drivers) -> dict[str, float]:
        """The values of :attr:`fixed` the analyser takes from recording ``d``."""
        return {}

    def starts(self, d: Drivers) -> list[dict[str, float]]:
        """Starting points for the fit, scaled to the recording's drivers: effects with a
        time constant have several local optima in it."""
        return [{p.name: p.default for p in self.parameters}]

    def initial_state(self, p: Mapping[str, float]) -> float:
        return 0.0

    def step(
        self, p: Mapping[str, float], state: float, dt: float, *, power: float, speed: float
    ) -> tuple[float, float, float]:
        """Online: (new state, Δs, m) after ``dt`` [s] with frictional power [W], V [m/s]."""
        return state, 0.0, 1.0


class CreepageOffset(Effect):
    """A rolling-radius or speed-sensor scale error: creepage computed with the declared
    radius is biased, s_true = s_meas + Δs with Δs ≈ -ΔR/R (EN 15595 treats wheel-diameter
    differences explicitly)."""

    name = "creepage_offset"
    driver = "creepage [-]"
    parameters = (Parameter("creepage_offset", "-", 0.0, -0.03, 0.03, "s_true - s_meas"),)

    def series(self, p: Mapping[str, float], d: Drivers) -> tuple[Array, Array]:
        n = len(d.t)
        return np.full(n, p["creepage_offset"]), np.ones(n)

    def driver_signal(self, d: Drivers) -> Array:
        return d.creepage

    def step(
        self, p: Mapping[str, float], state: float, dt: float, *, power: float, speed: float
    ) -> tuple[float, float, float]:
        return state, p["creepage_offset"], 1.0


class SpeedDependence(Effect):
    """Friction that changes with vehicle speed (wet adhesion falls with speed as the water
    film thickens, the trend Zhang's speed-dependent law describes): m = exp(-c (V - V_ref)),
    this module's own one-parameter form, not Zhang's."""

    name = "speed_dependence"
    driver = "vehicle speed [m/s]"
    parameters = (Parameter("friction_speed_coefficient", "s/m", 0.0, -0.2, 0.2, "c: dln(f)/dV"),)
    reference_speed_key = "friction_reference_speed"
    fixed = (
        Parameter(
            reference_speed_key,
            "m/s",
            30.0,
            0.0,
            200.0,
            "speed V_ref where the friction scale is 1",
        ),
    )

    def series(self, p: Mapping[str, float], d: Drivers) -> tuple[Array, Array]:
        v_ref = p[self.reference_speed_key]
        scale = np.exp(-p["friction_speed_coefficient"] * (d.vehicle_speed - v_ref))
        return np.zeros(len(d.t)), scale

    def fixed_values(self, d: Drivers) -> dict[str, float]:
        """V_ref = the recording's mean speed [m/s], so that c alone is fitted."""
        return {self.reference_speed_key: float(np.mean(d.vehicle_speed))}

    def driver_signal(self, d: Drivers) -> Array:
        return d.vehicle_speed

    def step(
        self, p: Mapping[str, float], state: float, dt: float, *, power: float, speed: float
    ) -> tuple[float, float, float]:
        v_ref = p[self.reference_speed_key]
        return state, 0.0, math.exp(-p["friction_speed_coefficient"] * (speed - v_ref))


THERMAL_FLOOR = 0.05
"""Lowest friction scale the thermal effect may reach [-]: keeps a fit from driving the
friction to zero (hot steel keeps some friction; CONTACT's hot value is a fraction of the
cold one, not zero)."""


class Thermal(Effect):
    """Frictional heating lowers friction (Ertz & Knothe 2002; CONTACT's temperature-
    dependent friction). Lumped: the contact temperature rise follows the frictional power
    P with time constant tau, dθ/dt = (P - θ)/tau (θ in watts of steady power: the
    temperature rise is proportional to it), and above an onset the friction falls linearly
    with it, m = max(1 - beta max(θ - θ_0, 0), THERMAL_FLOOR) — CONTACT's temperature-dependent
    friction interpolates linearly between a cold and a hot value above a temperature."""

    name = "thermal"
    driver = "frictional power [W]"
    parameters = (
        Parameter("thermal_sensitivity", "1/W", 1e-6, 0.0, 5e-5, "beta: friction loss per W"),
        Parameter("thermal_time_constant", "s", 1.0, 0.02, 60.0, "tau of contact heating"),
        Parameter("thermal_onset_power", "W", 1e4, 0.0, 1e6, "theta_0: onset of the loss"),
    )

    def series(self, p: Mapping[str, float], d: Drivers) -> tuple[Array, Array]:
        theta = _first_order(d.t, d.frictional_power, p["thermal_time_constant"])
        return np.zeros(len(d.t)), self._scale(p, theta)

    def driver_signal(self, d: Drivers) -> Array:
        return d.frictional_power

    def starts(self, d: Drivers) -> list[dict[str, float]]:
        peak = max(float(np.max(d.frictional_power)), 1.0)
        return [
            {
                "thermal_sensitivity": 0.2 / max(peak * (1.0 - onset), 1.0),
                "thermal_time_constant": tau,
                "thermal_onset_power": onset * peak,
            }
            for tau in (0.3, 3.0)
            for onset in (0.0, 0.3)
        ]

    def step(
        self, p: Mapping[str, float], state: float, dt: float, *, power: float, speed: float
    ) -> tuple[float, float, float]:
        a = math.exp(-dt / p["thermal_time_constant"])
        theta = a * state + (1.0 - a) * power
        return theta, 0.0, float(self._scale(p, np.asarray(theta)))

    @staticmethod
    def _scale(p: Mapping[str, float], theta: Array) -> Array:
        excess = np.maximum(theta - p["thermal_onset_power"], 0.0)
        return np.maximum(1.0 - p["thermal_sensitivity"] * excess, THERMAL_FLOOR)


class Cleaning(Effect):
    """Sliding cleans the contact: a contaminant layer h in [0, 1] (1 = as contaminated
    as at the start) is removed by the dissipated energy and restored by re-contamination,
    dh/dt = -h P/E_c + (1 - h)/tau_r, and friction moves from the contaminated towards the
    clean characteristic, m = 1 + gamma (1 - h) (Voltr & Lata 2015: transitions between a
    contaminated and a cleaned characteristic; Allotta et al. 2014: degraded adhesion with
    energy-driven recovery). This is the adhesion recovery after the valley."""

    name = "cleaning"
    driver = "dissipated energy [J]"
    parameters = (
        Parameter("cleaning_gain", "-", 0.3, 0.0, 3.0, "gamma = f_clean/f_contaminated - 1"),
        Parameter("cleaning_energy", "J", 1e5, 1e2, 1e8, "E_c: energy that removes 1/e"),
        Parameter("recontamination_time", "s", 10.0, 0.05, 1e4, "tau_r of re-contamination"),
    )

    def series(self, p: Mapping[str, float], d: Drivers) -> tuple[Array, Array]:
        h = _layer(
            np.ascontiguousarray(d.t, dtype=np.float64),
            np.ascontiguousarray(d.frictional_power, dtype=np.float64),
            float(p["cleaning_energy"]),
            float(p["recontamination_time"]),
        )
        return np.zeros(len(d.t)), 1.0 + p["cleaning_gain"] * (1.0 - h)

    def driver_signal(self, d: Drivers) -> Array:
        dts = np.diff(d.t, prepend=d.t[0])
        return np.cumsum(d.frictional_power * dts)

    def starts(self, d: Drivers) -> list[dict[str, float]]:
        total = max(float(self.driver_signal(d)[-1]), 1e3)
        return [
            {
                "cleaning_gain": 0.3,
                "cleaning_energy": min(max(total * share, 1e3), 1e7),
                "recontamination_time": tau,
            }
            for share in (0.03, 0.3)
            for tau in (1.0, 20.0)
        ]

    def initial_state(self, p: Mapping[str, float]) -> float:
        return 1.0

    def step(
        self, p: Mapping[str, float], state: float, dt: float, *, power: float, speed: float
    ) -> tuple[float, float, float]:
        h = self._advance(p, state, dt, power)
        return h, 0.0, 1.0 + p["cleaning_gain"] * (1.0 - h)

    @staticmethod
    def _advance(p: Mapping[str, float], h: float, dt: float, power: float) -> float:
        """Exact step of the linear ODE in h over dt with constant power."""
        rate = power / p["cleaning_energy"] + 1.0 / p["recontamination_time"]
        h_eq = (1.0 / p["recontamination_time"]) / rate
        return h_eq + (h - h_eq) * math.exp(-rate * dt)


DELAY_LIMIT = 0.3
"""Largest stamping delay a params file may give a channel [s]."""


class SensorDelay(Effect):
    """Channels stamped late: a message of channel c stamped t shows the value at t - d_c
    [s]. Applied to the samples' stamps before alignment (keys ``wheel_speed_delay``,
    ``vehicle_speed_delay``, ``brake_torque_delay``), not to the prediction. Only the lags
    between channels are identifiable (a common lag shifts every estimate in time and
    changes no measured pair), so the analyser pins the vehicle speed's at 0."""

    name = "sensor_delay"
    changes_prediction = False
    driver = "time [s]"
    parameters = tuple(
        Parameter(f"{channel}_delay", "s", 0.0, -DELAY_LIMIT, DELAY_LIMIT, f"lag of {text}")
        for channel, text in (
            ("wheel_speed", "wheel speed"),
            ("vehicle_speed", "vehicle speed"),
            ("brake_torque", "brake torque"),
        )
    )


EFFECTS: dict[str, Effect] = {
    e.name: e for e in (Thermal(), Cleaning(), CreepageOffset(), SensorDelay(), SpeedDependence())
}
"""The candidate effects by name; add a new one here and in its test."""

EFFECT_KEYS: frozenset[str] = frozenset(key for e in EFFECTS.values() for key in e.keys)
"""Params-file keys that carry effect parameters."""


def _first_order(t: Array, u: Array, tau: float) -> Array:
    """Exact first-order low-pass of a piecewise-constant input u(t) with time constant tau."""
    return _low_pass(
        np.ascontiguousarray(t, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64), tau
    )


@njit("float64[::1](float64[::1], float64[::1], float64)", cache=True)
def _low_pass(t: Array, u: Array, tau: float) -> Array:  # pragma: no cover - compiled
    """Compiled loop of :func:`_first_order` (the analyser evaluates it at every fit step)."""
    y = np.empty(t.size)
    state = 0.0
    for i in range(t.size):
        dt = t[i] - t[i - 1] if i > 0 else 0.0
        a = math.exp(-dt / tau)
        state = a * state + (1.0 - a) * u[i]
        y[i] = state
    return y


@njit("float64[::1](float64[::1], float64[::1], float64, float64)", cache=True)
def _layer(
    t: Array, power: Array, energy: float, recontamination: float
) -> Array:  # pragma: no cover - compiled
    """Compiled :meth:`Cleaning._advance` over a series from h = 1: the layer h [-] at each
    time for frictional power [W], E_c [J] and tau_r [s]."""
    h = np.empty(t.size)
    state = 1.0
    for i in range(t.size):
        dt = t[i] - t[i - 1] if i > 0 else 0.0
        rate = power[i] / energy + 1.0 / recontamination
        h_eq = (1.0 / recontamination) / rate
        state = h_eq + (state - h_eq) * math.exp(-rate * dt)
        h[i] = state
    return h
