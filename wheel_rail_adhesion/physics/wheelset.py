"""Creepage and the wheelset balance: the two relations the measurements rest on.

Creepage (braking positive):      s = (V - omega * R) / V                 (docs/bag-format.md)
Wheelset balance:                 J * domega/dt = n * mu * Q * R - T_b     (docs/bag-format.md)

so the adhesion coefficient the rails transmit is measured as
mu = (T_b + J * domega/dt) / (n * Q * R). Braking gives s > 0, mu > 0; traction (T_b < 0,
the anti-slip case) gives s < 0, mu < 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import overload

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Number = float | Array
"""A float or a numpy array of floats (the formulas broadcast)."""


@overload
def creepage(vehicle_speed: float, wheel_speed: float, wheel_radius: float) -> float: ...
@overload
def creepage(vehicle_speed: Array, wheel_speed: Number, wheel_radius: float) -> Array: ...
@overload
def creepage(vehicle_speed: Number, wheel_speed: Array, wheel_radius: float) -> Array: ...
def creepage(vehicle_speed: Number, wheel_speed: Number, wheel_radius: float) -> Number:
    """Longitudinal creepage s = (V - omega*R)/V [-] from V [m/s], omega [rad/s] and rolling
    radius R [m]; floats give a float (the estimator's one measurement), arrays an array."""
    return (vehicle_speed - wheel_speed * wheel_radius) / vehicle_speed


@dataclass(frozen=True)
class Wheelset:
    """The braked wheelset: rolling radius R [m], polar inertia J [kg m^2], normal load
    per contact Q [N] and number of contacts n sharing the brake torque."""

    wheel_radius: float
    wheel_inertia: float
    normal_load: float
    contacts_per_axle: int

    @cached_property
    def torque_per_adhesion(self) -> float:
        """n*Q*R [N m]: the torque the rails transmit per unit adhesion coefficient."""
        return self.contacts_per_axle * self.normal_load * self.wheel_radius

    @overload
    def adhesion(self, brake_torque: float, wheel_acceleration: float) -> float: ...
    @overload
    def adhesion(self, brake_torque: Array, wheel_acceleration: Number) -> Array: ...
    @overload
    def adhesion(self, brake_torque: Number, wheel_acceleration: Array) -> Array: ...
    def adhesion(self, brake_torque: Number, wheel_acceleration: Number) -> Number:
        """mu = (T_b + J*domega/dt)/(n*Q*R) [-] from T_b [N m] and domega/dt [rad/s^2];
        floats give a float, arrays an array."""
        return (brake_torque + self.wheel_inertia * wheel_acceleration) / self.torque_per_adhesion

    @overload
    def wheel_acceleration(self, adhesion: float, brake_torque: float) -> float: ...
    @overload
    def wheel_acceleration(self, adhesion: Array, brake_torque: Number) -> Array: ...
    @overload
    def wheel_acceleration(self, adhesion: Number, brake_torque: Array) -> Array: ...
    def wheel_acceleration(self, adhesion: Number, brake_torque: Number) -> Number:
        """domega/dt [rad/s^2] from mu [-] and T_b [N m]: the balance solved the other way;
        floats give a float, arrays an array."""
        return (adhesion * self.torque_per_adhesion - brake_torque) / self.wheel_inertia
